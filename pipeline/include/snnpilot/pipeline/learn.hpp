// The learning stages: training a network from a recipe on one or more datasets (the union, for the
// second data collection), merging the estimator and controller, pruning on recorded test flights.
// `snnpilot train|merge|prune` and `snnpilot demo` call these same functions.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "snnpilot/snn/network.hpp"
#include "snnpilot/snn/prune.hpp"
#include "snnpilot/trainer/training.hpp"

namespace snnpilot::pipeline {

struct TrainJob {
  std::string recipe;
  /// Dataset folders (each with Train/ and Validation/); more than one trains on their union.
  std::vector<std::string> data{"data"};
  std::string out;                ///< the best model, rewritten whenever validation improves
  std::vector<std::string> sets;  ///< recipe overrides "key=value"
  std::string init;               ///< start from this blob (same kind) instead of a fresh network
  bool resume = false;
  std::string checkpoint;   ///< default <out>.ckpt
  std::string curve, plot;  ///< default <out stem>.loss.csv / .loss.svg
  std::string json;
  std::string title;   ///< loss plot title (default: kind and recipe)
  bool quiet = false;  ///< no per-epoch line
  std::string prefix;  ///< put before every printed line (the demo's stage name)
};

struct TrainResult {
  trainer::TrainConfig config;
  std::vector<trainer::EpochRecord> history;
  int best_epoch = 0;
  double best_loss = 0;
  trainer::Validation best;  ///< the best epoch's validation figures
  double train_time_s = 0;
  std::string out, curve, plot;
};

/// Prints one line per epoch (unless quiet) and the summary; throws Error (recipe, data, init blob).
TrainResult train_network(const TrainJob& job);

/// Loads a blob file, with the validator's reasons and the fix when it is not a valid blob.
snn::NetworkParams load_blob_or_explain(const std::string& path);

/// est + ctrl → merged (paper eq. W_new), written to `out`; version 0 keeps the larger input version.
snn::NetworkParams merge_files(const std::string& est, const std::string& ctrl, const std::string& out,
                               std::uint64_t version = 0);

/// The network's input sequences from every flight CSV in `folder` (Crazyflie units, spec order); the
/// sequences the paper prunes on. Flights longer than max_steps are cut (0: whole flights).
std::vector<snn::Matrix> test_sequences(const snn::NetworkParams& p, const std::string& folder,
                                        int max_steps = 0);

/// Prunes `in` to `sizes` (empty: default_prune_sizes, each at most the layer's size) on `sequences`
/// (snn/prune.hpp), writes `out`.
snn::PruneResult prune_file(const std::string& in, const std::string& out, std::vector<int> sizes,
                            const std::vector<snn::Matrix>& sequences, const snn::PruneOptions& options = {});

struct RelabelResult {
  int flights = 0;
  std::uint64_t rows = 0;
  double rmse_roll_deg = 0, rmse_pitch_deg = 0;  ///< network against the complementary filter it replaced
};

/// Copies every flight CSV of `in` (Train/, Validation/, Test/) to `out` with stateEstimate.roll/pitch
/// replaced by the estimator network's open-loop output, run as the deck runs it (from the flight's
/// start, reset at thrust 0). A controller trained on the copy learns from the attitude it is fed once
/// merged with that estimator, not from the complementary filter's cleaner one.
RelabelResult relabel_estimates(const std::string& estimator, const std::string& in, const std::string& out);

}  // namespace snnpilot::pipeline
