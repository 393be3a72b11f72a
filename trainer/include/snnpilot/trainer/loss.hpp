// Losses over batches of sequences (layout of bptt.hpp: column t·B + b), with their gradients.
//   MSE        mean over steps ≥ skip, sequences and outputs of w·(y − ŷ)², w = 1 + w_big·|ŷ| (w_big = 0:
//              the plain MSE; above 0 the rare large targets of big manoeuvres weigh more than the many
//              small ones of a hover)
//   smooth-L1  the same mean of ½d²/β for |d| < β, |d| − ½β otherwise (PyTorch's SmoothL1Loss)
//   Pearson    1 − mean over sequences and outputs of ρ, the correlation along time (steps ≥ skip) of
//              the mean-centred y and ŷ: ρ = Σ a·c / (‖a‖·‖c‖ + ε)
//   activity   mean over sequences of Σ_layers max(0, r − r*)², r the fraction of a layer's LIF neurons
//              that spike per step over the sequence (integrator neurons not counted: their rate is the
//              integral they carry), r* the target; computed by the engine from the spikes
//   low-pass   mean over steps ≥ skip, sequences and outputs of z², z the error d = y − ŷ through a
//              first-order low-pass from zero at the first scored step (z ← a·z + (1 − a)·d,
//              a = exp(−2 ms / τ)): the slow part of the error (a bias held over a hold), which the per-step
//              terms weigh no more than the spike noise a closed loop filters out anyway
//   difference mean over steps > skip, sequences and outputs of (Δy − Δŷ)², Δy_t = y_t − y_{t−1}: the
//              error in how the output changes from step to step, which the D part of a PID target is
//              (a network that copies P and not D has this term's full weight of the D part left)
//   total      w_mse·MSE + w_l1·smooth-L1 + w_p·(1 − ρ̄) + w_a·activity + w_lp·low-pass + w_Δ·difference
//              (the paper: MSE + ½(1 − ρ))
#pragma once

#include <vector>

#include "snnpilot/trainer/tensors.hpp"

namespace snnpilot::trainer {

struct LossOptions {
  double mse_weight = 1.0;
  double mse_target_weight = 0.0;  ///< w_big: each MSE element weighs 1 + w_big·|target| (0: plain MSE)
  double smooth_l1_weight = 0.0;
  double pearson_weight = 0.5;
  double smooth_l1_beta = 1.0;
  double pearson_eps = 1e-8;
  int skip_steps = 0;              ///< the first steps of every sequence are not scored (the state settles)
  double activity_weight = 0.0;    ///< w_a: weight of the activity penalty (0: off)
  double activity_target = 0.15;   ///< r*: spiking fraction per step a layer may reach without penalty
  double lowpass_weight = 0.0;     ///< w_lp: weight of the low-pass error term (0: off)
  double lowpass_tau_ms = 200.0;   ///< τ of its low-pass
  double difference_weight = 0.0;  ///< w_Δ: weight of the step-difference error term (0: off)
};

/// The parts of a loss. Parts of chunks of one batch add up (each is already divided by the batch's
/// total counts); total() combines them.
struct LossValue {
  double mse = 0.0;
  double smooth_l1 = 0.0;
  double rho = 0.0;         ///< mean Pearson correlation (a chunk's share of it)
  double activity = 0.0;    ///< the activity penalty before its weight (a chunk's share); 0 when off
  double lowpass = 0.0;     ///< the low-pass error term before its weight; 0 when off
  double difference = 0.0;  ///< the step-difference error term before its weight; 0 when off
  /// Spiking fraction per neuron and step over every layer (all neurons; a chunk's share): always from
  /// evaluate(), from loss_and_gradient() only with the penalty on (0 otherwise).
  double spike_rate = 0.0;
  double total(const LossOptions& o) const {
    return o.mse_weight * mse + o.smooth_l1_weight * smooth_l1 + o.pearson_weight * (1.0 - rho) +
           o.activity_weight * activity + o.lowpass_weight * lowpass + o.difference_weight * difference;
  }
  LossValue& operator+=(const LossValue& b) {
    mse += b.mse;
    smooth_l1 += b.smooth_l1;
    rho += b.rho;
    activity += b.activity;
    lowpass += b.lowpass;
    difference += b.difference;
    spike_rate += b.spike_rate;
    return *this;
  }
};

/// Loss of `batch` sequences of `steps` steps that are part of a batch of `total_batch` sequences, and
/// (when grad is not null) dL/dy into *grad (resized if needed; no allocation when it fits).
template <class S>
LossValue sequence_loss(const Mat<S>& y, const Mat<S>& target, int steps, int batch, int total_batch,
                        const LossOptions& options, Mat<S>* grad);

/// The same with a skip per sequence: sequence b is scored from step skips[b] (options.skip_steps is
/// not used). `total_scored` = Σ over the whole batch (all chunks) of the scored steps per sequence, the
/// MSE/smooth-L1 denominator (÷ outputs); the Pearson mean is over total_batch sequences as above.
template <class S>
LossValue sequence_loss(const Mat<S>& y, const Mat<S>& target, int steps, int batch, double total_scored,
                        const std::vector<int>& skips, int total_batch, const LossOptions& options,
                        Mat<S>* grad);

}  // namespace snnpilot::trainer
