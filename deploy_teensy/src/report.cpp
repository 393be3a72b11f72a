// Cross-build of the generated project for the Cortex-M7, section sizes against the Teensy 4.0's budget,
// and instructions per step counted in qemu's Cortex-M7 model (docs/method.md §8).
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "snnpilot/common/error.hpp"
#include "snnpilot/common/table.hpp"
#include "snnpilot/deploy/teensy.hpp"

namespace snnpilot::deploy {
namespace {

constexpr std::uint64_t kTeensyFlashBytes = 2u * 1024u * 1024u;  // docs/method.md §8
constexpr std::uint64_t kTeensyRamBytes = 1024u * 1024u;
constexpr std::uint64_t kTeensyTcmBytes = 512u * 1024u;  // RAM1: ITCM + DTCM
constexpr double kStepBudgetCycles = 600e6 / 500.0;      // 600 MHz, 500 Hz

std::string quote(const std::string& s) {
  std::string o = "'";
  for (char c : s) o += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return o + "'";
}

std::string join_flags() {
  std::string o;
  for (auto& f : cortex_m7_flags()) o += f + " ";
  return o;
}

void require_tool(const std::string& tool) {
  std::string out;
  if (run_command("command -v " + quote(tool), &out) != 0) {
    throw Error("`" + tool +
                "` is not installed: the Cortex-M7 cross-build and the qemu count need Debian's "
                "gcc-arm-none-eabi, libnewlib-arm-none-eabi and qemu-system-arm; run scripts/install-deps");
  }
}

void run_or_throw(const std::string& cmd) {
  std::string out;
  if (run_command(cmd, &out) != 0) throw Error("command failed: " + cmd + "\n" + out);
}

SectionSizes sizes_of(const std::string& size_tool, const std::string& file) {
  std::string out;
  if (run_command(quote(size_tool) + " -A " + quote(file), &out) != 0)
    throw Error("cannot read the sections of " + file + ":\n" + out);
  SectionSizes s;
  std::istringstream in(out);
  std::string name;
  std::uint64_t size = 0, addr = 0;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream l(line);
    if (!(l >> name >> size >> addr)) continue;
    if (name.rfind(".text", 0) == 0)
      s.text += size;
    else if (name.rfind(".rodata", 0) == 0)
      s.rodata += size;
    else if (name.rfind(".data", 0) == 0)
      s.data += size;
    else if (name.rfind(".bss", 0) == 0 || name == "COMMON")
      s.bss += size;
  }
  return s;
}

bool field(const std::string& line, const std::string& key, double& v) {
  const auto p = line.find(" " + key + "=");
  if (p == std::string::npos) return false;
  v = std::stod(line.substr(p + key.size() + 2));
  return true;
}

std::string kb(std::uint64_t bytes) {
  return fmt::format("{:.1f} KB", static_cast<double>(bytes) / 1024.0);
}

std::string pct(double part, double whole) {
  return fmt::format("{:.1f} %", 100.0 * part / whole);
}

}  // namespace

