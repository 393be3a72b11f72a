// Networks: the dense and event-driven paths agree, the step allocates nothing, bad input is handled,
// activity and synaptic operations are counted, the specs carry the Crazyflie column names.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>

#include "helpers.hpp"
#include "snnpilot/snn/network.hpp"

#include "alloc_counter.hpp"  // this binary's counting operator new

namespace snnpilot::snn {
namespace {

using test::in_span;
using test::out_span;
using test::tuned_params;

class BothPaths : public ::testing::TestWithParam<NetworkKind> {};

TEST_P(BothPaths, DenseAndEventDrivenGiveTheSameSpikesStatesAndOutputs) {
  // GIVEN a network spiking like a trained one and a long random flight-like input (plus white noise)
  const NetworkKind kind = GetParam();
  auto net = CompiledNetwork::compile(tuned_params(kind));
  Rng rng(11);
  const int steps = 20000;
  Matrix x = synthetic_inputs(kind, steps, rng);
  for (Eigen::Index k = 0; k < x.size(); ++k) x.data()[k] *= static_cast<float>(rng.uniform(0.5, 1.5));
  NetworkState a = net->make_state(), b = net->make_state();
  Vector in(net->n_inputs()), ya(net->n_outputs()), yb(net->n_outputs());
  std::int64_t ops_dense = 0, ops_event = 0;
  for (int t = 0; t < steps; ++t) {
    in = x.col(t);
    // WHEN both paths step from the same state
    net->step_dense(a, in_span(in), out_span(ya));
    net->step_event(b, in_span(in), out_span(yb));
    ops_dense += a.last.synaptic_ops;
    ops_event += b.last.synaptic_ops;
    // THEN outputs, spikes and membranes are equal (exactly: same additions in the same order)
    for (int o = 0; o < ya.size(); ++o) ASSERT_EQ(ya[o], yb[o]) << "t=" << t << " output " << o;
    for (std::size_t l = 0; l < a.layers.size(); ++l) {
      ASSERT_EQ(a.layers[l].s, b.layers[l].s) << "t=" << t << " layer " << l;
      ASSERT_EQ(a.layers[l].v, b.layers[l].v) << "t=" << t << " layer " << l;
      ASSERT_EQ(a.layers[l].n_active, b.layers[l].n_active);
    }
  }
  // AND the run had realistic activity, and the event path did a fraction of the dense additions
  EXPECT_GT(a.totals.activity(), 0.08);
  EXPECT_LT(a.totals.activity(), 0.35);
  EXPECT_LT(ops_event, ops_dense / 3);
}

INSTANTIATE_TEST_SUITE_P(Kinds, BothPaths,
                         ::testing::Values(NetworkKind::estimator, NetworkKind::controller,
                                           NetworkKind::merged),
                         [](const auto& info) { return std::string(to_string(info.param)); });

TEST(Network, StepNeverAllocates) {
  // GIVEN a merged network and its state made in advance
  auto net = CompiledNetwork::compile(tuned_params(NetworkKind::merged));
  NetworkState st = net->make_state();
  Rng rng(2);
  Matrix x = synthetic_inputs(NetworkKind::merged, 500, rng);
  Vector y(3);
  // WHEN 1000 steps run on each path
  g_allocations = 0;
  g_count_allocations = true;
  for (int t = 0; t < 1000; ++t) {
    std::span<const float> in(x.col(t % 500).data(), 9);
    if (t % 2)
      net->step_dense(st, in, out_span(y));
    else
      net->step_event(st, in, out_span(y));
  }
  g_count_allocations = false;
  // THEN nothing was allocated
  EXPECT_EQ(g_allocations.load(), 0);
}

TEST(Network, DenseOpsCountEveryWeightAndActivityIsReadOut) {
  // GIVEN the full merged network (6+3 → 150 → 150 rec → 130 rec → 3)
  auto net = CompiledNetwork::compile(tuned_params(NetworkKind::merged));
  NetworkState st = net->make_state();
  Vector in = Vector::Zero(9), y(3);
  in[5] = 1.0f;  // acc.z = 1 g
  // WHEN one dense step runs
  net->step_dense(st, in_span(in), out_span(y));
  // THEN every weight was added once: 150·6 + 150·150 + 150·150 + 130·150 + 130·9 + 130·130 + 3·130
  EXPECT_EQ(st.last.synaptic_ops,
            150 * 6 + 150 * 150 + 150 * 150 + 130 * 150 + 130 * 9 + 130 * 130 + 3 * 130);
  EXPECT_EQ(st.last.neurons, 430);
  int spikes = 0;
  for (auto& l : st.layers) spikes += static_cast<int>(l.s.sum());
  EXPECT_EQ(st.last.total_spikes(), spikes);
  EXPECT_EQ(st.totals.steps, 1u);
  EXPECT_EQ(st.totals.synaptic_ops, static_cast<std::uint64_t>(st.last.synaptic_ops));
}

TEST(Network, NonFiniteInputsReadAsZeroAndAreFlagged) {
  // GIVEN an estimator and two states
  auto net = CompiledNetwork::compile(tuned_params(NetworkKind::estimator));
  NetworkState a = net->make_state(), b = net->make_state();
  Vector bad(6), good(6), ya(2), yb(2);
  bad << NAN, 10.0f, INFINITY, 0.1f, -0.1f, 1.0f;
  good << 0.0f, 10.0f, 0.0f, 0.1f, -0.1f, 1.0f;
  // WHEN one steps with NaN/Inf and the other with zeros in their place
  const std::uint32_t flags = net->step_event(a, in_span(bad), out_span(ya));
  net->step_event(b, in_span(good), out_span(yb));
  // THEN the results are equal, finite, and the step is flagged
  EXPECT_TRUE(flags & kNonFiniteInput);
  EXPECT_EQ(ya, yb);
  EXPECT_TRUE(ya.allFinite());
}

TEST(Network, WrongSizesZeroTheOutputInsteadOfThrowing) {
  // GIVEN a controller and a state made for an estimator
  auto ctrl = CompiledNetwork::compile(tuned_params(NetworkKind::controller));
  auto est = CompiledNetwork::compile(tuned_params(NetworkKind::estimator));
  NetworkState wrong = est->make_state();
  Vector in = Vector::Ones(8), y = Vector::Constant(3, 42.0f);
  // WHEN it steps with it
  const std::uint32_t flags = ctrl->step_event(wrong, in_span(in), out_span(y));
  // THEN the call is flagged and outputs are zero
  EXPECT_TRUE(flags & kBadCall);
  EXPECT_EQ(y, Vector::Zero(3));
  // AND an input span of the wrong length is flagged too
  NetworkState right = ctrl->make_state();
  EXPECT_TRUE(ctrl->step_dense(right, std::span<const float>(in.data(), 7), out_span(y)) & kBadCall);
}

TEST(Network, ResetReturnsToTheInitialTrajectory) {
  // GIVEN a controller run for 300 steps, then reset
  auto net = CompiledNetwork::compile(tuned_params(NetworkKind::controller));
  Rng rng(5);
  Matrix x = synthetic_inputs(NetworkKind::controller, 300, rng);
  const Matrix first = run_sequence(*net, x);
  NetworkState st = net->make_state();
  Vector in(8), y(3);
  for (int t = 0; t < 300; ++t) {
    in = x.col(t);
    net->step_event(st, in_span(in), out_span(y));
  }
  st.reset();
  // WHEN the same inputs run again
  for (int t = 0; t < 300; ++t) {
    in = x.col(t);
    net->step_event(st, in_span(in), out_span(y));
    // THEN the outputs repeat exactly
    ASSERT_EQ(y, Vector(first.col(t))) << "t=" << t;
  }
}

TEST(Network, PrimeStepsItsInputThenClearsOnlyTheIntegrators) {
  // GIVEN a merged network (10 integrator neurons in its controller layer), one constant input, and a
  // copy of its state stepped by hand on that input
  auto net = CompiledNetwork::compile(tuned_params(NetworkKind::merged));
  Rng rng(5);
  const Vector in = synthetic_inputs(NetworkKind::merged, 1, rng).col(0);
  Vector y(net->n_outputs());
  NetworkState primed = net->make_state(), by_hand = net->make_state();
  constexpr int kSteps = 40;
  for (int t = 0; t < kSteps; ++t) net->step_event(by_hand, in_span(in), out_span(y));
  // WHEN the network is primed for as many steps
  net->prime(primed, in_span(in), out_span(y), kSteps);
  // THEN the LIF neurons hold the stepped state, the integrators are zero, and no step was counted
  int integrators = 0, lif_nonzero = 0;
  for (std::size_t l = 0; l < primed.layers.size(); ++l) {
    const LifLayerState &p = primed.layers[l], &h = by_hand.layers[l];
    int spikes = 0;
    for (int k = 0; k < p.size(); ++k) {
      spikes += p.s[k] != 0.0f;
      if (net->params().layers[l].is_integrator(k)) {
        ++integrators;
        EXPECT_EQ(p.i[k], 0.0f);
        EXPECT_EQ(p.v[k], 0.0f);
        EXPECT_EQ(p.s[k], 0.0f);
      } else {
        ASSERT_EQ(p.v[k], h.v[k]) << l << " " << k;
        ASSERT_EQ(p.i[k], h.i[k]) << l << " " << k;
        lif_nonzero += p.v[k] != 0.0f;
      }
    }
    EXPECT_EQ(p.n_active, spikes) << "active list in step with the spikes, layer " << l;
  }
  EXPECT_EQ(integrators, 10);
  EXPECT_GT(lif_nonzero, 0);
  EXPECT_EQ(primed.totals.steps, 0u);
  // AND a hand-stepped integrator was not zero, so the clearing did something
  bool integrated = false;
  const auto& last = by_hand.layers.back();
  for (int k = 0; k < last.size(); ++k)
    integrated |= net->params().layers.back().is_integrator(k) && (last.v[k] != 0.0f || last.i[k] != 0.0f);
  EXPECT_TRUE(integrated);
}

TEST(Network, OutputsAreInCrazyflieUnits) {
  // GIVEN a controller whose readout is all zero except one weight of 1 from neuron 0 to the roll output
  NetworkParams p = tuned_params(NetworkKind::controller);
  p.readout.w.setZero();
  p.readout.w(0, 0) = 1.0f;
  auto net = CompiledNetwork::compile(p);
  NetworkState st = net->make_state();
  st.layers[0].s.setZero();
  Vector in = Vector::Zero(8), y(3);
  // WHEN neuron 0 spikes
  for (int t = 0; t < 2000 && st.layers[0].s[0] == 0; ++t) {
    in[0] = 20.0f * static_cast<float>(t % 50);
    net->step_event(st, in_span(in), out_span(y));
  }
  ASSERT_EQ(st.layers[0].s[0], 1.0f) << "neuron 0 never spiked; pick other inputs";
  // THEN the roll torque is 1 / 5e-5 = 20000 command units (docs/method.md §2 output scale)
  EXPECT_NEAR(y[0], 20000.0f, 0.01f);
  EXPECT_EQ(y[1], 0.0f);
}

TEST(Spec, ColumnsUseCrazyflieLogNamesAndReferenceScalings) {
  // GIVEN the three specs  WHEN their columns are read  THEN they match docs/method.md §2 and §7
  const NetworkSpec& e = network_spec(NetworkKind::estimator);
  EXPECT_EQ(e.input_names(),
            (std::vector<std::string>{"gyro.x", "gyro.y", "gyro.z", "acc.x", "acc.y", "acc.z"}));
  EXPECT_FLOAT_EQ(e.inputs[0].scale, 0.01f);
  EXPECT_FLOAT_EQ(e.inputs[5].scale, 0.3f);
  EXPECT_EQ(e.output_names(), (std::vector<std::string>{"stateEstimate.pitch", "stateEstimate.roll"}));
  EXPECT_FLOAT_EQ(e.outputs[0].scale, 0.05f);
  const NetworkSpec& c = network_spec(NetworkKind::controller);
  EXPECT_EQ(c.inputs.size(), 8u);
  EXPECT_EQ(c.input_index("controller.roll"), 0);
  EXPECT_EQ(c.input_index("stateEstimate.roll"), 7);
  EXPECT_FLOAT_EQ(c.inputs[3].scale, 0.03f);
  EXPECT_FLOAT_EQ(c.outputs[2].scale, 5e-5f);
  EXPECT_EQ(c.outputs[2].name, "pid_rate.yaw_output");
  EXPECT_EQ(c.target_subtract[0], "pid_rate.roll_outI");
  EXPECT_EQ(c.layers[0].default_integrators, 10);
  const NetworkSpec& m = network_spec(NetworkKind::merged);
  EXPECT_EQ(m.inputs.size(), 9u);
  EXPECT_EQ(m.layers.size(), 3u);
  EXPECT_EQ(m.layers[2].direct_inputs, 9);
}

TEST(Init, SameSeedSameParametersDifferentSeedDifferent) {
  // GIVEN two generators with one seed and one with another
  Rng a(42), b(42), c(43);
  // WHEN controllers are initialised from them
  const NetworkParams pa = init_params(NetworkKind::controller, a);
  const NetworkParams pb = init_params(NetworkKind::controller, b);
  const NetworkParams pc = init_params(NetworkKind::controller, c);
  // THEN the first two are identical and the third is not; leaks ~ N(2, 1), θ = 1, 10 integrators
  EXPECT_EQ(pa.layers[0].w_ff, pb.layers[0].w_ff);
  EXPECT_EQ(pa.layers[0].leak_v, pb.layers[0].leak_v);
  EXPECT_NE(pa.layers[0].w_rec, pc.layers[0].w_rec);
  EXPECT_NEAR(pa.layers[0].leak_i.mean(), 2.0f, 0.3f);
  EXPECT_EQ(pa.layers[0].threshold, Vector::Ones(130));
  EXPECT_EQ(pa.layers[0].integrator_count(), 10);
  const float bound = 1.0f / std::sqrt(130.0f);
  EXPECT_LE(pa.layers[0].w_rec.cwiseAbs().maxCoeff(), bound);
}

TEST(Init, IntegratorNeuronsGoToTheLastLayerOnly) {
  Rng rng(3);
  // The controller: the paper's 10 in its one layer by default.
  EXPECT_EQ(init_params(NetworkKind::controller, rng).layers[0].integrator_count(), 10);
  // The estimator: none by default; asked for, in the recurrent layer that feeds the readout, never in l1.
  EXPECT_EQ(init_params(NetworkKind::estimator, rng).layers[1].integrator_count(), 0);
  InitOptions o;
  o.integrators = 20;
  const NetworkParams est = init_params(NetworkKind::estimator, rng, o);
  EXPECT_EQ(est.layers[0].integrator_count(), 0);
  EXPECT_EQ(est.layers[1].integrator_count(), 20);
  for (int k = 130; k < 150; ++k) EXPECT_TRUE(est.layers[1].is_integrator(k)) << k;
  // More than the layer holds: the whole layer.
  o.integrators = 1000;
  EXPECT_EQ(init_params(NetworkKind::controller, rng, o).layers[0].integrator_count(), 130);
}

}  // namespace
}  // namespace snnpilot::snn
