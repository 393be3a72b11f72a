// Small helpers shared by the trainer tests: random tensors and tiny architectures.
#pragma once

#include <random>

#include "snnpilot/trainer/tensors.hpp"

namespace snnpilot::trainer::testing {

/// 3 inputs (the first layer reads the first 2, as the merged network's estimator layers read the IMU
/// columns only) → 4 feed-forward LIF → 5 recurrent LIF with direct input of all 3 (the last 2 are
/// integrators) → 2 outputs.
inline Architecture tiny_architecture() {
  Architecture a;
  a.names = {"t.l1", "t.l2"};
  a.sizes = {4, 5};
  a.recurrent = {false, true};
  a.direct_input = {false, true};
  a.integrator = {Vec<float>::Zero(4), Vec<float>::Zero(5)};
  a.integrator[1][3] = a.integrator[1][4] = 1.0f;
  a.n_inputs = 3;
  a.n_outputs = 2;
  a.first_layer_inputs = 2;
  return a;
}

template <class S>
NetTensors<S> random_tensors(const Architecture& a, std::mt19937_64& rng, double weight = 1.0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  NetTensors<S> t;
  for (int l = 0; l < a.layer_count(); ++l) {
    const int rows = a.sizes[l], cols = a.input_size(l);
    LayerTensors<S> x;
    x.w_ff = Mat<S>::NullaryExpr(rows, cols, [&] { return S(weight * u(rng)); });
    if (a.direct_input[l]) x.w_in = Mat<S>::NullaryExpr(rows, a.n_inputs, [&] { return S(weight * u(rng)); });
    if (a.recurrent[l]) x.w_rec = Mat<S>::NullaryExpr(rows, rows, [&] { return S(weight * u(rng)); });
    x.leak_i = Vec<S>::NullaryExpr(rows, [&] { return S(2.0 + 0.5 * n(rng)); });
    x.leak_v = Vec<S>::NullaryExpr(rows, [&] { return S(2.0 + 0.5 * n(rng)); });
    x.threshold = Vec<S>::NullaryExpr(rows, [&] { return S(0.7 + 0.3 * u(rng)); });
    t.layers.push_back(x);
  }
  t.readout = Mat<S>::NullaryExpr(a.n_outputs, a.sizes.back(), [&] { return S(u(rng)); });
  return t;
}

}  // namespace snnpilot::trainer::testing
