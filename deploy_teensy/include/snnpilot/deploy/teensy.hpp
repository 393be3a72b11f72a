// Code generator: a merged network (.snnw) → a self-contained Teensy 4.0 firmware (Arduino sketch +
// PlatformIO project) whose step is plain C (valid C++ too): static const weights stored per presynaptic
// neuron, no heap, no STL, no exceptions, float32, the same equations and addition order as snn_runtime
// (bit-identical on the host when both are built with -ffp-contract=off). Also generates a dense float
// step of the same network (the comparison a plain microcontroller runtime makes) and a bare-metal
// benchmark for qemu's Cortex-M7 model (mps2-an500), used by build_report().
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "snnpilot/snn/network.hpp"

namespace snnpilot::deploy {

struct GenerateOptions {
  std::string sketch = "snnpilot_deck";  ///< Arduino sketch folder / .ino name
  std::string serial = "Serial1";        ///< Teensy UART wired to the Crazyflie deck connector
  /// Inputs of the qemu benchmark, n_inputs × steps in Crazyflie units; empty: synthetic flight-like
  /// inputs (snn::synthetic_inputs) of `bench_steps` steps from `bench_seed`.
  snn::Matrix bench_inputs;
  int bench_steps = 250;
  std::uint64_t bench_seed = 7;
};

/// The generated text of one file, path relative to the output folder.
struct GeneratedFile {
  std::string path;
  std::string text;
};

/// All files of the project (see README.md of deploy_teensy/ for the layout). Throws snnpilot::Error
/// for a network the deck cannot run (not merged: the UART frame carries IMU + setpoints only).
std::vector<GeneratedFile> generate_project(const snn::NetworkParams& params,
                                            const GenerateOptions& options = {});

/// generate_project() written under `dir` (created). Returns the paths written.
std::vector<std::string> write_project(const snn::NetworkParams& params, const std::string& dir,
                                       const GenerateOptions& options = {});

/// Folder of the sketch inside the project (where snn_net.c etc. live): "<sketch>".
std::string sketch_dir(const GenerateOptions& options = {});

/// The compiler flags the firmware and the report use for the Cortex-M7 (Teensy 4.0).
const std::vector<std::string>& cortex_m7_flags();

/// Sizes of the sections of an object or ELF (arm-none-eabi-size -A).
struct SectionSizes {
  std::uint64_t text = 0, rodata = 0, data = 0, bss = 0;
  std::uint64_t flash() const { return text + rodata + data; }
  /// On a Teensy 4.x the core's linker script copies .rodata and .data into DTCM (RAM1, tightly coupled)
  /// at boot; .bss lives there too.
  std::uint64_t ram() const { return rodata + data + bss; }
};

/// What the qemu benchmark measured.
struct QemuMeasurement {
  bool ran = false;
  std::string command;               ///< how qemu was started
  double instructions_per_tick = 0;  ///< calibrated with a loop of known length (expected 40)
  int steps = 0;
  double event_mean = 0, event_max = 0;  ///< instructions per step, event-driven firmware step
  double dense_mean = 0, dense_max = 0;  ///< instructions per step, dense float step
  double activity = 0;                   ///< mean fraction of neurons spiking per step, on the ARM
  double event_ops = 0;                  ///< mean synaptic additions per step (event)
  std::uint64_t mismatches = 0;          ///< steps where event and dense outputs differ on the ARM
  std::string output;                    ///< raw semihosting output
};

struct Report {
  std::string model;
  std::vector<int> sizes;
  std::int64_t dense_ops = 0;  ///< synaptic additions of the dense step
  SectionSizes net;            ///< snn_net.c (weights + event step)
  SectionSizes deck;           ///< snn_deck.c (UART loop logic)
  SectionSizes dense;          ///< bench/snn_dense.c
  QemuMeasurement qemu;
  /// Human-readable table.
  std::string table() const;
};

struct Toolchain {
  std::string gcc = "arm-none-eabi-gcc";
  std::string size = "arm-none-eabi-size";
  std::string qemu = "qemu-system-arm";
  int qemu_timeout_s = 60;
  bool run_qemu = true;
};

/// Cross-compiles the generated project in `dir` (written by write_project) into `dir`/build-report and,
/// when asked, runs the benchmark under qemu. Throws snnpilot::Error naming the missing tool and the fix
/// (`scripts/install-deps`), or the failing command and its output.
Report build_report(const snn::NetworkParams& params, const std::string& dir, const Toolchain& tools = {});

/// Runs a shell command, returns its exit status and combined stdout/stderr.
int run_command(const std::string& command, std::string* output);

}  // namespace snnpilot::deploy
