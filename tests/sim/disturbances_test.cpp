// Persistent disturbances of the simulator against hand values: the constant body torque (with its onset
// and per-flight spread), per-motor thrust scales and battery sag.
#include <gtest/gtest.h>

#include <cmath>

#include "snnpilot/sim/params.hpp"
#include "snnpilot/sim/simulator.hpp"
#include "test_util.hpp"

using namespace snnpilot;
using namespace snnpilot::sim;
using sim::testing::hover_cmd;
using sim::testing::quiet_params;

namespace {
// Noise-free, no turbulence and no rotational damping: a body rate then comes only from the torques.
SimParams still_params() {
  SimParams p = quiet_params();
  p.rot_drag_nms_per_rad = 0;
  return p;
}

// Hand values of the 35 g airframe: I = I_ref · 35/29 (Förster 2015 at 29 g).
constexpr double kIxx = 16.57e-6 * 35.0 / 29.0;  // 1.99979e-5 kg·m²
constexpr double kIyy = 16.66e-6 * 35.0 / 29.0;  // 2.01069e-5 kg·m²
constexpr double kIzz = 29.26e-6 * 35.0 / 29.0;  // 3.53138e-5 kg·m²
constexpr double kDt = 0.001;
}  // namespace

TEST(Disturbance, DefaultsAreOffAndNominal) {
  const SimParams p = default_sim_params();
  EXPECT_EQ(p.torque_offset_roll_nm, 0.0);
  EXPECT_EQ(p.torque_offset_pitch_nm, 0.0);
  EXPECT_EQ(p.torque_offset_sd_nm, 0.0);
  for (double k : p.motor_thrust_scale) EXPECT_EQ(k, 1.0);
  EXPECT_EQ(p.battery_sag_per_min, 0.0);
  const Simulator sim(p);
  EXPECT_EQ(sim.initial_state(5).torque_offset_nm, Eigen::Vector3d::Zero());
  EXPECT_EQ(sim.battery_fraction(60 * 60 * 1000), 1.0);  // an hour: no sag
}

TEST(Disturbance, ConstantTorqueGivesTauOverIFromTheFirstTick) {
  // GIVEN a drone held at hover, all four motors equal (no motor torque), a roll torque of 7e-4 N·m (a 2 mm
  // CoM offset at 0.343 N) and a pitch torque of 5e-4 N·m
  SimParams p = still_params();
  p.torque_offset_roll_nm = 7e-4;
  p.torque_offset_pitch_nm = 5e-4;
  const Simulator sim(p);
  State s = sim.initial_state(1);
  // WHEN one 1 kHz tick runs without a controller
  sim.tick(s, hover_cmd(sim));
  // THEN ω = τ/I · dt: roll 7e-4/1.99979e-5 = 35.0036 rad/s² → 0.0350036 rad/s, positive about x (rolls
  // right); pitch (nose up) about −y: −5e-4/2.01069e-5 = −24.8671 rad/s² → −0.0248671 rad/s
  EXPECT_NEAR(s.body.w_radps.x(), 7e-4 / kIxx * kDt, 1e-9);
  EXPECT_NEAR(s.body.w_radps.x(), 0.0350036, 1e-6);
  EXPECT_NEAR(s.body.w_radps.y(), -0.0248671, 1e-6);
  EXPECT_NEAR(s.body.w_radps.z(), 0.0, 1e-8);  // only the gyroscopic coupling of ωx·ωy
  // AND after 20 ticks still the constant acceleration; roll grows, the legacy pitch (nose up) too
  for (int k = 1; k < 20; ++k) sim.tick(s, hover_cmd(sim));
  EXPECT_NEAR(s.body.w_radps.x(), 20 * 7e-4 / kIxx * kDt, 1e-6);
  EXPECT_GT(sim.pose(s).roll_deg, 0.0f);
  EXPECT_GT(sim.pose(s).pitch_deg, 0.0f);
}

TEST(Disturbance, OnsetHoldsTheTorqueOffUntilItsTick) {
  // GIVEN a roll torque starting 0.5 s into the flight
  SimParams p = still_params();
  p.torque_offset_roll_nm = -1e-3;
  p.torque_offset_onset_s = 0.5;
  const Simulator sim(p);
  EXPECT_EQ(sim.torque_offset_onset_tick(), 500u);
  State s = sim.initial_state(1);
  // WHEN the drone hovers for 500 ticks THEN it has not turned at all
  while (s.tick < 500) sim.tick(s, hover_cmd(sim));
  EXPECT_EQ(s.body.w_radps.x(), 0.0);
  // AND the tick from 500 ms on carries −1e-3/I: −0.0500053 rad/s after one tick (rolls left)
  sim.tick(s, hover_cmd(sim));
  EXPECT_NEAR(s.body.w_radps.x(), -1e-3 / kIxx * kDt, 1e-9);
}

