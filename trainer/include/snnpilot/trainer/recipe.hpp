// Training recipes: an XML file of declared parameters (trainer/recipes/*.xml), each overridable with
// `--set key=value`. Every key is declared once in recipe_table() with its unit, range and meaning;
// a bad value names the file, line, key and allowed range (common/params.hpp).
//
//   <recipe name="controller">
//     <param name="network" value="controller"/>
//     <param name="seq_len" value="1000"/>
//   </recipe>
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "snnpilot/common/params.hpp"
#include "snnpilot/snn/filter.hpp"
#include "snnpilot/snn/pid_integral.hpp"
#include "snnpilot/snn/spec.hpp"
#include "snnpilot/trainer/bptt.hpp"
#include "snnpilot/trainer/data.hpp"
#include "snnpilot/trainer/loss.hpp"
#include "snnpilot/trainer/optim.hpp"

namespace snnpilot::trainer {

struct TrainConfig {
  std::string origin;  ///< the recipe file (or "defaults")
  snn::NetworkKind kind = snn::NetworkKind::controller;
  std::string model_name;
  ColumnRecipe columns;
  std::string train_folder = "Train", validation_folder = "Validation";
  int seq_len = 1000;
  int train_stride = 250;
  int validation_stride = 1000;
  /// Sequences that start at a flight's first sample skip this many steps instead of loss.skip_steps
  /// (-1: the same). There the network's zero state matches the drone's (the deck resets it at take-off).
  int flight_start_skip_steps = -1;
  int batch = 32;
  int batches_per_epoch = 10;
  int epochs = 100;
  /// Epochs before `epochs` that train the integrator neurons alone (Training: the integrator phase).
  int integrator_epochs = 0;
  /// After the integrator phase: false (joint) trains the whole network on the targets; true (separate)
  /// freezes the integrators and trains the other neurons alone on the targets without their integral.
  bool separate_integral_path = false;
  int validate_every = 1;
  int checkpoint_every = 10;
  int patience = 0;  ///< stop after this many validations without improvement (0: never)
  int threads = 2;
  std::uint64_t seed = 1;
  LossOptions loss;
  BpttOptions bptt;
  OptimizerOptions optimizer;
  LrSchedule schedule;
  std::vector<std::string> freeze;
  // Initialisation of a fresh network.
  std::vector<int> layer_sizes;  ///< empty: the paper's sizes
  int integrators = -1;          ///< -1: the network's default (10 in the controller layer)
  /// pairs_per_axis > 0: est.l2 holds the attitude filter (snn::add_attitude_filter), never trained.
  snn::AttitudeFilterOptions filter{.pairs_per_axis = 0};
  /// pairs > 0: ctrl.l1's integrators hold the PID's integrals (snn::add_pid_integral), never trained.
  snn::PidIntegralOptions pid_integral{.pairs = 0};
  double weight_gain = 1.0;
  double init_activity = 0.0;  ///< > 0: scale the initial weights to this spiking activity
  /// Non-empty {lo, hi}: initial synaptic-current time constants [ms], log-uniform over each layer's LIF
  /// neurons (long memories a task needs from the start, e.g. the estimator's gyro integration).
  std::vector<double> synapse_tau_ms;
};

/// Every recipe key with its default, unit, range and meaning.
const ParamTable& recipe_table();

/// Reads a recipe (root element <recipe>) and applies `overrides` ("key=value", from --set). Throws
/// snnpilot::Error with the file and line of a bad value, or naming the override.
TrainConfig load_recipe(const std::string& path, const std::vector<std::string>& overrides = {});
/// The same from already-gathered raw values (`origin` names their source).
TrainConfig make_config(const RawParams& raw, const std::string& origin);

/// The recipe keys as a Markdown table (for the README and `snnpilot train --list-keys`).
std::string describe_recipe_keys();

/// `a, b ,c` → {"a", "b", "c"}: split at commas, each item trimmed; empty items kept (so a caller can
/// refuse `a,,b`); "" → {}.
std::vector<std::string> split_list(const std::string& s);

}  // namespace snnpilot::trainer
