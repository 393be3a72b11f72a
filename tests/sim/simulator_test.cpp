#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "snnpilot/common/xml.hpp"
#include "snnpilot/sim/params.hpp"
#include "snnpilot/sim/simulator.hpp"
#include "test_util.hpp"

using namespace snnpilot;
using namespace snnpilot::sim;
using ::testing::HasSubstr;

using sim::testing::hover_cmd;
using sim::testing::quiet_params;

TEST(Simulator, ConservesAngularMomentumWithoutTorque) {
  // GIVEN a tumbling body with no gravity, no drag, motors off and no floor
  SimParams p = quiet_params();
  p.gravity_mps2 = 0;
  p.drag_xy_ns_per_m = p.drag_z_ns_per_m = p.rot_drag_nms_per_rad = 0;
  p.ground_enabled = false;
  const Simulator sim(p);
  State s = sim.initial_state(1);
  s.body.motor_u = {0, 0, 0, 0};
  s.body.w_radps = Eigen::Vector3d(3.0, 0.5, 2.0);  // all axes: the intermediate axis flips
  const Eigen::Vector3d I(ixx(p), iyy(p), izz(p));
  const Eigen::Vector3d L0 = s.body.q * I.cwiseProduct(s.body.w_radps);
  const double E0 = 0.5 * s.body.w_radps.dot(I.cwiseProduct(s.body.w_radps));
  // WHEN it runs 2 s with zero commands
  TorqueCommand off;
  for (int k = 0; k < 1000; ++k) sim.step(s, off);
  // THEN world-frame angular momentum and rotational energy are unchanged
  const Eigen::Vector3d L1 = s.body.q * I.cwiseProduct(s.body.w_radps);
  const double E1 = 0.5 * s.body.w_radps.dot(I.cwiseProduct(s.body.w_radps));
  EXPECT_LT((L1 - L0).norm() / L0.norm(), 1e-6);
  EXPECT_NEAR(E1 / E0, 1.0, 1e-6);
  EXPECT_GT((s.body.w_radps - Eigen::Vector3d(3.0, 0.5, 2.0)).norm(), 0.1);  // it did move (not trivially)
}

TEST(Simulator, HoverCommandIsTheAnalyticHoverThrust) {
  // GIVEN the 35 g airframe: 4 · 0.18 N · (a2 u² + a1 u)/(a2 + a1) = m g
  const SimParams p = quiet_params();
  const Simulator sim(p);
  const double u = sim.hover_command() / 65535.0;
  EXPECT_NEAR(4.0 * sim.motor_thrust_n(u), p.mass_kg * p.gravity_mps2, 1e-9);
  // hand-computed: c = 0.035·9.81/4·0.1592/0.18 = 0.075919; u = (-0.0677 + sqrt(0.0677² + 4·0.0915·c))/0.183
  // = 0.61320
  EXPECT_NEAR(u, 0.61320, 2e-4);
  // AND the stock 27 g Crazyflie with the legacy props (0.159 N max) needs ≈ 36000, the firmware's base
  // thrust
  SimParams stock = p;
  stock.mass_kg = 0.027;
  stock.motor_max_thrust_n = 0.0915 + 0.0677;
  EXPECT_NEAR(Simulator(stock).hover_command(), 36000.0, 0.03 * 36000.0);
  // WHEN the sim flies 2 s at that command with no attitude commands
  State s = sim.initial_state(1);
  for (int k = 0; k < 1000; ++k) sim.step(s, hover_cmd(sim));
  // THEN it neither climbs nor sinks (the mixer's integer thrust costs < 1 count)
  EXPECT_NEAR(s.body.p_m.z(), p.init_z_m, 0.005);
  EXPECT_NEAR(s.body.v_mps.z(), 0.0, 0.005);
}

