#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "scratch.hpp"
#include "snnpilot/commander/commander.hpp"
#include "snnpilot/common/error.hpp"

using namespace snnpilot;
using namespace snnpilot::commander;
using ::testing::HasSubstr;

namespace {
std::string tmp(const std::string& name) {
  return test::scratch_file("commander_test", name).string();
}
// The commander with the default parameters flying `profile` (a built-in name or a CSV file) from the
// hover thrust `hover`.
Commander default_commander(const std::string& profile, double hover) {
  const auto cp = default_commander_params();
  return Commander(cp, make_profile(profile, cp), hover);
}
Pose hover_pose() {
  Pose p;
  p.z_m = 1.0;
  return p;
}
}  // namespace

TEST(Commander, StepProfileIsThePapersRollSequence) {
  const Commander c = default_commander("step", 40000);
  auto s = c.initial_state(1);
  EXPECT_DOUBLE_EQ(c.duration_s(), 7.5);
  auto roll_at = [&](double t) {
    return c.step(s, std::uint64_t(std::llround(t / 0.002)), hover_pose()).roll_deg;
  };
  EXPECT_EQ(roll_at(0.0), 0.0f);
  EXPECT_EQ(roll_at(1.998), 0.0f);
  EXPECT_EQ(roll_at(2.0), 10.0f);
  EXPECT_EQ(roll_at(3.498), 10.0f);
  EXPECT_EQ(roll_at(3.5), -10.0f);
  EXPECT_EQ(roll_at(5.0), 0.0f);
  EXPECT_EQ(roll_at(7.4), 0.0f);
}

TEST(Commander, AltitudeHoldStartsAtTheHoverThrustAndPushesUpWhenLow) {
  const Commander c = default_commander("hover", 40123);
  auto s = c.initial_state(1);
  // GIVEN the drone exactly at the hover height: thrust is the base (the simulator's hover command)
  EXPECT_NEAR(c.step(s, 0, hover_pose()).thrust, 40123.0f, 1.0f);
  // GIVEN it is 0.5 m low: more thrust
  Pose low = hover_pose();
  low.z_m = 0.5;
  auto s2 = c.initial_state(1);
  EXPECT_GT(c.step(s2, 0, low).thrust, 40123.0f + 10000.0f);
}

TEST(Commander, PositionHoldTiltsTowardsTheTarget) {
  const Commander c = default_commander("position", 40000);
  auto s = c.initial_state(1);
  // GIVEN the x step is active (t = 4 s) and the drone at the origin
  const auto sp = c.step(s, 2000, hover_pose());
  // THEN it pitches nose down (legacy pitch < 0) to accelerate +x, bounded by 20°
  EXPECT_LT(sp.pitch_deg, -5.0f);
  EXPECT_GE(sp.pitch_deg, -20.0f);
  EXPECT_NEAR(sp.roll_deg, 0.0f, 1e-6);
  // AND a drone displaced to +y is rolled right (roll > 0) to come back
  Pose left = hover_pose();
  left.y_m = 0.5;
  auto s2 = c.initial_state(1);
  EXPECT_GT(c.step(s2, 0, left).roll_deg, 5.0f);
}

TEST(Commander, CsvProfileHoldsEachRowAndUsesItsThrust) {
  const std::string path = tmp("profile.csv");
  std::ofstream(path) << "t,roll,pitch,yaw_rate,thrust\n0,0,0,0,40000\n1.0,5,-3,20,42000\n2.0,0,0,0,0\n";
  const Commander c = default_commander(path, 39000);
  auto s = c.initial_state(1);
  EXPECT_DOUBLE_EQ(c.duration_s(), 2.0);
  auto a = c.step(s, 250, hover_pose());  // t = 0.5
  EXPECT_EQ(a.roll_deg, 0.0f);
  EXPECT_EQ(a.thrust, 40000.0f);
  auto b = c.step(s, 700, hover_pose());  // t = 1.4
  EXPECT_EQ(b.roll_deg, 5.0f);
  EXPECT_EQ(b.pitch_deg, -3.0f);
  EXPECT_EQ(b.yaw_rate_dps, 20.0f);
  EXPECT_EQ(b.thrust, 42000.0f);
  EXPECT_EQ(c.step(s, 1000, hover_pose()).thrust, 0.0f);
}

TEST(Commander, CsvProfileWithoutThrustHoldsAltitude) {
  const std::string path = tmp("profile_nothrust.csv");
  std::ofstream(path) << "t,roll,pitch,yaw_rate\n0,0,0,0\n1,10,0,0\n";
  const Commander c = default_commander(path, 39000);
  auto s = c.initial_state(1);
  EXPECT_NEAR(c.step(s, 0, hover_pose()).thrust, 39000.0f, 1.0f);
}

