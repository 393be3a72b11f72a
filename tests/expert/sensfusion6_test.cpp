#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "snnpilot/expert/sensfusion6.hpp"

using namespace snnpilot::expert;

namespace {
constexpr double kRad = std::numbers::pi / 180.0;
// Accelerometer of a static body at roll φ and standard pitch θ (nose down > 0): R^T (0, 0, 1).
void static_acc(double roll_deg, double legacy_pitch_deg, float& ax, float& ay, float& az) {
  const double phi = roll_deg * kRad, theta = -legacy_pitch_deg * kRad;
  ax = float(-std::sin(theta));
  ay = float(std::sin(phi) * std::cos(theta));
  az = float(std::cos(phi) * std::cos(theta));
}
}  // namespace

TEST(Mahony, ConvergesToAStaticTilt) {
  for (auto [roll, pitch] : {std::pair{20.0, -10.0}, std::pair{-15.0, 25.0}, std::pair{5.0, 5.0}}) {
    // GIVEN a body held still at (roll, legacy pitch), the filter starting level
    float ax, ay, az;
    static_acc(roll, pitch, ax, ay, az);
    MahonyState s;
    // WHEN it runs 15 s at 250 Hz on that accelerometer reading and a still gyro
    for (int i = 0; i < 15 * 250; ++i) mahony_update(MahonyGains{}, s, 0, 0, 0, ax, ay, az, 0.004f);
    // THEN roll and legacy pitch (nose up > 0) are those of the tilt
    float r, p, y;
    mahony_euler_deg(s, r, p, y);
    EXPECT_NEAR(r, roll, 0.1) << roll << "," << pitch;
    EXPECT_NEAR(p, pitch, 0.1) << roll << "," << pitch;
  }
}

TEST(Mahony, ConvergesAtTheRateTwoKpSets) {
  // GIVEN a 10° roll seen only by the accelerometer
  float ax, ay, az;
  static_acc(10.0, 0.0, ax, ay, az);
  MahonyState s;
  // WHEN one time constant passes: the error term is half the gravity cross product, so the
  // correction rate is twoKp/2 · error and the time constant 2/twoKp = 2.5 s
  for (int i = 0; i < int(2.5 * 250); ++i) mahony_update(MahonyGains{}, s, 0, 0, 0, ax, ay, az, 0.004f);
  float r, p, y;
  mahony_euler_deg(s, r, p, y);
  // THEN about 1 - 1/e of the way is covered (the filter is slow: the gyro dominates short-term)
  EXPECT_NEAR(r, 10.0 * (1.0 - std::exp(-1.0)), 0.5);
}

TEST(Mahony, IntegratesTheGyroInDegreesPerSecond) {
  // GIVEN no accelerometer correction (all-zero reading is skipped)
  MahonyState s;
  // WHEN 1 s of 30 deg/s about z
  for (int i = 0; i < 250; ++i) mahony_update(MahonyGains{}, s, 0, 0, 30.0f, 0, 0, 0, 0.004f);
  float r, p, y;
  mahony_euler_deg(s, r, p, y);
  // THEN the yaw is 30°
  EXPECT_NEAR(y, 30.0, 0.05);
  EXPECT_NEAR(r, 0.0, 1e-3);
}
