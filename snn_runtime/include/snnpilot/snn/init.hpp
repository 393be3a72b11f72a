// Random parameters and synthetic input sequences. All randomness comes from a Rng passed in, seeded
// by the caller; the same seed gives the same bytes on every platform (no std:: distributions).
#pragma once

#include <cstdint>
#include <random>

#include "snnpilot/snn/network.hpp"

namespace snnpilot::snn {

/// Seeded generator (std::mt19937_64, whose output sequence the standard fixes) with portable
/// uniform and normal draws.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}
  /// Uniform in [0, 1), 53 random bits.
  double uniform();
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Standard normal (Box–Muller).
  double normal();
  double normal(double mean, double stddev) { return mean + stddev * normal(); }
  std::uint64_t next() { return engine_(); }

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

struct InitOptions {
  /// Multiplies every Kaiming-uniform weight bound (1/sqrt(fan_in), PyTorch's nn.Linear default).
  float weight_gain = 1.0f;
  /// Integrator neurons of the network's last layer (its last neurons); -1: the spec's default (the
  /// paper's 10 in the controller layer, none in the estimator).
  int integrators = -1;
};

/// Integrator neurons of layer `layer` of `spec` when `wanted` are asked for (-1: the default): only the
/// last layer (the one feeding the readout) has them, at most its size.
int integrator_count(const NetworkSpec& spec, std::size_t layer, int size, int wanted);

/// rows × cols weights ~ U(−b, b), b = gain / sqrt(max(cols, 1)) (Kaiming-uniform), drawn column by column.
Matrix kaiming_uniform(int rows, int cols, double gain, Rng& rng);

/// A fresh layer of `ls` with `n` neurons after a layer (or input projection) of `n_prev`, as
/// init_params makes it: w_ff, w_in (unless the layer has no direct inputs or they are optional) and w_rec
/// (recurrent layers) Kaiming-uniform, in that order, then raw leaks ~ N(2, ls.leak_init_std) (all of
/// leak_i, then all of leak_v), raw thresholds 1, its last `integrators` neurons integrators.
LifLayerParams init_layer(const LayerSpec& ls, int n, int n_prev, int integrators, double weight_gain,
                          Rng& rng);

/// Parameters of a fresh network of `kind` at the paper's sizes (docs/method.md §1): raw leaks ~ N(2, std)
/// with std 0.5 (estimator layers) or 1 (controller layer), raw thresholds 1, weights Kaiming-uniform,
/// readout Kaiming-uniform, scalings of docs/method.md §2.
NetworkParams init_params(NetworkKind kind, Rng& rng, const InitOptions& options = {});

/// A synthetic sequence in Crazyflie units (n_inputs × steps, one column per 2 ms step): per column a
/// sum of three sinusoids (0.2–5 Hz) plus noise, with amplitudes of manual flight (gyro ±150 deg/s,
/// acc.x/y ±0.3 g, acc.z 1 ± 0.2 g, roll/pitch setpoints ±15°, yaw rate ±90 deg/s, attitude ±20°).
Matrix synthetic_inputs(NetworkKind kind, int steps, Rng& rng);

/// Runs `params` over `inputs` (n_inputs × steps) from a zero state; returns the outputs (n_outputs ×
/// steps, Crazyflie units) and optionally the mean activity of each layer.
Matrix run_sequence(const CompiledNetwork& net, const Matrix& inputs,
                    std::vector<double>* layer_activity = nullptr, StepMode mode = StepMode::event);

/// Random weights do not spike like a trained network. This scales the incoming weights (w_ff, w_in,
/// w_rec) of each layer in turn by one factor, found by bisection, so that the layer's mean activity over
/// `inputs` is `target` (a trained network of the paper spikes ≈15 %). Returns the factors.
std::vector<float> tune_activity(NetworkParams& params, const Matrix& inputs, double target);

}  // namespace snnpilot::snn
