// snnpilot deploy teensy MODEL --out DIR [--report]: the Teensy 4.0 deck firmware of a merged network.
#include <iostream>
#include <sstream>

#include "cli.hpp"
#include "snnpilot/common/error.hpp"
#include "snnpilot/deploy/teensy.hpp"
#include "snnpilot/pipeline/learn.hpp"
#include "snnpilot/snn/blob.hpp"

namespace {

using namespace snnpilot;

struct DeployOptions {
  std::string model;
  std::string out;
  bool report = false;
  bool no_qemu = false;
  std::string sketch = "snnpilot_deck";
  std::string serial = "Serial1";
  int bench_steps = 250;
  std::uint64_t bench_seed = 7;
};

void run_deploy(const DeployOptions& o) {
  const snn::NetworkParams p = pipeline::load_blob_or_explain(o.model);
  deploy::GenerateOptions g;
  g.sketch = o.sketch;
  g.serial = o.serial;
  g.bench_steps = o.bench_steps;
  g.bench_seed = o.bench_seed;
  const auto files = deploy::write_project(p, o.out, g);
  std::cout << "deploy: wrote " << files.size() << " files to " << o.out << " (sketch " << o.out << "/"
            << o.sketch << "/, PlatformIO project " << o.out << "/platformio.ini; see " << o.out
            << "/README.md)\n";
  if (!o.report) return;
  deploy::Toolchain t;
  t.run_qemu = !o.no_qemu;
  const deploy::Report r = deploy::build_report(p, o.out, t);
  std::cout << r.table();
}

}  // namespace

SNNPILOT_CLI_COMMANDS(60, "deploy", [](CLI::App& root) {
  auto* deploy = root.add_subcommand("deploy", "generate firmware for a target");
  deploy->require_subcommand(1);
  auto o = std::make_shared<DeployOptions>();
  auto* c = deploy->add_subcommand(
      "teensy",
      "a merged network -> Teensy 4.0 deck firmware (Arduino sketch + PlatformIO project, plain C step)");
  c->add_option("model", o->model, "merged network (.snnw)")->required()->check(CLI::ExistingFile);
  c->add_option("--out", o->out, "output folder")->required();
  c->add_flag(
      "--report", o->report,
      "cross-build for the Cortex-M7 (arm-none-eabi-gcc) and print flash, RAM and instructions per step "
      "(counted in qemu-system-arm -M mps2-an500)");
  c->add_flag("--no-qemu", o->no_qemu, "with --report: sizes only, no instruction count");
  c->add_option("--sketch", o->sketch, "sketch folder and .ino name")->capture_default_str();
  c->add_option("--serial", o->serial, "Teensy UART to the Crazyflie")->capture_default_str();
  c->add_option("--bench-steps", o->bench_steps, "synthetic flight-like steps of the qemu benchmark")
      ->check(CLI::Range(10, 5000))
      ->capture_default_str();
  c->add_option("--bench-seed", o->bench_seed, "seed of the benchmark inputs")->capture_default_str();
  c->callback([o] { run_deploy(*o); });
});
