// The training loop: random batches of training sequences, BPTT, the optimiser, validation on every
// validation sequence, the best model by validation loss, and resumable checkpoints. No printing and
// no DDS: the command (apps/snnpilot/cmd_train.cpp) and the component (components/trainer/) drive it.
//
//   TrainConfig cfg = load_recipe("trainer/recipes/controller.xml", {"epochs=50"});
//   FlightSet train = FlightSet::load("data/Train", cfg.columns), val = FlightSet::load("data/Validation",
//   cfg.columns); Training run(cfg, std::move(train), std::move(val), initial_params(cfg)); while
//   (!run.done()) { EpochRecord r = run.run_epoch(); ... } snn::save_blob_file("controller.snnw",
//   run.best_params());
#pragma once

#include <cstdint>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "snnpilot/snn/network.hpp"
#include "snnpilot/trainer/data.hpp"
#include "snnpilot/trainer/engine.hpp"
#include "snnpilot/trainer/optim.hpp"
#include "snnpilot/trainer/recipe.hpp"

namespace snnpilot::trainer {

/// Validation figures: the loss, and per output the RMSE in Crazyflie units and the Pearson
/// correlation over all validation sequences (steps ≥ skip_steps).
struct Validation {
  double loss = 0.0;
  std::vector<double> rmse;
  std::vector<double> rho;
  std::size_t sequences = 0;
  double spike_rate = 0.0;  ///< fraction of all neurons spiking per step, over the validation sequences
};

struct EpochRecord {
  int epoch = 0;  ///< 1-based
  double train_loss = 0.0;
  double lr = 0.0;
  double grad_norm = 0.0;           ///< mean over the epoch's batches, before clipping
  double sample_steps_per_s = 0.0;  ///< forward + backward + optimiser
  double elapsed_s = 0.0;           ///< since the start of training (accumulates over resumes)
  bool validated = false;
  bool improved = false;
  /// An epoch of the integrator phase (the first integrator_epochs): its losses are on the integral
  /// targets alone, and it never sets the best model.
  bool integrator_phase = false;
  Validation validation;
};

/// A fresh network for the recipe: the paper's init (snn::init_params) with the recipe's sizes, seed,
/// integrators and scalings.
snn::NetworkParams initial_params(const TrainConfig& cfg);
/// Fine-tuning `p`: the recipe takes the network's own input and output scales and its name, which are part
/// of what it learned (Training gives the blob the recipe's). Returns a note naming the scales that differed
/// from the recipe's ("" when none did).
std::string adopt_scales_of(const snn::NetworkParams& p, TrainConfig& cfg);

class Training {
 public:
  /// Throws snnpilot::Error when the data does not fit the recipe (no sequence fits, shapes) or the
  /// initial parameters are of another network kind.
  Training(TrainConfig cfg, FlightSet train, FlightSet validation, snn::NetworkParams initial);
  ~Training();

  /// One epoch (batches_per_epoch batches) and, when due, validation.
  ///
  /// With integrator_epochs > 0 the first that many epochs are the integrator phase (the paper's
  /// integrator training): only the integrator neurons' input rows (w_ff, w_in, w_rec) and their readout
  /// columns learn, the other neurons' readout columns are left out of the output, and the targets are
  /// the integral columns' change since each sequence's start (TargetPart::integral), scored by MSE
  /// alone. Then the whole network trains on the full targets for `epochs` epochs with a fresh optimiser
  /// state, and only those epochs count for the best model and patience. With integral_path=separate
  /// those epochs keep the integrators' rows and readout columns as the phase (or, without one, the
  /// initial network) left them and train the
  /// other neurons alone (the integrators' readout left out) on the targets without their integral
  /// (TargetPart::without_integral): the output is then their P and D plus the integrators' integral.
  ///
  /// An integrator's rate is its synaptic current clamped to [0, 1], and that current is the running sum
  /// of its input, so rows of Kaiming scale saturate it within a few steps (no spike or one every step: no
  /// gradient). Before the integrator phase, rows whose current over a training batch has an RMS above 1
  /// are scaled to an RMS of 0.5, their w_rec rows zeroed, and the second half of them set to minus the
  /// first (± pairs: an integrator only counts positive input). In every phase an integrator row smaller
  /// than half a Kaiming-uniform row (RMS) learns at lr × its RMS / that row's (at least 1 %): Adam steps
  /// about lr in parameter units, so a row that small needs a rate in proportion.
  EpochRecord run_epoch();
  bool done() const;
  /// integrator_epochs + epochs.
  int total_epochs() const { return cfg_.integrator_epochs + cfg_.epochs; }
  bool in_integrator_phase() const { return epoch_ < cfg_.integrator_epochs; }
  int epoch() const { return epoch_; }