TEST(Commander, BadProfileFilesNameFileLineAndColumn) {
  const auto cp = default_commander_params();
  const std::string no_col = tmp("profile_nocol.csv");
  std::ofstream(no_col) << "t,roll,pitch\n0,0,0\n";
  EXPECT_THAT([&] { make_profile(no_col, cp); },
              ::testing::ThrowsMessage<Error>(HasSubstr("needs the column `yaw_rate`")));
  const std::string back = tmp("profile_back.csv");
  std::ofstream(back) << "t,roll,pitch,yaw_rate\n0,0,0,0\n1,0,0,0\n0.5,0,0,0\n";
  EXPECT_THAT(
      [&] { make_profile(back, cp); },
      ::testing::ThrowsMessage<Error>(HasSubstr("profile_back.csv:4: column 1 (`t`): time must increase")));
  const std::string bad = tmp("profile_bad.csv");
  std::ofstream(bad) << "t,roll,pitch,yaw_rate\n0,0,x,0\n";
  EXPECT_THAT([&] { make_profile(bad, cp); },
              ::testing::ThrowsMessage<Error>(HasSubstr("profile_bad.csv:2: column 3 (`pitch`)")));
  // AND values a Crazyflie does not fly are refused with their range, on their line
  const std::pair<const char*, const char*> out_of_range[] = {
      {"0,0,0,0\n1,720,0,0\n", ":3: column 2 (`roll`): 720.000000 deg is outside [-45, 45]"},
      {"0,0,-46,0\n", ":2: column 3 (`pitch`): -46.000000 deg is outside [-45, 45]"},
      {"0,0,0,0\n1,0,0,9000\n", ":3: column 4 (`yaw_rate`): 9000.000000 deg/s is outside [-500, 500]"},
      {"-1,0,0,0\n", ":2: column 1 (`t`): -1.000000 s is outside [0, 86400]"}};
  const std::string thrust = tmp("profile_thrust.csv");
  std::ofstream(thrust) << "t,roll,pitch,yaw_rate,thrust\n0,0,0,0,70000\n";
  EXPECT_THAT([&] { make_profile(thrust, cp); },
              ::testing::ThrowsMessage<Error>(
                  HasSubstr(":2: column 5 (`thrust`): 70000.000000 is outside [0, 65535]")));
  for (const auto& [rows, want] : out_of_range) {
    const std::string f = tmp("profile_range.csv");
    std::ofstream(f) << "t,roll,pitch,yaw_rate\n" << rows;
    EXPECT_THAT([&] { make_profile(f, cp); }, ::testing::ThrowsMessage<Error>(HasSubstr(want))) << rows;
  }
  // AND the bounds themselves are flown
  const std::string edge = tmp("profile_edge.csv");
  std::ofstream(edge) << "t,roll,pitch,yaw_rate\n0,45,-45,500\n";
  EXPECT_EQ(make_profile(edge, cp).file.roll_deg.at(0), 45.0f);
}

TEST(Commander, ManualProfileLooksLikeAPilotAndIsSeeded) {
  const Commander c = default_commander("manual", 40000);
  auto a = c.initial_state(5), b = c.initial_state(5), other = c.initial_state(6);
  double sum2 = 0, max_abs = 0, max_yaw = 0, max_step = 0;
  float prev = 0;
  int level_steps = 0, differs = 0;
  const int n = 60 * 500;
  for (int k = 0; k < n; ++k) {
    const auto sa = c.step(a, k, hover_pose());
    const auto sb = c.step(b, k, hover_pose());
    const auto so = c.step(other, k, hover_pose());
    ASSERT_EQ(sa.roll_deg, sb.roll_deg);
    differs += sa.roll_deg != so.roll_deg;
    sum2 += double(sa.roll_deg) * sa.roll_deg;
    max_abs = std::max({max_abs, double(std::fabs(sa.roll_deg)), double(std::fabs(sa.pitch_deg))});
    max_yaw = std::max(max_yaw, double(std::fabs(sa.yaw_rate_dps)));
    if (k) max_step = std::max(max_step, double(std::fabs(sa.roll_deg - prev)));
    prev = sa.roll_deg;
    level_steps += std::fabs(sa.roll_deg) < 0.5f && std::fabs(sa.pitch_deg) < 0.5f;
  }
  // THEN a minute of it excites roll by several degrees RMS, within ±20°, smoothly (no jumps > 0.5°/step),
  // with yaw rates and some near-level holds; another seed flies differently
  EXPECT_GT(std::sqrt(sum2 / n), 3.0);
  EXPECT_LE(max_abs, 20.0);
  EXPECT_GT(max_abs, 10.0);
  EXPECT_LT(max_step, 0.5);
  EXPECT_GT(max_yaw, 10.0);
  EXPECT_GT(level_steps, 100);
  EXPECT_GT(differs, n / 2);
}

