// The Crazyflie's complementary attitude filter (sensfusion6.c, Mahony): gyro integration in a
// quaternion, corrected towards the accelerometer's gravity direction with proportional (twoKp) and
// integral (twoKi) feedback. Euler angles as the firmware reports them: roll = atan2(gy, gz),
// pitch = asin(gx) of the estimated gravity (legacy sign: nose up positive), yaw from the quaternion.
#pragma once

namespace snnpilot::expert {

struct MahonyGains {
  float two_kp = 0.8f;
  float two_ki = 0.002f;
};

struct MahonyState {
  float qw = 1, qx = 0, qy = 0, qz = 0;
  float ifb_x = 0, ifb_y = 0, ifb_z = 0;  // integral feedback (rad/s)
};

/// One update with gyro in deg/s and accelerometer in g (any scale; it is normalised). An all-zero
/// accelerometer reading skips the correction, as the firmware does.
void mahony_update(const MahonyGains& g, MahonyState& s, float gx_dps, float gy_dps, float gz_dps, float ax,
                   float ay, float az, float dt_s);

/// sensfusion6GetEulerRPY: degrees, legacy pitch sign.
void mahony_euler_deg(const MahonyState& s, float& roll, float& pitch, float& yaw);

}  // namespace snnpilot::expert