int run_command(const std::string& command, std::string* output) {
  const std::string cmd = command + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  std::string out;
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int status = ::pclose(p);
  if (output) *output = out;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

Report build_report(const snn::NetworkParams& params, const std::string& dir, const Toolchain& tools) {
  require_tool(tools.gcc);
  require_tool(tools.size);
  if (tools.run_qemu) require_tool(tools.qemu);
  namespace fs = std::filesystem;
  const fs::path root(dir);
  const fs::path sk = root / sketch_dir();
  const fs::path bench = root / "bench";
  if (!fs::exists(sk / "snn_net.c") || !fs::exists(bench / "bench_main.c"))
    throw Error("`" + dir + "` holds no generated project; run `snnpilot deploy teensy MODEL --out " + dir +
                "` first");
  const fs::path build = root / "build-report";
  fs::create_directories(build);
  const std::string gcc = quote(tools.gcc) + " " + join_flags() + "-std=c99 -Wall -Wextra -Werror -I" +
                          quote(sk.string()) + " -I" + quote(bench.string()) + " ";
  const auto obj = [&](const fs::path& src, const std::string& name) {
    const std::string o = (build / name).string();
    run_or_throw(gcc + "-c " + quote(src.string()) + " -o " + quote(o));
    return o;
  };
  Report r;
  r.model = params.name;
  r.sizes = params.layer_sizes();
  r.dense_ops = params.readout.w.size();
  for (auto& l : params.layers) r.dense_ops += l.w_ff.size() + l.w_in.size() + l.w_rec.size();
  const std::string net_o = obj(sk / "snn_net.c", "snn_net.o");
  const std::string deck_o = obj(sk / "snn_deck.c", "snn_deck.o");
  const std::string dense_o = obj(bench / "snn_dense.c", "snn_dense.o");
  r.net = sizes_of(tools.size, net_o);
  r.deck = sizes_of(tools.size, deck_o);
  {  // the sketch's one global (SnnDeck: network state, parser, counters) is .bss of the .ino
    const fs::path tu = build / "deck_state.c";
    std::ofstream(tu) << "#include \"snn_deck.h\"\nSnnDeck snn_report_deck;\n";
    r.deck.bss += sizes_of(tools.size, obj(tu, "deck_state.o")).bss;
  }
  r.dense = sizes_of(tools.size, dense_o);
  if (!tools.run_qemu) return r;

  const std::string elf = (build / "bench.elf").string();
  run_or_throw(gcc + "-nostartfiles --specs=rdimon.specs -T " + quote((bench / "mps2_an500.ld").string()) +
               " " + quote((bench / "startup.c").string()) + " " + quote((bench / "bench_main.c").string()) +
               " " + quote(net_o) + " " + quote(dense_o) + " -o " + quote(elf) + " -lc -lrdimon");
  QemuMeasurement& q = r.qemu;
  q.command =
      "timeout " + std::to_string(tools.qemu_timeout_s) + " " + quote(tools.qemu) +
      " -M mps2-an500 -nographic -monitor none -serial none -semihosting -icount shift=0,sleep=off -kernel " +
      quote(elf);
  std::string out;
  const int rc = run_command(q.command, &out);
  q.output = out;
  if (rc != 0)
    throw Error("qemu did not finish (exit " + std::to_string(rc) + "): " + q.command + "\n" + out);
  double calib_ticks = 0, ev_ticks = 0, ev_max = 0, ev_ops = 0, spikes = 0, neurons = 0, steps = 0,
         de_ticks = 0, de_max = 0, mism = 0;
  std::istringstream in(out);
  std::string line;
  bool have_cal = false, have_ev = false, have_de = false;
  while (std::getline(in, line)) {
    line = " " + line;
    if (line.rfind(" calibration", 0) == 0) have_cal = field(line, "ticks", calib_ticks);
    if (line.rfind(" event", 0) == 0) {
      have_ev = field(line, "steps", steps) && field(line, "ticks", ev_ticks) &&
                field(line, "max_ticks", ev_max) && field(line, "ops", ev_ops) &&
                field(line, "spikes", spikes) && field(line, "neurons", neurons);
    }
    if (line.rfind(" dense", 0) == 0)
      have_de = field(line, "ticks", de_ticks) && field(line, "max_ticks", de_max) &&
                field(line, "mismatches", mism);
  }
  if (!have_cal || !have_ev || !have_de || calib_ticks <= 0 || steps <= 0)
    throw Error("could not read the benchmark's output (" + q.command + "):\n" + out);
  q.ran = true;
  q.instructions_per_tick = 2.0e6 / calib_ticks;
  q.steps = static_cast<int>(steps);
  q.event_mean = ev_ticks * q.instructions_per_tick / steps;
  q.event_max = ev_max * q.instructions_per_tick;
  q.dense_mean = de_ticks * q.instructions_per_tick / steps;
  q.dense_max = de_max * q.instructions_per_tick;
  q.activity = spikes / (steps * neurons);
  q.event_ops = ev_ops / steps;
  q.mismatches = static_cast<std::uint64_t>(mism);
  return r;
}

std::string Report::table() const {
  std::ostringstream o;
  std::string sz;
  for (std::size_t k = 0; k < sizes.size(); ++k) {
    if (k) sz += '-';
    sz += std::to_string(sizes[k]);
  }
  const std::uint64_t flash = net.flash() + deck.flash(), ram = net.ram() + deck.ram();
  o << "model \"" << model << "\" " << sz << ", Cortex-M7 (" << join_flags() << ")\n";
  Table t({{""}, {"bytes"}, {"of the Teensy 4.0's"}});
  t.add_row({"flash (firmware step + deck: .text " + kb(net.text + deck.text) + ", weights .rodata " +
                 kb(net.rodata) + ", .data " + kb(net.data + deck.data) + ")",
             kb(flash), pct(double(flash), kTeensyFlashBytes) + " of 2 MB"});
  t.add_row({"RAM (.rodata copied to DTCM + .data + .bss " + kb(net.bss + deck.bss) + ")", kb(ram),
             pct(double(ram), kTeensyRamBytes) + " of 1 MB, " + pct(double(ram), kTeensyTcmBytes) +
                 " of 512 KB TCM"});
  t.add_row({"dense float step (bench only) .text + .rodata", kb(dense.text + dense.rodata), ""});
  t.add_row({"synaptic additions per step, dense", std::to_string(dense_ops), ""});
  if (qemu.ran) {
    t.add_row({fmt::format("synaptic additions per step, event-driven (mean, {} steps)", qemu.steps),
               fmt::format("{:.0f}", qemu.event_ops), ""});
    t.add_row({"activity (mean fraction of neurons spiking per step, on the ARM)",
               fmt::format("{:.1f} %", 100.0 * qemu.activity), ""});
    t.add_row({"instructions per step, event-driven (mean / max)",
               fmt::format("{:.0f} / {:.0f}", qemu.event_mean, qemu.event_max),
               pct(qemu.event_mean, kStepBudgetCycles) + " of the 1.2 M-cycle 500 Hz budget"});
    t.add_row({"instructions per step, dense float (mean / max)",
               fmt::format("{:.0f} / {:.0f}", qemu.dense_mean, qemu.dense_max),
               pct(qemu.dense_mean, kStepBudgetCycles)});
    t.add_row({"dense / event-driven", fmt::format("{:.1f}×", qemu.dense_mean / qemu.event_mean), ""});
    t.add_row({"steps where dense and event outputs differ (ARM)", std::to_string(qemu.mismatches), ""});
  }
  o << t.markdown();
  if (qemu.ran) {
    o << fmt::format(
        "counted in qemu-system-arm -M mps2-an500 -icount shift=0,sleep=off: SysTick on the processor clock, "
        "{:.2f} instructions per tick (calibrated with a 2,000,000-instruction loop)\n",
        qemu.instructions_per_tick);
  }
  return o.str();
}

}  // namespace snnpilot::deploy
