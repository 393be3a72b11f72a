#include <gtest/gtest.h>

#include <cmath>

#include "snnpilot/sim/mixer.hpp"

using namespace snnpilot::sim;

TEST(Mixer, MatchesHandComputedMotorValues) {
  // GIVEN thrust 36000, roll 1001, pitch -3001, yaw 500 (control_t values)
  // WHEN mixed: r = int16(1001 / 2) = 500, p = int16(-3001 / 2) = -1500 (truncation toward zero)
  const auto m = mix_legacy(36000, 1001, -3001, 500);
  // THEN m1 = T - r + p + y, m2 = T - r - p - y, m3 = T + r - p + y, m4 = T + r + p - y
  EXPECT_EQ(m.m[0], 36000 - 500 - 1500 + 500);
  EXPECT_EQ(m.m[1], 36000 - 500 + 1500 - 500);
  EXPECT_EQ(m.m[2], 36000 + 500 + 1500 + 500);
  EXPECT_EQ(m.m[3], 36000 + 500 - 1500 - 500);
  EXPECT_FALSE(m.capped);
}

TEST(Mixer, LowersAllMotorsByTheExcessAtFullThrottle) {
  // GIVEN a roll command that would push the left motors past 65535
  const auto m = mix_legacy(60000, 20000, 0, 0);
  // THEN every motor is lowered by the excess (70000 - 65535 = 4465): the difference is kept
  EXPECT_TRUE(m.capped);
  EXPECT_EQ(m.m[0], 50000 - 4465);
  EXPECT_EQ(m.m[1], 50000 - 4465);
  EXPECT_EQ(m.m[2], 65535);
  EXPECT_EQ(m.m[3], 65535);
}

TEST(Mixer, CutsNegativeMotorsToZero) {
  // GIVEN low thrust and a large negative roll
  const auto m = mix_legacy(1000, -10000, 0, 0);
  // THEN the right motors get 1000 + 5000, the left ones would be negative and are cut to 0
  EXPECT_EQ(m.m[0], 6000);
  EXPECT_EQ(m.m[1], 6000);
  EXPECT_EQ(m.m[2], 0);
  EXPECT_EQ(m.m[3], 0);
  EXPECT_FALSE(m.capped);
}

TEST(Mixer, SaturatesToInt16LikeTheFirmware) {
  EXPECT_EQ(saturate_int16(40000.0f), 32767);
  EXPECT_EQ(saturate_int16(-40000.0f), -32767);
  EXPECT_EQ(saturate_int16(12.9f), 12);
  EXPECT_EQ(saturate_int16(-12.9f), -12);
  EXPECT_EQ(saturate_int16(std::nanf("")), 0);
}
