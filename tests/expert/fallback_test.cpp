// The runtime-assurance rule (expert/fallback.hpp): roll/pitch rate error against the shadow expert's
// rate setpoints, debounced on and off.
#include <gtest/gtest.h>

#include <cmath>

#include "snnpilot/expert/fallback.hpp"

using namespace snnpilot;
using namespace snnpilot::expert;

namespace {

ExpertState wanting(float roll_dps, float pitch_dps, float yaw_dps) {
  ExpertState s;
  s.rate_desired_roll = roll_dps;
  s.rate_desired_pitch = pitch_dps;
  s.rate_desired_yaw = yaw_dps;
  return s;
}

}  // namespace

TEST(Fallback, RateErrorUsesTheLegacyPitchSignAndIgnoresYawByDefault) {
  Imu imu;
  imu.gyro_x_dps = 10;
  imu.gyro_y_dps = -20;  // legacy sign: the rate PID measures -gyro.y
  imu.gyro_z_dps = 0;
  EXPECT_FLOAT_EQ(rate_error_dps(wanting(10, 20, 100), imu, false), 0.0f);
  EXPECT_FLOAT_EQ(rate_error_dps(wanting(10, 20, 100), imu, true), 100.0f);
  EXPECT_FLOAT_EQ(rate_error_dps(wanting(50, 20, 0), imu, false), 40.0f);
  imu.gyro_x_dps = NAN;
  EXPECT_TRUE(std::isnan(rate_error_dps(wanting(0, 0, 0), imu, false)));
}

TEST(Fallback, EngagesOnlyAfterTheErrorPersistsAndReleasesAfterItStaysLow) {
  FallbackRule rule;  // 35 deg/s, 25 steps on, 250 off
  FallbackMonitor m;
  Imu imu;
  const ExpertState big = wanting(60, 0, 0), calm = wanting(0, 0, 0);
  // GIVEN a transient like the PID's own 10 deg step (15 steps over the limit) THEN it never engages
  for (int k = 0; k < 15; ++k) EXPECT_FALSE(m.update(rule, big, imu));
  for (int k = 0; k < 100; ++k) EXPECT_FALSE(m.update(rule, calm, imu));
  EXPECT_EQ(m.engagements, 0u);
  EXPECT_EQ(m.over_steps, 15u);
  EXPECT_EQ(m.longest_over, 15);  // the margin to the switch: 10 steps short of engaging
  // GIVEN a sustained error THEN it engages on the 25th step over the limit
  for (int k = 1; k < 25; ++k) EXPECT_FALSE(m.update(rule, big, imu)) << k;
  EXPECT_TRUE(m.update(rule, big, imu));
  EXPECT_EQ(m.engagements, 1u);
  EXPECT_EQ(m.longest_over, 25);
  // AND a short calm spell does not hand back; 250 calm steps do
  for (int k = 0; k < 249; ++k) EXPECT_TRUE(m.update(rule, calm, imu)) << k;
  EXPECT_FALSE(m.update(rule, calm, imu));
  EXPECT_EQ(m.engaged_steps, 250u);
  // AND a shorter stretch later leaves the longest one as it was
  for (int k = 0; k < 5; ++k) m.update(rule, big, imu);
  EXPECT_EQ(m.longest_over, 25);
  // AND an unreadable step (NaN) neither engages nor releases it
  FallbackMonitor n;
  for (int k = 0; k < 24; ++k) n.update(rule, 100.0f);
  for (int k = 0; k < 100; ++k) EXPECT_FALSE(n.update(rule, NAN));
  EXPECT_TRUE(n.update(rule, 100.0f));
  for (int k = 0; k < 1000; ++k) EXPECT_TRUE(n.update(rule, NAN));
  // AND the yaw error alone never engages it unless asked to
  for (int k = 0; k < 100; ++k) EXPECT_FALSE(m.update(rule, wanting(0, 0, 300), imu));
  rule.include_yaw = true;
  bool engaged = false;
  for (int k = 0; k < 100; ++k) engaged = m.update(rule, wanting(0, 0, 300), imu);
  EXPECT_TRUE(engaged);
}

TEST(Fallback, ParametersAreDeclaredWithTheFirmwareDefault) {
  const ParamSet set = resolve_params(fallback_param_table(), {}, "test");
  const FallbackRule r = fallback_rule_from(set);
  EXPECT_FLOAT_EQ(r.limit_dps, 35.0f);
  EXPECT_EQ(r.engage_steps, 25);
  EXPECT_EQ(r.release_steps, 250);
  EXPECT_FALSE(r.include_yaw);
}
