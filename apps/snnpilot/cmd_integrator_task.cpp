// snnpilot integrator-task: the paper's integration task (pipeline/README.md, docs/method.md): the same
// one-layer network trained with its integrator neurons' leaks and threshold fixed, and with every neuron
// parameter free; validation loss curves, a summary table, CSV and SVG.
//
//   snnpilot integrator-task --out DIR [--epochs N] [--seeds K] [--neurons N] [--steps T]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include <fmt/format.h>

#include "cli.hpp"
#include "snnpilot/pipeline/integrator_task.hpp"

namespace {

using namespace snnpilot;

std::string duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  return fmt::format("{}m{:02}s", t / 60, t % 60);
}

struct IntegratorTaskCli {
  pipeline::IntegratorTaskOptions o;
  bool quiet = false;
};

void run(IntegratorTaskCli& c) {
  pipeline::IntegratorTaskOptions o = c.o;
  pipeline::check_options(o);
  const long total = 2L * o.seeds * o.epochs;
  const double steps_per_epoch = double(o.batches_per_epoch) * o.batch * o.steps;
  const int block = std::max(1, o.epochs / 5);
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  long done = 0;
  std::printf(
      "integrator-task: %d channels, %d-step sequences, %d neurons (± pairs); fixed = integrator neurons "
      "(leaks, threshold fixed to 1), free = LIF from sigma(leak) %.3g, threshold 1, all trained; %d "
      "epochs x %d seeds each, out %s\n",
      o.channels, o.steps, o.neurons, o.free_leak, o.epochs, o.seeds, o.out.c_str());
  std::fflush(stdout);
  if (!c.quiet)
    o.on_epoch = [&](const std::string& variant, int seed, int epoch, double mse) {
      ++done;
      if (epoch % block != 0 && epoch != o.epochs) return;
      const auto now = std::chrono::steady_clock::now();
      const double elapsed = std::chrono::duration<double>(now - t0).count();
      const double since = std::chrono::duration<double>(now - last).count();
      last = now;
      const int epochs_in_block = epoch % block == 0 ? block : epoch % block;
      std::printf("  %-5s seed %d/%d  epoch %4d/%d  val MSE %.5f  %.1fk sample-steps/s  %s  ETA %s\n",
                  variant.c_str(), seed, o.seeds, epoch, o.epochs, mse,
                  since > 0 ? epochs_in_block * steps_per_epoch / since / 1e3 : 0.0,
                  duration(elapsed).c_str(), duration(elapsed / double(done) * double(total - done)).c_str());
      std::fflush(stdout);
    };
  const pipeline::IntegratorTaskResult r = pipeline::run_integrator_task(o);
  std::fputs(r.table.c_str(), stdout);
  std::printf("integrator-task: %s, %s (%s)\n", r.csv.c_str(), r.svg.c_str(), duration(r.wall_s).c_str());
}

}  // namespace

SNNPILOT_CLI_COMMANDS(55, "integrator-task", [](CLI::App& root) {
  auto c = std::make_shared<IntegratorTaskCli>();
  auto* s = root.add_subcommand(
      "integrator-task",
      "the paper's integration task: one layer learns the running integral of slowly varying signals, with "
      "the integrator neurons' leaks and threshold fixed (only weights trained) against all neuron "
      "parameters free, from the same start; prints a table, writes DIR/integrator_task.{csv,svg}");
  s->add_option("--out", c->o.out, "folder for integrator_task.csv and integrator_task.svg (created)")
      ->required();
  s->add_option("--epochs", c->o.epochs, "epochs per run (default 120)")->check(CLI::Range(1, 100000));
  s->add_option("--seeds", c->o.seeds, "seeds per variant: initial weights and batch order (default 3)")
      ->check(CLI::Range(1, 1000));
  s->add_option("--neurons", c->o.neurons, "neurons in the layer, even: ± pairs (default 10, the paper's)")
      ->check(CLI::Range(2, 10000));
  s->add_option("--steps", c->o.steps, "steps per sequence, state reset at its start (default 600)")
      ->check(CLI::Range(10, 100000));
  s->add_option("--lr", c->o.lr, "RAdam learning rate, both variants (default 4e-3)")
      ->check(cli::finite_range(1e-8, 10.0));
  s->add_option("--free-leak", c->o.free_leak,
                "the free variant's initial sigma(raw leak), both leaks (default 0.98: tau ~ 50 steps)")
      ->check(cli::finite_range(1e-6, 0.999999));
  s->add_option("--threads", c->o.threads, "threads over the batch (default 2)")->check(CLI::Range(1, 256));
  s->add_flag("--quiet", c->quiet, "no progress lines");
  s->callback([c] {
    try {
      run(*c);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "integrator-task: error: %s\n", e.what());
      snnpilot::cli::set_exit_code(2);
    }
  });
});