  /// Validation of any parameters (e.g. the current ones).
  Validation validate(const NetTensors<float>& params);

  const snn::NetworkParams& best_params() const { return best_; }
  snn::NetworkParams current_params() const;
  double best_loss() const { return best_loss_; }
  int best_epoch() const { return best_epoch_; }
  const std::vector<EpochRecord>& history() const { return history_; }
  const TrainConfig& config() const { return cfg_; }
  std::size_t train_sequences() const { return train_windows_.size(); }
  std::size_t validation_sequences() const { return val_windows_.size(); }

  /// Writes everything needed to continue (parameters, best, optimiser moments, batch-order generator,
  /// history) to `path` atomically (a temporary file renamed).
  void save_checkpoint(const std::string& path) const;
  /// Continues from a checkpoint. Throws snnpilot::Error naming the file when it is unreadable or of
  /// another network kind or shape.
  void load_checkpoint(const std::string& path);

  /// Replaces the training data (the component, after new samples arrived); keeps parameters and state.
  void set_data(FlightSet train, FlightSet validation);

 private:
  void check_fits(const snn::NetworkParams& p, const std::string& what) const;
  /// The loss's unscored steps per sequence: skip_steps, or flight_start_skip_steps for a window at a
  /// flight's first sample.
  void set_skips(const std::vector<Window>& windows, SequenceBatch<float>& batch) const;
  Validation validate_part(const NetTensors<float>& params, TargetPart part, const LossOptions& loss);
  /// params_ as the integrator phase runs it: the readout columns of non-integrator neurons zeroed (or,
  /// `others`, those of the integrators: the separate path's second phase).
  const NetTensors<float>& integrator_view(bool others = false);
  /// Before the integrator phase: integrator rows whose input would saturate them (run_epoch's comment).
  void prepare_integrators();
  TrainConfig cfg_;
  FlightSet train_, val_;
  std::vector<Window> train_windows_, val_windows_;
  snn::NetworkParams base_;  // kind, names, scales, integrator masks
  Architecture arch_;
  NetTensors<float> params_, grad_, masks_;
  NetTensors<float> integrator_masks_, integrator_params_;  // the integrator phase's (run_epoch)
  NetTensors<float> others_masks_;  // integral_path=separate after the phase: the integrators frozen
  NetTensors<float> lr_scale_;      // per scalar: 1, or the integrator rows' size against a Kaiming row's
  LossOptions integrator_loss_;
  std::unique_ptr<BpttEngine<float>> engine_, val_engine_;
  std::unique_ptr<Optimizer> optimizer_;
  std::mt19937_64 rng_;
  SequenceBatch<float> batch_, val_batch_;
  Mat<float> val_y_;
  snn::NetworkParams best_;
  double best_loss_ = 0.0;
  int best_epoch_ = 0;
  int epoch_ = 0;
  int stale_validations_ = 0;
  double elapsed_s_ = 0.0;
  std::vector<EpochRecord> history_;
};

/// The history as CSV: epoch, train_loss, val_loss, lr, grad_norm, sample_steps_per_s, elapsed_s,
/// improved, then val_rmse_<output> and val_rho_<output> per output.
void write_history_csv(const std::string& path, const std::vector<EpochRecord>& history,
                       const std::vector<std::string>& output_names);

}  // namespace snnpilot::trainer
