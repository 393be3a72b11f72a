// The paper's integration task (Stroobants et al., RA-L 2025, "Integrator"): one layer of N neurons reads
// two slowly varying, persistent signals (piecewise-constant levels with random switch times plus noise,
// like a rate error with a bias) and a linear readout must give their running integrals. Two variants
// start from the SAME weights:
//   fixed  integrator neurons (flag 1: leaks and threshold fixed to 1, soft reset, v ≥ 0); only the input
//          weights and the readout are trained (trainer::default_masks freezes the rest)
//   free   the same neurons as ordinary LIF (flag 0, hard reset), every parameter trained, raw leaks
//          starting at σ⁻¹(free_leak) and raw thresholds at 1
// Both train with the trainer's BpttEngine and RAdam on the same batches; the validation MSE on held-out
// sequences is recorded per epoch. `snnpilot integrator-task` and the demo's report call this function.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "snnpilot/trainer/tensors.hpp"

namespace snnpilot::pipeline {

struct IntegratorTaskOptions {
  int epochs = 120;
  int seeds = 3;                   ///< seeds 1 … seeds (network init and batch order; the data is shared)
  std::uint64_t data_seed = 2025;  ///< the sequences (training and validation)
  int neurons = 10;                ///< even: ± pairs (an integrator counts positive input only)
  int steps = 600;                 ///< per sequence (1.2 s at 500 Hz); the state is reset at its start
  int channels = 2;                ///< input signals, each with its own integral as an output
  int train_sequences = 256;
  int validation_sequences = 32;
  int batch = 16;
  int batches_per_epoch = 8;
  double lr = 4e-3;  ///< RAdam, constant (trainer/recipes/controller.xml's rate)
  double clip_norm = 1.0;
  double free_leak = 0.98;  ///< σ(raw leak) of the free variant's neurons at the start (both leaks)
  double noise = 0.3;       ///< input noise std as a fraction of the typical level
  /// Probability that a segment is a hold (level 0: the integral must be kept) instead of a move.
  double hold_fraction = 0.5;
  /// The "epoch to reach" column of the summary: the first epoch whose validation MSE is ≤ this fraction
  /// of the validation targets' variance (0.1: R² ≥ 0.9).
  double reach_fraction = 0.5;
  int threads = 2;
  std::string out;  ///< folder for integrator_task.csv / .svg (empty: no files)
  /// Called after every epoch of every run (variant, seed, epoch, val MSE); the command prints progress.
  std::function<void(const std::string& variant, int seed, int epoch, double val_mse)> on_epoch;
};

/// Throws snnpilot::Error naming the option and its allowed range.
void check_options(const IntegratorTaskOptions& o);

struct IntegratorRun {
  std::string variant;  ///< "fixed" or "free"
  int seed = 0;
  double initial_mse = 0;                       ///< validation MSE before training (epoch 0)
  std::vector<double> val_mse;                  ///< per epoch (1-based epoch e is val_mse[e - 1])
  int reach_epoch = 0;                          ///< first epoch at or below the reach level (0: never)
  trainer::NetTensors<float> initial, trained;  ///< the parameters before and after training
};

struct IntegratorVariantSummary {
  std::string variant;
  double final_mean = 0, final_min = 0, final_max = 0;  ///< last epoch's validation MSE over seeds
  double best_mean = 0, best_min = 0, best_max = 0;     ///< each seed's best epoch
  double initial_mean = 0;
  int reached = 0;        ///< seeds that reached the level
  double reach_mean = 0;  ///< over the seeds that reached it
  int reach_min = 0, reach_max = 0;
};

struct IntegratorTaskResult {
  IntegratorTaskOptions options;
  double target_variance = 0;  ///< of the validation targets (the MSE of predicting 0 … ≈ their mean)
  double reach_level = 0;      ///< reach_fraction × target_variance
  std::vector<IntegratorRun> runs;                ///< fixed and free for seed 1, then seed 2, …
  std::vector<IntegratorVariantSummary> summary;  ///< fixed, free
  std::string table;                              ///< the summary as printed text
  std::string csv, svg;                           ///< files written (empty when options.out is empty)
  double wall_s = 0;
};

/// The integration task's sequences: inputs (channels × steps·count) and targets (the running integral
/// of each input channel, within ±1), column t·count + b (the trainer's batch layout). Per sequence and
/// channel: segments of steps/10 … steps/3 steps, each a hold (probability hold_fraction: level 0, the
/// integral must be kept) or a move (a constant level taking the integral to a random point in ±0.8),
/// plus white noise of std noise × 4/steps on every step.
struct IntegratorData {
  trainer::Mat<float> inputs, targets;
  int steps = 0, count = 0;
};
IntegratorData integrator_task_data(int channels, int steps, int count, double noise, double hold_fraction,
                                    std::uint64_t seed);

/// Trains both variants for every seed; writes the CSV and SVG to options.out when it is set.
IntegratorTaskResult run_integrator_task(const IntegratorTaskOptions& options);

}  // namespace snnpilot::pipeline