TEST(Simulator, TorqueSignsFollowTheCrazyflieConventions) {
  const Simulator sim(quiet_params());
  auto rate_after = [&](float roll, float pitch, float yaw) {
    State s = sim.initial_state(1);
    for (int k = 0; k < 25; ++k) sim.step(s, hover_cmd(sim, roll, pitch, yaw));
    return sim.pose(s);
  };
  // GIVEN positive roll: left motors up, right side goes down: positive rate about body x
  EXPECT_GT(rate_after(2000, 0, 0).rate_x_dps, 5.0f);
  EXPECT_GT(rate_after(2000, 0, 0).roll_deg, 0.1f);
  // GIVEN positive pitch (legacy: nose up): front motors up: legacy pitch grows, gyro y goes negative
  EXPECT_LT(rate_after(0, 2000, 0).rate_y_dps, -5.0f);
  EXPECT_GT(rate_after(0, 2000, 0).pitch_deg, 0.1f);
  // GIVEN a positive yaw PID output (negated on the Crazyflie side): counter-clockwise yaw
  EXPECT_GT(rate_after(0, 0, 5000).rate_z_dps, 2.0f);
}

TEST(Simulator, FloorHoldsTheDrone) {
  // GIVEN a drone dropped from 0.3 m with the motors off
  SimParams p = quiet_params();
  p.init_z_m = 0.3;
  const Simulator sim(p);
  State s = sim.initial_state(1);
  double lowest = 1;
  for (int k = 0; k < 1000; ++k) {
    sim.step(s, TorqueCommand{});
    lowest = std::min(lowest, s.body.p_m.z());
  }
  // THEN it lands, rests at z = 0 and the accelerometer reads 1 g up
  EXPECT_GE(lowest, 0.0);
  EXPECT_TRUE(s.on_ground);
  EXPECT_NEAR(sim.imu(s).acc_z_g, 1.0, 0.01);
  EXPECT_NEAR(s.body.v_mps.norm(), 0.0, 1e-12);
  // AND hover thrust from the floor is not enough to lift (weight = thrust), more is
  for (int k = 0; k < 500; ++k) sim.step(s, hover_cmd(sim));
  EXPECT_LT(s.body.p_m.z(), 0.01);
  TorqueCommand up = hover_cmd(sim);
  up.thrust *= 1.2f;
  for (int k = 0; k < 500; ++k) sim.step(s, up);
  EXPECT_GT(s.body.p_m.z(), 0.1);
}

TEST(Simulator, ImuAtRestReadsGravityAndNoRotation) {
  // GIVEN a noiseless IMU on a hovering drone
  const Simulator sim(quiet_params());
  State s = sim.initial_state(1);
  for (int k = 0; k < 100; ++k) sim.step(s, hover_cmd(sim));
  const Imu m = sim.imu(s);
  // THEN acc is (0, 0, 1 g) (gravity 9.81 over the standard 9.80665) and the gyro reads 0
  EXPECT_NEAR(m.acc_z_g, 9.81 / 9.80665, 1e-4);
  EXPECT_NEAR(m.acc_x_g, 0.0, 1e-5);
  EXPECT_NEAR(m.gyro_x_dps, 0.0, 1e-4);
  EXPECT_EQ(m.seq, 100u);
  EXPECT_EQ(m.stamp_ns, 200'000'000);
}

TEST(Simulator, VibrationGrowsWithThrust) {
  // GIVEN only vibration noise, on the floor with motors off and in hover
  SimParams p = quiet_params();
  p.gyro_vibration_sd_dps = 8.0;
  auto gyro_sd = [&](double z0) {
    SimParams q = p;
    q.init_z_m = z0;
    const Simulator sim(q);
    State s = sim.initial_state(3);
    double ss = 0;
    for (int k = 0; k < 2000; ++k) {
      sim.step(s, z0 > 0 ? hover_cmd(sim) : TorqueCommand{});
      ss += double(sim.imu(s).gyro_x_dps) * sim.imu(s).gyro_x_dps;
    }
    return std::sqrt(ss / 2000);
  };
  EXPECT_LT(gyro_sd(0.0), 1e-6);
  EXPECT_GT(gyro_sd(1.0), 0.5);
}

