// The hand-set integrator pairs (snn/filter.hpp, snn/pid_integral.hpp) against the expert they stand in
// for, on flights of the expert in the simulator: the estimator's pairs alone reproduce the complementary
// filter in every hold, and the controller's pairs alone reproduce the PID's integral part of the torque
// under a constant torque offset.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "snnpilot/commander/commander.hpp"
#include "snnpilot/expert/expert.hpp"
#include "snnpilot/flight/sim_loop.hpp"
#include "snnpilot/recorder/dataset.hpp"
#include "snnpilot/sim/params.hpp"
#include "snnpilot/snn/errors.hpp"
#include "snnpilot/snn/filter.hpp"
#include "snnpilot/snn/init.hpp"
#include "snnpilot/snn/pid_integral.hpp"

namespace snnpilot {
namespace {

// The expert's rows of a flight of `profile` (the sim's defaults, or with a constant torque from 2 s).
std::vector<TrainingSample> expert_flight(const std::string& profile, double seconds, double roll_nm = 0,
                                          double pitch_nm = 0) {
  sim::SimParams sp = sim::default_sim_params();
  sp.torque_offset_roll_nm = roll_nm;
  sp.torque_offset_pitch_nm = pitch_nm;
  sp.torque_offset_onset_s = 2.0;
  const sim::Simulator sim(sp);
  const auto cp = commander::default_commander_params();
  const commander::Commander cmd(cp, commander::make_profile(profile, cp), sim.hover_command());
  expert::ExpertController expert;
  flight::SimLoop loop(sim, cmd, expert, 30001);
  std::vector<TrainingSample> rows;
  for (int k = 0; k < static_cast<int>(seconds * 500); ++k) {
    const auto& r = loop.step();
    if (r.has_target) rows.push_back(r.target);
  }
  return rows;
}

float column(const TrainingSample& s, const std::string& name) {
  for (const auto& c : recorder::training_columns())
    if (c.name == name) return s.*c.field;
  ADD_FAILURE() << "no column " << name;
  return 0;
}

// The network's outputs (Crazyflie units) over the rows, from a zero state.
snn::Matrix run(const snn::NetworkParams& p, const std::vector<TrainingSample>& rows) {
  const auto& sp = p.spec();
  snn::Matrix x(static_cast<Eigen::Index>(sp.inputs.size()), static_cast<Eigen::Index>(rows.size()));
  for (std::size_t t = 0; t < rows.size(); ++t)
    for (std::size_t c = 0; c < sp.inputs.size(); ++c)
      x(static_cast<Eigen::Index>(c), static_cast<Eigen::Index>(t)) = column(rows[t], sp.inputs[c].name);
  return snn::run_sequence(*snn::CompiledNetwork::compile(p), x);
}

// Mean of y − target over the last 0.5 s of every hold of controller.roll that lasts 1 s or more.
std::vector<double> hold_errors(const std::vector<TrainingSample>& rows, const Eigen::VectorXf& y,
                                const std::string& target) {
  std::vector<double> out;
  std::size_t start = 0;
  for (std::size_t t = 1; t <= rows.size(); ++t) {
    if (t < rows.size() && rows[t].controller_roll == rows[start].controller_roll) continue;
    if (t - start >= 500) {
      double sum = 0;
      for (std::size_t k = t - 250; k < t; ++k)
        sum += y[static_cast<Eigen::Index>(k)] - column(rows[k], target);
      out.push_back(sum / 250);
    }
    start = t;
  }
  return out;
}

snn::NetworkParams filter_estimator(double two_kp) {
  snn::Rng rng(3);
  snn::NetworkParams p = snn::init_params(snn::NetworkKind::estimator, rng);
  snn::add_attitude_filter(p, {.pairs_per_axis = 8, .range_deg = 30.0, .two_kp = two_kp});
  return p;
}

TEST(AttitudeFilter, ItsPairsAloneHoldTheComplementaryFiltersAngleInEveryHold) {
  // GIVEN the expert's step-test flight, and an untrained estimator whose readout is its filter pairs
  const auto rows = expert_flight("step", 7.5);
  // WHEN it runs on the flight's IMU, and so does one built for half the filter's gain
  const snn::Matrix y = run(filter_estimator(0.8), rows);
  const snn::Matrix wrong = run(filter_estimator(0.4), rows);
  const int roll = filter_estimator(0.8).spec().output_index("stateEstimate.roll");
  // THEN it holds the filter's roll within 0.3° in each of the four holds; the wrong gain misses one by 1°
  const auto e = hold_errors(rows, y.row(roll).transpose(), "stateEstimate.roll");
  const auto w = hold_errors(rows, wrong.row(roll).transpose(), "stateEstimate.roll");
  ASSERT_EQ(e.size(), 4u);
  double worst_wrong = 0;
  for (std::size_t k = 0; k < e.size(); ++k) {
    EXPECT_LT(std::fabs(e[k]), 0.3) << "hold " << k;
    worst_wrong = std::max(worst_wrong, std::fabs(w[k]));
  }
  EXPECT_GT(worst_wrong, 1.0);
}

TEST(AttitudeFilter, IsRefusedWhereItCannotBeBuiltWithTheRange) {
  snn::Rng rng(1);
  snn::NetworkParams c = snn::init_params(snn::NetworkKind::controller, rng);
  EXPECT_THROW(snn::add_attitude_filter(c), snn::SnnError);
  snn::NetworkParams e = snn::init_params(snn::NetworkKind::estimator, rng);
  try {
    snn::add_attitude_filter(e, {.pairs_per_axis = 40});
    FAIL() << "40 pairs accepted";
  } catch (const snn::SnnError& err) {
    EXPECT_NE(std::string(err.what()).find("[1, 32]"), std::string::npos) << err.what();
  }
  try {
    snn::add_attitude_filter(e, {.pairs_per_axis = 4, .range_deg = 0.0});
    FAIL() << "range 0 accepted";
  } catch (const snn::SnnError& err) {
    EXPECT_NE(std::string(err.what()).find("(0, 180]"), std::string::npos) << err.what();
  }
}

TEST(PidIntegral, ItsPairsAloneGiveTheExpertsIntegralTorqueUnderAConstantOffset) {
  // GIVEN the expert's hover with a constant body torque from 2 s (its rate integrals absorb it), and an
  // untrained controller whose readout is its PID-integral pairs alone
  const auto rows = expert_flight("step", 7.5, 7e-4, -4e-4);
  snn::Rng rng(2);
  snn::NetworkParams p = snn::init_params(snn::NetworkKind::controller, rng);
  snn::add_pid_integral(p, {.pairs = 2});
  for (int k = 0; k < p.layers.back().size(); ++k)
    if (!p.layers.back().is_integrator(k)) p.readout.w.col(k).setZero();
  ASSERT_EQ(p.layers.back().integrator_count(), 20);
  // WHEN it runs on the flight's inputs
  const snn::Matrix y = run(p, rows);
  // THEN over every 200 ms its roll and pitch torques are the PID's rate integral plus the rate P term's
  // share of the attitude integral, within 5 % of the largest (≈ 4800 command units)
  const char* axes[] = {"roll", "pitch"};
  for (int a = 0; a < 2; ++a) {
    const std::string ax = axes[a];
    const int o = p.spec().output_index("pid_rate." + ax + "_output");
    double largest = 0, worst = 0;
    for (std::size_t t0 = 0; t0 + 100 <= rows.size(); t0 += 100) {
      double net = 0, pid = 0;
      for (std::size_t t = t0; t < t0 + 100; ++t) {
        net += y(o, static_cast<Eigen::Index>(t)) / 100;
        pid += (column(rows[t], "pid_rate." + ax + "_outI") +
                250 * column(rows[t], "pid_attitude." + ax + "_outI")) /
               100;
      }
      largest = std::max(largest, std::fabs(pid));
      worst = std::max(worst, std::fabs(net - pid));
    }
    EXPECT_GT(largest, 1500.0) << ax << ": the offset must load the integral";
    EXPECT_LT(worst, 0.05 * largest) << ax;
  }
}

TEST(PidIntegral, AZeroGainBuildsNoPairsForItsIntegral) {
  // GIVEN the expert's gains, and the recipes' gains without the rate and yaw-rate integrals
  const auto rows = expert_flight("step", 4.0, 7e-4, -4e-4);
  snn::Rng rng(2);
  const snn::NetworkParams base = snn::init_params(snn::NetworkKind::controller, rng);
  snn::NetworkParams all = base, attitude = base;
  snn::add_pid_integral(all, {.pairs = 2});
  snn::add_pid_integral(attitude, {.pairs = 2, .rate_ki = 0, .yaw_rate_ki = 0});
  // THEN the second holds the two attitude integrals alone: 8 integrator neurons, not 20
  EXPECT_EQ(all.layers.back().integrator_count(), 20);
  EXPECT_EQ(attitude.layers.back().integrator_count(), 8);
  // AND its pairs give exactly the attitude integrals' torque of the full set (the other readouts zeroed)
  // (the full set's pairs start at n − 20 with the attitude integrals' 8)
  const int n = all.layers.back().size();
  const int attitude_end =
      n - all.layers.back().integrator_count() + attitude.layers.back().integrator_count();
  for (int k = 0; k < n; ++k) {
    if (!attitude.layers.back().is_integrator(k)) attitude.readout.w.col(k).setZero();
    if (!all.layers.back().is_integrator(k) || k >= attitude_end) all.readout.w.col(k).setZero();
  }
  const snn::Matrix ya = run(attitude, rows), yb = run(all, rows);
  EXPECT_GT(ya.cwiseAbs().maxCoeff(), 0.0f) << "the attitude pairs must fire";
  EXPECT_LE((ya - yb).cwiseAbs().maxCoeff(), 1e-5f * ya.cwiseAbs().maxCoeff());
  // AND gains that give no integral a share are refused, naming them
  snn::NetworkParams none = base;
  try {
    snn::add_pid_integral(none, {.pairs = 1, .attitude_ki = 0, .rate_ki = 0, .yaw_rate_ki = 0});
    ADD_FAILURE() << "no integral has a share";
  } catch (const snn::SnnError& err) {
    EXPECT_NE(std::string(err.what()).find("rate_ki and yaw_rate_ki are all 0"), std::string::npos)
        << err.what();
  }
}

TEST(PidIntegral, TheRecipesDefaultGainsAreTheExperts) {
  const snn::PidIntegralOptions o;
  const ParamSet e = resolve_params(expert::expert_param_table(), {}, "expert");
  EXPECT_DOUBLE_EQ(o.attitude_kp, e.get_double("attitude.roll_kp"));
  EXPECT_DOUBLE_EQ(o.attitude_ki, e.get_double("attitude.roll_ki"));
  EXPECT_DOUBLE_EQ(o.rate_kp, e.get_double("rate.roll_kp"));
  EXPECT_DOUBLE_EQ(o.rate_ki, e.get_double("rate.roll_ki"));
  EXPECT_DOUBLE_EQ(o.yaw_rate_ki, e.get_double("rate.yaw_ki"));
  EXPECT_DOUBLE_EQ(snn::AttitudeFilterOptions{}.two_kp, e.get_double("mahony.two_kp"));
}

}  // namespace
}  // namespace snnpilot
