// merge(estimator, controller): the merged network computes the estimator → controller composition.
#include <gtest/gtest.h>

#include <cmath>

#include "helpers.hpp"
#include "snnpilot/snn/errors.hpp"
#include "snnpilot/snn/filter.hpp"
#include "snnpilot/snn/merge.hpp"
#include "snnpilot/snn/pid_integral.hpp"

namespace snnpilot::snn {
namespace {

using test::in_span;
using test::out_span;
using test::tuned_params;

class MergeComposition : public ::testing::TestWithParam<int> {};

// W_i·(W_o·s) and (W_i·W_o)·s differ by float rounding, so a membrane that lands within an ulp of its
// threshold can spike in one network and not the other (with these random networks: in roughly one seed
// of four within 10,000 steps). Such a flip is not an error of the merge; the test accepts it only when the
// neuron is within 1e-4 of its threshold, copies the composition's controller state into the merged
// network, and requires flips to stay rare. Every other step must agree to float rounding.
TEST_P(MergeComposition, MergedTorquesEqualTheEstimatorControllerCompositionOver10000RandomSteps) {
  // GIVEN an estimator and a controller spiking like trained networks, and their merge
  // (seeds 5 and 6: with the hand-set integrator pairs, the estimator's direct input among them)
  const int seed = GetParam();
  NetworkParams ep = tuned_params(NetworkKind::estimator, 100 + seed);
  NetworkParams cp = tuned_params(NetworkKind::controller, 200 + seed);
  if (seed >= 5) {
    add_attitude_filter(ep, {.pairs_per_axis = 4});
    add_pid_integral(cp, {.pairs = 1});
  }
  auto est = CompiledNetwork::compile(ep);
  auto ctrl = CompiledNetwork::compile(cp);
  auto merged = CompiledNetwork::compile(merge(ep, cp));
  EXPECT_EQ(merged->params().layer_sizes(), (std::vector<int>{150, 150, 130}));
  const CompiledLayer& mc = merged->layers()[2];
  NetworkState es = est->make_state(), cs = ctrl->make_state(), ms = merged->make_state();
  const NetworkSpec& csp = network_spec(NetworkKind::controller);
  const NetworkSpec& esp = network_spec(NetworkKind::estimator);
  Rng rng(1000 + seed);
  Vector imu(6), sp(3), att(2), cin(8), min(9), torque_c(3), torque_m(3);
  constexpr double kLifTol = 1e-4;         // relative, membrane of a LIF neuron
  constexpr double kIntegratorTol = 1e-2;  // relative, membrane of an integrator after up to 10,000 steps
  int flips = 0;
  double max_rel = 0.0, max_dv = 0.0;
  for (int t = 0; t < 10000; ++t) {
    // Random IMU (deg/s, g) and setpoints (deg, deg/s), independent every step.
    for (int k = 0; k < 3; ++k) imu[k] = static_cast<float>(rng.uniform(-250, 250));
    imu[3] = static_cast<float>(rng.uniform(-0.5, 0.5));
    imu[4] = static_cast<float>(rng.uniform(-0.5, 0.5));
    imu[5] = static_cast<float>(rng.uniform(0.5, 1.5));
    sp << static_cast<float>(rng.uniform(-20, 20)), static_cast<float>(rng.uniform(-20, 20)),
        static_cast<float>(rng.uniform(-120, 120));
    // WHEN the estimator's output (deg) feeds the controller's attitude inputs in the same step ...
    est->step_event(es, in_span(imu), out_span(att));
    cin << sp[0], sp[1], sp[2], imu[0], imu[1], imu[2], 0.0f, 0.0f;
    cin[csp.input_index("stateEstimate.pitch")] = att[esp.output_index("stateEstimate.pitch")];
    cin[csp.input_index("stateEstimate.roll")] = att[esp.output_index("stateEstimate.roll")];
    ctrl->step_event(cs, in_span(cin), out_span(torque_c));
    // ... and the merged network sees the raw IMU and setpoints
    min << imu, sp;
    merged->step_event(ms, in_span(min), out_span(torque_m));
    // THEN the estimator layers are identical (same weights, same inputs) ...
    ASSERT_EQ(ms.layers[1].s, es.layers[1].s) << "step " << t;
    // ... the controller-layer membranes agree to rounding (integrators have no leak, so their rounding
    // differences accumulate: they get a looser bound) ...
    const LifLayerState& m = ms.layers[2];
    const LifLayerState& c = cs.layers[0];
    for (int k = 0; k < m.size(); ++k) {
      const double tol =
          (cp.layers[0].is_integrator(k) ? kIntegratorTol : kLifTol) * (1.0 + std::abs(c.v[k]));
      ASSERT_NEAR(m.v[k], c.v[k], tol) << "step " << t << " neuron " << k;
      max_dv = std::max(max_dv, double(std::abs(m.v[k] - c.v[k])));
    }
    if (m.s != c.s) {
      // ... a spike may differ only where a membrane is within that rounding of its threshold
      for (int k = 0; k < m.size(); ++k) {
        if (m.s[k] != c.s[k]) {
          const double near = std::abs(m.v[k] - c.v[k]) + kLifTol;
          ASSERT_NEAR(m.v[k], mc.theta[static_cast<std::size_t>(k)], near) << "step " << t << " neuron " << k;
        }
      }
      ++flips;
      ms.layers[2] = cs.layers[0];
      continue;
    }
    // ... and the torques agree to float rounding
    for (int o = 0; o < 3; ++o) {
      const double scale = std::max(1.0, std::abs(double(torque_c[o])));
      ASSERT_NEAR(torque_m[o], torque_c[o], 1e-4 * scale) << "step " << t << " output " << o;
      max_rel = std::max(max_rel, std::abs(double(torque_m[o] - torque_c[o])) / scale);
    }
  }
  // AND threshold flips are rare, and the controller layer was really driven through the estimator path
  EXPECT_LE(flips, 3);
  EXPECT_GT(cs.totals.activity(), 0.05);
  RecordProperty("threshold_flips", flips);
  RecordProperty("max_membrane_difference", std::to_string(max_dv));
  RecordProperty("max_relative_torque_difference", std::to_string(max_rel));
}

INSTANTIATE_TEST_SUITE_P(Seeds, MergeComposition, ::testing::Values(1, 2, 3, 4, 5, 6));

TEST(Merge, WeightsFollowThePaperEquation) {
  // GIVEN an estimator and a controller
  const NetworkParams& ep = tuned_params(NetworkKind::estimator, 101);
  const NetworkParams& cp = tuned_params(NetworkKind::controller, 201);
  // WHEN merged
  const NetworkParams m = merge(ep, cp);
  // THEN ctrl.l1.w_ff = W_i,att · W_o (scalings 0.05/0.05 cancel) and w_in carries W_i,cmd
  const Matrix w_att = cp.layers[0].w_ff.middleCols(6, 2);  // stateEstimate.pitch, stateEstimate.roll
  const Matrix expect = w_att * ep.readout.w;
  EXPECT_LT((m.layers[2].w_ff - expect).cwiseAbs().maxCoeff(), 1e-6f);
  // setpoints keep their weights (same scale 0.03), gyro columns are ×3 (0.03 controller / 0.01 estimator
  // scale)
  EXPECT_LT((m.layers[2].w_in.col(6) - cp.layers[0].w_ff.col(0)).cwiseAbs().maxCoeff(), 1e-7f);
  EXPECT_LT((m.layers[2].w_in.col(0) - 3.0f * cp.layers[0].w_ff.col(3)).cwiseAbs().maxCoeff(), 1e-6f);
  EXPECT_EQ(m.layers[2].w_in.col(3), Vector::Zero(130));  // acc.x does not reach the controller
  EXPECT_EQ(m.layers[0].w_ff, ep.layers[0].w_ff);
  EXPECT_EQ(m.layers[2].w_rec, cp.layers[0].w_rec);
  EXPECT_EQ(m.readout.w, cp.readout.w);
}

TEST(Merge, RejectsModelsInTheWrongOrder) {
  // GIVEN a controller and an estimator  WHEN merged the wrong way round  THEN the message says how to fix it
  try {
    merge(tuned_params(NetworkKind::controller, 201), tuned_params(NetworkKind::estimator, 101));
    FAIL() << "expected an error";
  } catch (const SnnError& e) {
    EXPECT_NE(std::string(e.what()).find("pass the estimator first"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace snnpilot::snn
