#include "snnpilot/snn/init.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>

#include "snnpilot/snn/filter.hpp"

namespace snnpilot::snn {

double Rng::uniform() {
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double Rng::normal() {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  double u1 = 0.0;
  while (u1 <= 0.0) u1 = uniform();
  const double u2 = uniform();
  const double r = std::sqrt(-2.0 * std::log(u1));
  spare_ = r * std::sin(2.0 * std::numbers::pi * u2);
  has_spare_ = true;
  return r * std::cos(2.0 * std::numbers::pi * u2);
}

namespace {

constexpr float kLeakInitMean = 2.0f;  // σ(2) ≈ 0.88 (docs/method.md §1)
constexpr float kThresholdInit = 1.0f;

struct Amplitude {
  double offset, amplitude, noise;
};

Amplitude amplitude_of(std::string_view name) {
  if (name.starts_with("gyro.")) return {0.0, 150.0, 3.0};
  if (name == "acc.z") return {1.0, 0.2, 0.02};
  if (name.starts_with("acc.")) return {0.0, 0.3, 0.02};
  if (name == "controller.yawRate") return {0.0, 90.0, 0.0};
  if (name.starts_with("controller.")) return {0.0, 15.0, 0.0};
  if (name.starts_with("stateEstimate.")) return {0.0, 20.0, 0.1};
  return {0.0, 1.0, 0.0};
}

}  // namespace

Matrix kaiming_uniform(int rows, int cols, double gain, Rng& rng) {
  const double bound = gain / std::sqrt(static_cast<double>(std::max(cols, 1)));
  Matrix m(rows, cols);
  for (int j = 0; j < cols; ++j)
    for (int o = 0; o < rows; ++o) m(o, j) = static_cast<float>(rng.uniform(-bound, bound));
  return m;
}

LifLayerParams init_layer(const LayerSpec& ls, int n, int n_prev, int integrators, double weight_gain,
                          Rng& rng) {
  LifLayerParams l;
  l.name = ls.name;
  l.w_ff = kaiming_uniform(n, n_prev, weight_gain, rng);
  if (ls.direct_inputs > 0 && !ls.direct_input_optional)
    l.w_in = kaiming_uniform(n, ls.direct_inputs, weight_gain, rng);
  if (ls.recurrent) l.w_rec = kaiming_uniform(n, n, weight_gain, rng);
  l.leak_i.resize(n);
  l.leak_v.resize(n);
  for (int k = 0; k < n; ++k) l.leak_i[k] = static_cast<float>(rng.normal(kLeakInitMean, ls.leak_init_std));
  for (int k = 0; k < n; ++k) l.leak_v[k] = static_cast<float>(rng.normal(kLeakInitMean, ls.leak_init_std));
  l.threshold = Vector::Constant(n, kThresholdInit);
  l.integrator = Vector::Zero(n);
  for (int k = n - integrators; k < n; ++k) l.integrator[k] = 1.0f;
  return l;
}

NetworkParams init_params(NetworkKind kind, Rng& rng, const InitOptions& options) {
  const NetworkSpec& sp = network_spec(kind);
  NetworkParams p;
  p.kind = kind;
  p.name = std::string(to_string(kind));
  p.version = 1;
  const int n_in = static_cast<int>(sp.inputs.size());
  const int n_out = static_cast<int>(sp.outputs.size());
  p.input_scale.resize(n_in);
  for (int k = 0; k < n_in; ++k) p.input_scale[k] = sp.inputs[static_cast<std::size_t>(k)].scale;
  p.output_scale.resize(n_out);
  for (int k = 0; k < n_out; ++k) p.output_scale[k] = sp.outputs[static_cast<std::size_t>(k)].scale;
  int prev = sp.first_layer_inputs;
  for (const LayerSpec& ls : sp.layers) {
    const int n = ls.default_size;
    const int n_int = integrator_count(sp, p.layers.size(), n, options.integrators);
    p.layers.push_back(init_layer(ls, n, prev, n_int, options.weight_gain, rng));
    prev = n;
  }
  p.readout.w = kaiming_uniform(n_out, prev, options.weight_gain, rng);
  return p;
}

int integrator_count(const NetworkSpec& spec, std::size_t layer, int size, int wanted) {
  if (layer + 1 != spec.layers.size()) return 0;
  return std::clamp(wanted >= 0 ? wanted : spec.layers[layer].default_integrators, 0, size);
}

Matrix synthetic_inputs(NetworkKind kind, int steps, Rng& rng) {
  const NetworkSpec& sp = network_spec(kind);
  constexpr double kDt = kStepSeconds;
  Matrix x(static_cast<Eigen::Index>(sp.inputs.size()), steps);
  for (std::size_t c = 0; c < sp.inputs.size(); ++c) {
    const Amplitude a = amplitude_of(sp.inputs[c].name);
    double f[3], ph[3], w[3];
    for (int k = 0; k < 3; ++k) {
      f[k] = rng.uniform(0.2, 5.0);
      ph[k] = rng.uniform(0.0, 2.0 * std::numbers::pi);
      w[k] = rng.uniform(0.2, 1.0) / 2.2;
    }
    for (int t = 0; t < steps; ++t) {
      double v = a.offset;
      for (int k = 0; k < 3; ++k)
        v += a.amplitude * w[k] * std::sin(2.0 * std::numbers::pi * f[k] * t * kDt + ph[k]);
      v += a.noise * rng.normal();
      x(static_cast<Eigen::Index>(c), t) = static_cast<float>(v);
    }
  }
  return x;
}

Matrix run_sequence(const CompiledNetwork& net, const Matrix& inputs, std::vector<double>* layer_activity,
                    StepMode mode) {
  NetworkState st = net.make_state();
  Matrix out(net.n_outputs(), inputs.cols());
  std::vector<double> spikes(net.layers().size(), 0.0);
  Vector x(net.n_inputs());
  Vector y(net.n_outputs());
  for (Eigen::Index t = 0; t < inputs.cols(); ++t) {
    x = inputs.col(t);
    if (mode == StepMode::event)
      net.step_event(st, {x.data(), static_cast<std::size_t>(x.size())},
                     {y.data(), static_cast<std::size_t>(y.size())});
    else
      net.step_dense(st, {x.data(), static_cast<std::size_t>(x.size())},
                     {y.data(), static_cast<std::size_t>(y.size())});
    out.col(t) = y;
    for (std::size_t l = 0; l < spikes.size(); ++l) spikes[l] += st.last.spikes[l];
  }
  if (layer_activity) {
    layer_activity->resize(spikes.size());
    for (std::size_t l = 0; l < spikes.size(); ++l)
      (*layer_activity)[l] = inputs.cols() ? spikes[l] / (double(inputs.cols()) * net.layers()[l].n) : 0.0;
  }
  return out;
}

std::vector<float> tune_activity(NetworkParams& params, const Matrix& inputs, double target) {
  std::vector<float> gains;
  const NetworkParams original = params;
  for (std::size_t l = 0; l < params.layers.size(); ++l) {
    auto activity_at = [&](double g) {
      LifLayerParams& p = params.layers[l];
      const LifLayerParams& o = original.layers[l];
      p.w_ff = o.w_ff * static_cast<float>(g);
      p.w_in = o.w_in * static_cast<float>(g);
      p.w_rec = o.w_rec * static_cast<float>(g);
      for (const int k : fixed_integrators(original, l)) {  // the attitude filter keeps its weights
        p.w_ff.row(k) = o.w_ff.row(k);
        if (p.w_in.size()) p.w_in.row(k) = o.w_in.row(k);
        if (p.w_rec.size()) p.w_rec.row(k) = o.w_rec.row(k);
      }
      std::vector<double> act;
      run_sequence(*CompiledNetwork::compile(params), inputs, &act);
      return act[l];
    };
    // Bisection on log(gain): activity grows with the gain of the incoming weights.
    double lo = -6.0, hi = 6.0;  // gain 1/64 … 64
    for (int it = 0; it < 18; ++it) {
      const double mid = 0.5 * (lo + hi);
      if (activity_at(std::exp2(mid)) < target)
        lo = mid;
      else
        hi = mid;
    }
    const double g = std::exp2(0.5 * (lo + hi));
    activity_at(g);
    gains.push_back(static_cast<float>(g));
  }
  return gains;
}

}  // namespace snnpilot::snn