TEST(Simulator, TorqueReachesTheMixerOneStepLate) {
  // GIVEN the default link delay of one control step
  const Simulator sim(quiet_params());
  ASSERT_EQ(sim.params().torque_delay_steps, 1);
  State s = sim.initial_state(1);
  // WHEN step t carries a roll command and step t+1 none
  sim.step(s, hover_cmd(sim, 3000));
  // THEN during step t the mixer still used the previous (zero) torque, during t+1 the command of t
  EXPECT_EQ(s.applied.roll, 0.0f);
  EXPECT_EQ(s.motors.m[0], s.motors.m[2]);
  sim.step(s, hover_cmd(sim, 0));
  EXPECT_EQ(s.applied.roll, 3000.0f);
  EXPECT_LT(s.motors.m[0], s.motors.m[2]);
}

TEST(Simulator, SameSeedSameFlightOtherSeedOtherNoise) {
  const Simulator sim(default_sim_params());
  State a = sim.initial_state(7), b = sim.initial_state(7), c = sim.initial_state(8);
  for (int k = 0; k < 500; ++k) {
    sim.step(a, hover_cmd(sim, 100));
    sim.step(b, hover_cmd(sim, 100));
    sim.step(c, hover_cmd(sim, 100));
  }
  EXPECT_EQ(sim.imu(a).gyro_x_dps, sim.imu(b).gyro_x_dps);
  EXPECT_EQ(a.body.p_m, b.body.p_m);
  EXPECT_NE(sim.imu(a).gyro_x_dps, sim.imu(c).gyro_x_dps);
}

TEST(SimParams, ConfigFileListsEveryParameterWithItsDefault) {
  // GIVEN config/crazyflie_teensy.xml
  const std::string path = std::string(SNNPILOT_SOURCE_DIR) + "/config/crazyflie_teensy.xml";
  const RawParams raw = read_sim_config(path);
  // THEN it names exactly the declared parameters, each with the table's default
  const auto& table = sim_param_table();
  EXPECT_EQ(raw.size(), table.size());
  const ParamSet from_file = resolve_params(table, raw, "config");
  const ParamSet defaults = resolve_params(table, {}, "defaults");
  for (const auto& spec : table) {
    ASSERT_TRUE(raw.count(spec.name)) << spec.name << " missing from " << path;
    EXPECT_EQ(from_file.values().at(spec.name), defaults.values().at(spec.name)) << spec.name;
  }
}

TEST(SimParams, OverrideFileOutOfRangeNamesFileLineAndRange) {
  // GIVEN an override file with a mass of 5 kg on line 3
  const std::string path = std::string(SNNPILOT_BINARY_DIR) + "/sim_override_test.xml";
  std::ofstream(path) << "<simulator>\n  <param name=\"motor.tau_s\" value=\"0.05\"/>\n"
                         "  <param name=\"airframe.mass_kg\" value=\"5\"/>\n</simulator>\n";
  // THEN loading names the file, line 3, the parameter and its range
  try {
    load_sim_params({path});
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("sim_override_test.xml:3"));
    EXPECT_THAT(e.what(), HasSubstr("airframe.mass_kg"));
    EXPECT_THAT(e.what(), HasSubstr("[0.01, 0.2] kg"));
  }
  // AND a valid override changes only what it names
  std::ofstream(path) << "<simulator>\n  <param name=\"motor.tau_s\" value=\"0.05\"/>\n</simulator>\n";
  const SimParams p = load_sim_params({path});
  EXPECT_DOUBLE_EQ(p.motor_tau_s, 0.05);
  EXPECT_DOUBLE_EQ(p.mass_kg, 0.035);
}

TEST(SimParams, TheStructsDefaultsAreTheTablesDefaults) {
  // Both come from bridge_crazyflie/sim/params.xml: a default-constructed SimParams flies what an empty
  // configuration resolves to.
  EXPECT_TRUE(SimParams{} == default_sim_params());
  SimParams heavier;
  heavier.mass_kg = 0.05;
  EXPECT_FALSE(heavier == default_sim_params());
}
