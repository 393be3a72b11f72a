#include "snnpilot/expert/sensfusion6.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace snnpilot::expert {

void mahony_update(const MahonyGains& g, MahonyState& s, float gx, float gy, float gz, float ax, float ay,
                   float az, float dt) {
  constexpr float kRad = std::numbers::pi_v<float> / 180.0f;
  gx *= kRad;
  gy *= kRad;
  gz *= kRad;
  if (!(ax == 0.0f && ay == 0.0f && az == 0.0f)) {
    const float inv_norm = 1.0f / std::sqrt(ax * ax + ay * ay + az * az);
    ax *= inv_norm;
    ay *= inv_norm;
    az *= inv_norm;
    // Half the estimated gravity direction in the body frame.
    const float hvx = s.qx * s.qz - s.qw * s.qy;
    const float hvy = s.qw * s.qx + s.qy * s.qz;
    const float hvz = s.qw * s.qw - 0.5f + s.qz * s.qz;
    // Error: measured × estimated gravity.
    const float hex = ay * hvz - az * hvy;
    const float hey = az * hvx - ax * hvz;
    const float hez = ax * hvy - ay * hvx;
    if (g.two_ki > 0.0f) {
      s.ifb_x += g.two_ki * hex * dt;
      s.ifb_y += g.two_ki * hey * dt;
      s.ifb_z += g.two_ki * hez * dt;
      gx += s.ifb_x;
      gy += s.ifb_y;
      gz += s.ifb_z;
    } else {
      s.ifb_x = s.ifb_y = s.ifb_z = 0.0f;
    }
    gx += g.two_kp * hex;
    gy += g.two_kp * hey;
    gz += g.two_kp * hez;
  }
  gx *= 0.5f * dt;
  gy *= 0.5f * dt;
  gz *= 0.5f * dt;
  const float qa = s.qw, qb = s.qx, qc = s.qy;
  s.qw += -qb * gx - qc * gy - s.qz * gz;
  s.qx += qa * gx + qc * gz - s.qz * gy;
  s.qy += qa * gy - qb * gz + s.qz * gx;
  s.qz += qa * gz + qb * gy - qc * gx;
  const float inv_norm = 1.0f / std::sqrt(s.qw * s.qw + s.qx * s.qx + s.qy * s.qy + s.qz * s.qz);
  s.qw *= inv_norm;
  s.qx *= inv_norm;
  s.qy *= inv_norm;
  s.qz *= inv_norm;
}

void mahony_euler_deg(const MahonyState& s, float& roll, float& pitch, float& yaw) {
  constexpr float kDeg = 180.0f / std::numbers::pi_v<float>;
  float gravx = 2.0f * (s.qx * s.qz - s.qw * s.qy);
  const float gravy = 2.0f * (s.qw * s.qx + s.qy * s.qz);
  const float gravz = s.qw * s.qw - s.qx * s.qx - s.qy * s.qy + s.qz * s.qz;
  gravx = std::clamp(gravx, -1.0f, 1.0f);
  yaw =
      std::atan2(2.0f * (s.qw * s.qz + s.qx * s.qy), s.qw * s.qw + s.qx * s.qx - s.qy * s.qy - s.qz * s.qz) *
      kDeg;
  pitch = std::asin(gravx) * kDeg;
  roll = std::atan2(gravy, gravz) * kDeg;
}

}  // namespace snnpilot::expert