TEST(Disturbance, PaperVariantStartsOnePercentOfStepsFor100Steps) {
  // GIVEN the paper's settings: 1 % per step and axis, 100 steps (0.2 s), U(0, 50 %) of 32767
  const auto p = disturbance_defaults(DisturbanceMode::Paper);
  auto s = disturbance_initial_state(3);
  int starts = 0, active = 0, longest = 0, run = 0;
  float biggest = 0, prev = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    float d[3];
    disturbance_step(p, s, d);
    if (d[0] != 0 && prev == 0) ++starts;
    active += d[0] != 0;
    run = d[0] != 0 ? run + 1 : 0;
    longest = std::max(longest, run);
    biggest = std::max(biggest, std::fabs(d[0]));
    prev = d[0];
  }
  // THEN on roll: starts happen at 1 % of the idle steps, each lasts 100 steps, sizes up to 16383.5
  const double idle = n - active;
  EXPECT_NEAR(starts / idle, 0.01, 0.002);
  EXPECT_GE(longest, 100);
  EXPECT_LE(biggest, 0.5f * 32767.0f);
  EXPECT_GT(biggest, 0.4f * 32767.0f);
}

TEST(Disturbance, FirmwareVariantHitsAllAxesWithItsOwnBounds) {
  const auto p = disturbance_defaults(DisturbanceMode::Firmware);
  auto s = disturbance_initial_state(4);
  float max_rp = 0, max_yaw = 0;
  int together = 0, any = 0;
  for (int k = 0; k < 100000; ++k) {
    float d[3];
    disturbance_step(p, s, d);
    max_rp = std::max({max_rp, std::fabs(d[0]), std::fabs(d[1])});
    max_yaw = std::max(max_yaw, std::fabs(d[2]));
    any += d[0] != 0 || d[2] != 0;
    together += d[0] != 0 && d[2] != 0;
  }
  EXPECT_LE(max_rp, 7500.0f);
  EXPECT_GT(max_rp, 7000.0f);
  EXPECT_LE(max_yaw, 375.0f);
  EXPECT_EQ(any, together);
  EXPECT_EQ(p.duration_steps, 101);
}

TEST(Commander, ManualDwellBoundsHowLongTheStickRestsOnATarget) {
  // GIVEN a fast stick (10 rad/s) that rests 0.15–0.4 s on a target (the default dwell at that speed)
  // and the same stick told to rest 1.5–2.5 s (a pilot who holds tilts)
  auto cp = default_commander_params();
  cp.manual_min_bw_radps = cp.manual_max_bw_radps = 10.0;
  cp.manual_hold_probability = 0.0;
  auto holding = cp;
  holding.manual_min_dwell_s = 1.5;
  holding.manual_max_dwell_s = 2.5;
  auto resting_share = [](const CommanderParams& p) {
    const Commander c(p, make_profile("manual", p), 40000);
    auto s = c.initial_state(11);
    float prev = 0;
    int resting = 0;
    const int n = 60 * 500;
    for (int k = 0; k < n; ++k) {
      const float roll = c.step(s, k, hover_pose()).roll_deg;
      resting += k > 0 && std::fabs(roll - prev) < 0.002f;  // < 1 deg/s: the stick is at its target
      prev = roll;
    }
    return double(resting) / n;
  };
  // WHEN each flies a minute THEN the holding pilot's stick rests about half the time, twice as much as the
  // default's
  const double held = resting_share(holding), default_share = resting_share(cp);
  EXPECT_GT(held, 0.45);
  EXPECT_LT(default_share, 0.5 * held) << "holding " << held;
  // AND a minimum above the maximum is refused with both values
  try {
    RawParams raw;
    raw["manual.min_dwell_s"] = RawParam{"3", {"test", 1}};
    raw["manual.max_dwell_s"] = RawParam{"2", {"test", 2}};
    commander_params_from(resolve_params(commander_param_table(), raw, "commander"));
    FAIL() << "min_dwell > max_dwell accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("manual.min_dwell_s (3"));
    EXPECT_THAT(e.what(), HasSubstr("manual.max_dwell_s (2"));
  }
}

TEST(CommanderParams, TheStructsDefaultsAreTheTablesDefaults) {
  // Both come from flight/commander/params.xml, nested PID gains included.
  const CommanderParams d = default_commander_params();
  EXPECT_TRUE(CommanderParams{} == d);
  EXPECT_FLOAT_EQ(d.vel_z.ki, 15.0f);
  EXPECT_FLOAT_EQ(d.vel_z.kd, 0.0f);  // the position PIDs have no D
}
