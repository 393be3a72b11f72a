// Integral action in a spiking controller, closed loop: a hand-built controller network whose LIF neurons
// are the rate loop's quantised P term and whose integrator neurons are its I term, fed the complementary
// filter's estimate (`--controller split --estimator expert`), rejects a constant body torque; the same
// network with its integrators' readout zeroed holds a steady error.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "scratch.hpp"
#include "snnpilot/pipeline/flights.hpp"
#include "snnpilot/pipeline/robustness.hpp"
#include "snnpilot/snn/blob.hpp"
#include "snnpilot/snn/init.hpp"

namespace snnpilot::pipeline {
namespace {

namespace fs = std::filesystem;

// The expert's loops (flight/expert): rate error e = 6·(setpoint − estimate) − measured rate, on
// (gyro.x, −gyro.y, gyro.z) with yaw on its rate setpoint; output = 250·e + 500·∫e dt (roll, pitch),
// 120·e (yaw). In the network's scaled inputs x (controller.roll/pitch/yawRate, gyro.x/y/z × 0.03,
// stateEstimate.pitch/roll × 0.05), each axis's e is a linear row.
snn::Vector error_row(int axis) {
  snn::Vector r = snn::Vector::Zero(8);
  if (axis == 0) r << 200, 0, 0, -33.333f, 0, 0, 0, -120;  // roll: 6·sp/0.03 − gyro.x/0.03 − 6·est/0.05
  if (axis == 1) r << 0, 200, 0, 0, 33.333f, 0, -120, 0;   // pitch: the rate loop measures −gyro.y
  if (axis == 2) r << 0, 0, 33.333f, 0, 0, -33.333f, 0, 0;
  return r;
}

// Per axis and sign, `levels` memoryless LIF neurons (leaks σ ≈ 0, so v = this step's input) with
// thresholds at 1, 2, … × `step` deg/s of rate error: together a staircase kp·e. Roll and pitch also get
// integrator neurons per sign: a current Σ k·e, a rate ≈ that sum, readouts w with Σ w·k equal to the PID's
// ki·dt.
snn::NetworkParams hand_built(bool integrators) {
  snn::Rng rng(1);
  snn::InitOptions io;
  io.integrators = 0;
  snn::NetworkParams p = snn::init_params(snn::NetworkKind::controller, rng, io);
  const float c = 0.01f;       // input units per deg/s of rate error
  const float torque = 5e-5f;  // network output per command unit (output_scale)
  const float kp[3] = {250, 250, 120}, step[3] = {2, 2, 5};
  const int levels[3] = {30, 30, 10};
  const float w_int = 0.6f, k_int = 1.0f * torque / w_int;  // w·k = ki·dt (500 × 2 ms = 1) in output units
  std::vector<std::tuple<int, float, float, float, bool>> neurons;  // axis, input gain, θ, readout, integ.
  for (int a = 0; a < 3; ++a)
    for (const float sign : {1.0f, -1.0f}) {
      for (int j = 1; j <= levels[a]; ++j)
        neurons.emplace_back(a, sign * c, j * step[a] * c, sign * kp[a] * step[a] * torque, false);
      // Five integrators per sign with input gains 0.6 … 1.4 × k share the readout (a small population, as
      // in the trained controller's 10).
      for (int j = 0; j < 5 && a < 2; ++j)
        neurons.emplace_back(a, sign * k_int * (0.6f + 0.2f * j), 1.0f, integrators ? sign * w_int / 5 : 0.0f,
                             true);
    }
  const int n = static_cast<int>(neurons.size());
  auto& L = p.layers[0];
  L.w_ff = snn::Matrix::Zero(n, 8);
  L.w_rec = snn::Matrix::Zero(n, n);
  L.leak_i = snn::Vector::Constant(n, -30.0f);
  L.leak_v = snn::Vector::Constant(n, -30.0f);
  L.threshold = snn::Vector::Zero(n);
  L.integrator = snn::Vector::Zero(n);
  p.readout.w = snn::Matrix::Zero(3, n);
  for (int k = 0; k < n; ++k) {
    const auto [axis, gain, theta, out, integ] = neurons[static_cast<std::size_t>(k)];
    L.w_ff.row(k) = gain * error_row(axis).transpose();
    L.threshold[k] = theta;
    L.integrator[k] = integ ? 1.0f : 0.0f;
    p.readout.w(axis, k) = out;
  }
  p.check();
  return p;
}

// The network (on the filter's estimate) hovers with a constant body torque from 2 s on (run_torque_step).
// Over 3.0–3.5 s after the onset, the mean roll error (estimated roll − setpoint: the steady error) and the
// mean |error| (the steady error and the ripple of the quantised output); NaN when it fell.
std::pair<double, double> hover_error_after_torque(const snn::NetworkParams& net, double roll_nm,
                                                   double pitch_nm) {
  const fs::path blob = snnpilot::test::scratch_root() / "bias.snnw";
  snn::save_blob_file(blob.string(), net);
  auto c = make_controller({"split", blob.string(), "expert"});
  fs::remove(blob);
  TorqueStepOptions o;
  o.roll_nm = roll_nm;
  o.pitch_nm = pitch_nm;
  o.sim.seed = 7;
  const TorqueStepResult r = run_torque_step(*c, o);
  return {r.roll_err_deg, r.roll_mean_abs_deg};
}

TEST(BiasRejection, HandBuiltIntegratorNeuronsRejectAConstantTorqueThatTheirAbsenceLeaves) {
  // GIVEN the hand-built network with and without its integrators' readout
  const auto with = hand_built(true), without = hand_built(false);
  // WHEN each hovers and a 1e-3 N·m roll torque (≈3 mm of CoM offset) and half that on pitch step in
  const auto [steady_with, abs_with] = hover_error_after_torque(with, 1e-3, -5e-4);
  const auto [steady_without, abs_without] = hover_error_after_torque(without, 1e-3, -5e-4);
  // THEN both fly; the P-only staircase holds a steady error of degrees, the integrators take it under 0.5°
  ASSERT_TRUE(std::isfinite(steady_with) && std::isfinite(steady_without));
  EXPECT_GT(std::fabs(steady_without), 1.5);
  EXPECT_LT(std::fabs(steady_with), 0.5) << "without integrators: " << steady_without;
  // AND what is left around it (the quantised output's ripple) is well under the P-only network's error
  EXPECT_LT(abs_with, 0.5 * abs_without);
  RecordProperty("steady_error_with_deg", std::to_string(steady_with));
  RecordProperty("steady_error_without_deg", std::to_string(steady_without));
  RecordProperty("mean_abs_error_with_deg", std::to_string(abs_with));
}

}  // namespace
}  // namespace snnpilot::pipeline
