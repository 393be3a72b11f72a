// CUBA-LIF layers: parameters, state and the one-step equations (docs/method.md §1).
//
// This header is the single definition of what a layer computes. The runtime (dense and event-driven
// paths) and the trainer (BPTT) both use it, so that what is trained is exactly what runs.
//
// clang-format off
// One step (one 2 ms tick) of neuron k of a layer, in this order:
//   I_in = W_ff·x + W_in·u + W_rec·s_prev     (no biases; accumulated in that order, columns in index order)
//   i    ← i·σ(a_i) + I_in
//   v    ← v·σ(a_v)·(1 − s_prev) + i         (hard reset through the previous spike)
//   s    = H(v − relu(θ)),                   H(x) = 1 only for x > 0
// Integrator neurons (mask `integrator` = 1): σ(a_i) = σ(a_v) = 1 and θ = 1 regardless of the raw values,
// soft reset and a floor at zero:
//   i    ← i + I_in
//   v    ← max(0, v + i − θ·s_prev)
//   s    = H(v − θ)
// clang-format on
// Both kinds: i and v are clamped to ±kStateLimit (a bound a working network never reaches; it keeps the
// state finite whatever the weights, so a step never produces NaN/Inf).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace snnpilot::snn {

/// Column-major float32 matrix: column j holds the outgoing weights of presynaptic neuron (or input) j.
using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::ColMajor>;
using Vector = Eigen::Matrix<float, Eigen::Dynamic, 1>;

/// |i| and |v| never exceed this (see the header comment). Unit: the network's normalised current.
inline constexpr float kStateLimit = 1.0e6f;

/// Logistic function applied to the raw leak parameters. Float, as the runtime uses it.
inline float sigmoid(float raw) {
  return 1.0f / (1.0f + std::exp(-raw));
}
/// Threshold transform applied to the raw threshold parameters.
inline float relu(float raw) {
  return raw > 0.0f ? raw : 0.0f;
}

/// Learnable parameters of one CUBA-LIF layer of N neurons. Every member is a named tensor of the blob
/// (`<layer>.<member>`). Empty matrices (0×0) mean "no such connection".
struct LifLayerParams {
  std::string name;   ///< e.g. "est.l1"; the blob tensor prefix
  Matrix w_ff;        ///< N × N_prev: from the previous layer's spikes; for the first layer
                      ///< N × spec.first_layer_inputs (the linear input projection, applied to the
                      ///< leading columns of the scaled network input)
  Matrix w_in;        ///< N × n_inputs or empty: direct analog input (merged controller layer only)
  Matrix w_rec;       ///< N × N or empty: recurrent weights from this layer's previous spikes
  Vector leak_i;      ///< N raw synaptic-current leaks (σ applied); ignored for integrator neurons
  Vector leak_v;      ///< N raw membrane leaks (σ applied); ignored for integrator neurons
  Vector threshold;   ///< N raw thresholds (relu applied); ignored for integrator neurons
  Vector integrator;  ///< N flags: 1 = integrator neuron, 0 = LIF

  int size() const { return static_cast<int>(leak_i.size()); }
  bool recurrent() const { return w_rec.size() > 0; }
  bool has_direct_input() const { return w_in.size() > 0; }
  bool is_integrator(int k) const { return integrator[k] != 0.0f; }
  int integrator_count() const;
};

/// State of one layer. Starts at zero (reset()).
struct LifLayerState {
  Vector i;  ///< synaptic current
  Vector v;  ///< membrane potential
  Vector s;  ///< spikes of the last step, 0 or 1
  /// Indices k with s[k] = 1, in increasing order: active[0 .. n_active). Maintained by every step;
  /// call sync_active() after writing `s` by hand.
  std::vector<std::int32_t> active;
  std::int32_t n_active = 0;

  explicit LifLayerState(int n = 0) { resize(n); }
  void resize(int n);
  void reset();
  void sync_active();
  int size() const { return static_cast<int>(i.size()); }
};

/// Per-neuron constants derived from the raw parameters, the form the step uses.
struct NeuronCoefficients {
  float alpha_i;  ///< σ(a_i), 1 for integrators
  float alpha_v;  ///< σ(a_v), 1 for integrators
  float theta;    ///< relu(θ), 1 for integrators
  float hard;     ///< 1: hard reset (LIF); 0: soft reset (integrator)
  float soft;     ///< θ subtracted on a previous spike: 0 (LIF) or θ (integrator)
  float floor;    ///< lower bound of v: −kStateLimit (LIF) or 0 (integrator)
};

NeuronCoefficients neuron_coefficients(const LifLayerParams& p, int k);

/// The neuron equations for one neuron and one step (see the header comment). `input` is I_in.
/// Returns the new spike. The LIF case reduces exactly (bit for bit) to the reference equations:
/// hard·s = s, soft·s = +0 and max(v, −kStateLimit) = v in range.
inline float lif_neuron_update(float& i, float& v, float s_prev, float input, float alpha_i, float alpha_v,
                               float theta, float hard, float soft, float floor) {
  float ik = i * alpha_i + input;
  ik = ik > -kStateLimit ? ik : -kStateLimit;  // written so that NaN maps to the bound
  ik = ik < kStateLimit ? ik : kStateLimit;
  float vk = v * alpha_v * (1.0f - hard * s_prev) + ik - soft * s_prev;
  vk = vk > floor ? vk : floor;
  vk = vk < kStateLimit ? vk : kStateLimit;
  i = ik;
  v = vk;
  return vk > theta ? 1.0f : 0.0f;
}

inline float lif_neuron_update(float& i, float& v, float s_prev, float input, const NeuronCoefficients& c) {
  return lif_neuron_update(i, v, s_prev, input, c.alpha_i, c.alpha_v, c.theta, c.hard, c.soft, c.floor);
}

/// Linear readout y = W·s from the last layer's spikes (no leak, no bias).
struct ReadoutParams {
  Matrix w;  ///< n_outputs × N_last; tensor "readout.w"
};

}  // namespace snnpilot::snn
