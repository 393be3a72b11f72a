// The neuron equations (lif.hpp) against their analytic behaviour and the reference formulation of
// docs/method.md §1 / the anchors (dense_step.c, torch_bptt.py).
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"
#include "snnpilot/snn/lif.hpp"
#include "snnpilot/snn/network.hpp"

namespace snnpilot::snn {
namespace {

// A one-layer controller-shaped network whose single layer we drive directly.
NetworkParams single_layer(int n, float leak_raw, float theta_raw, bool integrator) {
  NetworkParams p;
  p.kind = NetworkKind::controller;
  p.name = "test";
  p.input_scale = Vector::Ones(8);
  p.output_scale = Vector::Ones(3);
  LifLayerParams l;
  l.name = "ctrl.l1";
  l.w_ff = Matrix::Zero(n, 8);
  l.w_ff.col(0).setOnes();  // input 0 drives every neuron with weight 1
  l.w_rec = Matrix::Zero(n, n);
  l.leak_i = Vector::Constant(n, leak_raw);
  l.leak_v = Vector::Constant(n, leak_raw);
  l.threshold = Vector::Constant(n, theta_raw);
  l.integrator = Vector::Constant(n, integrator ? 1.0f : 0.0f);
  p.layers.push_back(l);
  p.readout.w = Matrix::Zero(3, n);
  p.readout.w.row(0).setOnes();
  return p;
}

struct Driver {
  std::shared_ptr<const CompiledNetwork> net;
  NetworkState st;
  explicit Driver(const NetworkParams& p) : net(CompiledNetwork::compile(p)), st(net->make_state()) {}
  float step(float x0) {
    Vector in = Vector::Zero(8), out(3);
    in[0] = x0;
    net->step_event(st, test::in_span(in), test::out_span(out));
    return out[0];
  }
};

TEST(Lif, SynapticCurrentDecaysGeometricallyWithoutInput) {
  // GIVEN a LIF neuron with raw leak 2 (σ(2) ≈ 0.8808) and a threshold too high to spike
  Driver d(single_layer(1, 2.0f, 1e9f, false));
  const double a = 1.0 / (1.0 + std::exp(-2.0));
  // WHEN one unit pulse arrives and nothing after
  d.step(1.0f);
  // THEN i(t) = a^t and v(t) = Σ_{k≤t} a^(t−k)·i(k) = (t+1)·a^t, to float rounding
  for (int t = 1; t <= 40; ++t) {
    d.step(0.0f);
    const double i = std::pow(a, t);
    EXPECT_NEAR(d.st.layers[0].i[0], i, 1e-5 * (1 + i)) << "t=" << t;
    EXPECT_NEAR(d.st.layers[0].v[0], (t + 1) * i, 1e-5 * (1 + (t + 1) * i)) << "t=" << t;
  }
  EXPECT_EQ(d.st.totals.spikes, 0u);
}

TEST(Lif, StepMatchesTheAnchorEquationsBitForBit) {
  // GIVEN 64 neurons with random leaks/thresholds and a random input sequence
  Rng rng(3);
  NetworkParams p = single_layer(64, 2.0f, 1.0f, false);
  for (int k = 0; k < 64; ++k) {
    p.layers[0].leak_i[k] = static_cast<float>(rng.normal(2, 1));
    p.layers[0].leak_v[k] = static_cast<float>(rng.normal(2, 1));
    p.layers[0].threshold[k] = static_cast<float>(rng.uniform(-0.2, 1.5));  // some negative: relu → 0
  }
  Driver d(p);
  std::vector<float> i(64, 0.f), v(64, 0.f), s(64, 0.f);
  for (int t = 0; t < 500; ++t) {
    const float x = static_cast<float>(rng.uniform(-0.5, 1.0));
    // WHEN the runtime steps and the equations of dense_step.c / torch_bptt.py are evaluated by hand
    d.step(x);
    for (int k = 0; k < 64; ++k) {
      const float ai = 1.0f / (1.0f + std::exp(-p.layers[0].leak_i[k]));
      const float av = 1.0f / (1.0f + std::exp(-p.layers[0].leak_v[k]));
      const float th = std::max(p.layers[0].threshold[k], 0.0f);
      i[k] = i[k] * ai + x;
      v[k] = v[k] * av * (1.0f - s[k]) + i[k];
      s[k] = v[k] > th ? 1.0f : 0.0f;
    }
    // THEN state and spikes are identical
    for (int k = 0; k < 64; ++k) {
      ASSERT_EQ(d.st.layers[0].i[k], i[k]) << "t=" << t << " k=" << k;
      ASSERT_EQ(d.st.layers[0].v[k], v[k]) << "t=" << t << " k=" << k;
      ASSERT_EQ(d.st.layers[0].s[k], s[k]) << "t=" << t << " k=" << k;
    }
  }
  EXPECT_GT(d.st.totals.spikes, 0u);
}

TEST(Lif, HardResetUsesThePreviousSpike) {
  // GIVEN a neuron with no leak to speak of (raw 20: σ ≈ 1) and θ = 1
  Driver d(single_layer(1, 20.0f, 1.0f, false));
  // WHEN a constant input of 0.6 arrives
  d.step(0.6f);  // i = 0.6, v = 0.6
  EXPECT_EQ(d.st.layers[0].s[0], 0.0f);
  d.step(0.0f);  // i = 0.6, v = 1.2 > 1 → spike
  EXPECT_EQ(d.st.layers[0].s[0], 1.0f);
  // THEN the next step starts the membrane from zero: v = 0·(1 − 1) + i
  d.step(0.0f);
  EXPECT_FLOAT_EQ(d.st.layers[0].v[0], d.st.layers[0].i[0]);
}

TEST(Lif, IntegratorSpikeRateFollowsItsAccumulatedInput) {
  // GIVEN an integrator neuron (leaks and θ fixed to 1 whatever the raw values, soft reset, v ≥ 0)
  Driver d(single_layer(1, -3.0f, 7.0f, true));
  // WHEN it receives a single pulse of 0.25 (i integrates to 0.25 and stays)
  d.step(0.25f);
  int spikes = 0;
  for (int t = 0; t < 400; ++t) {
    d.step(0.0f);
    spikes += d.st.layers[0].s[0] > 0;
  }
  // THEN it fires at rate i = 0.25 (v gains 0.25 a step, loses θ = 1 per spike): 100 of 400, ±1
  EXPECT_NEAR(spikes, 100, 1);
  EXPECT_GE(d.st.layers[0].v[0], 0.0f);
  // AND a negative pulse never drives v below zero
  d.step(-10.0f);
  for (int t = 0; t < 5; ++t) d.step(0.0f);
  EXPECT_EQ(d.st.layers[0].v[0], 0.0f);
}

TEST(Lif, HugeWeightsNeverMakeTheStateOrOutputNonFinite) {
  // GIVEN weights of 1e30 (valid floats, absurd values)
  NetworkParams p = single_layer(8, 2.0f, 1.0f, false);
  p.layers[0].w_ff.col(0).setConstant(1e30f);
  p.layers[0].w_rec.setConstant(-1e30f);
  p.readout.w.setConstant(1e30f);
  Driver d(p);
  // WHEN it is driven hard
  for (int t = 0; t < 50; ++t) {
    const float y = d.step(t % 2 ? 1e30f : -1e30f);
    // THEN the state stays within ±kStateLimit and the output is finite
    ASSERT_TRUE(std::isfinite(y));
    for (int k = 0; k < 8; ++k) {
      ASSERT_LE(std::abs(d.st.layers[0].v[k]), kStateLimit);
      ASSERT_LE(std::abs(d.st.layers[0].i[k]), kStateLimit);
    }
  }
}

}  // namespace
}  // namespace snnpilot::snn