TEST(Disturbance, PerFlightSpreadIsDrawnFromTheSeedOnItsOwnStream) {
  SimParams p = still_params();
  p.gyro_noise_density_dps_rthz = 0.01;  // a sensor stream to compare
  const Simulator nominal(p);
  p.torque_offset_roll_nm = 2e-4;
  p.torque_offset_sd_nm = 3e-4;
  const Simulator spread(p);
  // GIVEN one seed THEN the same draw twice, another seed another draw
  EXPECT_EQ(spread.initial_state(7).torque_offset_nm, spread.initial_state(7).torque_offset_nm);
  EXPECT_NE(spread.initial_state(7).torque_offset_nm, spread.initial_state(8).torque_offset_nm);
  // AND the sensor-noise stream is the one of a flight without the spread
  State a = nominal.initial_state(7), b = spread.initial_state(7);
  EXPECT_EQ(a.rng, b.rng);
  EXPECT_EQ(nominal.imu(a).gyro_x_dps, spread.imu(b).gyro_x_dps);
  // AND over 2000 flights the roll part has mean 2e-4 and SD 3e-4, pitch (−τy) mean 0; no yaw part
  double sum = 0, sum2 = 0, sum_pitch = 0;
  const int n = 2000;
  for (int seed = 0; seed < n; ++seed) {
    const Eigen::Vector3d t = spread.initial_state(seed).torque_offset_nm;
    sum += t.x();
    sum2 += t.x() * t.x();
    sum_pitch += t.y();
    EXPECT_EQ(t.z(), 0.0);
  }
  const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 2e-4, 3 * 3e-4 / std::sqrt(n));
  EXPECT_NEAR(sd, 3e-4, 0.1 * 3e-4);
  EXPECT_NEAR(sum_pitch / n, 0.0, 3 * 3e-4 / std::sqrt(n));
}

TEST(Disturbance, WeakMotorGivesTheThrustProportionalTorque) {
  // GIVEN M1 (front-right, at x = +L, y = −L) at 90 % of the fit's thrust, the others nominal, at hover
  SimParams p = still_params();
  p.motor_thrust_scale = {0.9, 1.0, 1.0, 1.0};
  const Simulator sim(p);
  State s = sim.initial_state(1);
  // WHEN one tick runs
  sim.tick(s, hover_cmd(sim));
  // THEN by hand: each motor carries m g/4 = 0.035 · 9.81/4 = 0.0858375 N at hover, M1 lacks 10 % of it,
  // ΔF = 0.00858375 N; lever L = 0.046 m · √½ = 0.0325269 m. τ = r × (0, 0, f): τx = y·f, τy = −x·f, so
  // the missing −ΔF at (+L, −L) gives τx = +L·ΔF = 2.79203e-4 N·m (the right side drops: rolls right),
  // τy = +L·ΔF (the nose drops), and τz = 0.006 m · ΔF = 5.15025e-5 N·m (M1's clockwise reaction torque
  // is missing)
  const double dF = 0.1 * 0.035 * 9.81 / 4.0;
  const double L = 0.046 * std::sqrt(0.5);
  EXPECT_NEAR(L * dF, 2.79203e-4, 1e-9);
  EXPECT_NEAR(s.body.w_radps.x(), L * dF / kIxx * kDt, 1e-4 * L * dF / kIxx * kDt);
  EXPECT_NEAR(s.body.w_radps.y(), L * dF / kIyy * kDt, 1e-4 * L * dF / kIyy * kDt);
  EXPECT_NEAR(s.body.w_radps.z(), 0.006 * dF / kIzz * kDt, 1e-4 * 0.006 * dF / kIzz * kDt);
  // AND the total thrust is 3.9 motors' worth: vertical specific force 3.9 · 0.0858375 / 0.035
  EXPECT_NEAR(s.specific_force_body_mps2.z(), 3.9 * 0.0858375 / 0.035, 1e-3);
}

TEST(Disturbance, BatterySagLowersFullThrustLinearlyDownToTheFloor) {
  // GIVEN 5 % of full thrust lost per minute, a floor of 70 %, instant motors, no gravity, no drag
  SimParams p = still_params();
  p.drag_xy_ns_per_m = p.drag_z_ns_per_m = 0;
  p.battery_sag_per_min = 0.05;
  p.battery_min_fraction = 0.7;
  p.motor_tau_s = 0;
  p.gravity_mps2 = 0;
  p.ground_enabled = false;
  const Simulator sim(p);
  TorqueCommand full;
  full.thrust = 65535;
  // Total thrust [N] at full command after `minutes` of flight (the state's clock set directly).
  auto full_thrust_after = [&](double minutes) {
    State s = sim.initial_state(1);
    s.tick = static_cast<std::uint64_t>(minutes * 60'000);
    sim.tick(s, full);
    return s.specific_force_body_mps2.z() * p.mass_kg;
  };
  // THEN at the start 4 · 0.18 N = 0.72 N; after 4 min 0.72 · (1 − 0.2) = 0.576 N; after 6 min 0.504 N
  // (1 − 0.3 = the floor); after 10 min (1 − 0.5 is below it) still 0.504 N
  EXPECT_NEAR(full_thrust_after(0), 0.72, 1e-9);
  EXPECT_NEAR(full_thrust_after(4), 0.576, 1e-9);
  EXPECT_NEAR(full_thrust_after(6), 0.504, 1e-9);
  EXPECT_NEAR(full_thrust_after(10), 0.504, 1e-9);
  EXPECT_DOUBLE_EQ(sim.battery_fraction(2 * 60'000), 0.9);
  EXPECT_DOUBLE_EQ(sim.battery_fraction(30 * 60'000), 0.7);
}

TEST(Disturbance, BatterySagMakesAnOpenLoopHoverSink) {
  // GIVEN the hover command of a full battery, flown 1 minute into a flight with 10 %/min of sag
  SimParams p = still_params();
  p.battery_sag_per_min = 0.1;
  const Simulator sim(p);
  State s = sim.initial_state(1);
  s.tick = 60'000;
  // WHEN 0.5 s pass at that command
  for (int k = 0; k < 250; ++k) sim.step(s, hover_cmd(sim));
  // THEN it sinks: 90 % of the weight carried, a ≈ −0.1 g once the motors settled (drag is small)
  EXPECT_LT(s.body.v_mps.z(), -0.3);
  EXPECT_GT(s.body.v_mps.z(), -0.55);
}
