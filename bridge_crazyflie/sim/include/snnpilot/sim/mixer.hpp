// The Crazyflie's legacy power distribution for the X layout (power_distribution "legacy"): roll and
// pitch are halved (with the int16 truncation of the firmware), each motor gets thrust ± r ± p ± yaw,
// and when the largest motor would exceed 65535 every motor is lowered by the excess (so the attitude
// commands keep their differences at full throttle); below zero a motor is cut to 0 (idle thrust 0).
#pragma once

#include <array>
#include <cstdint>

namespace snnpilot::sim {

/// The int16 command the firmware's control_t carries: clamps to ±32767 and truncates toward zero
/// (saturateSignedInt16); a non-finite value becomes 0.
std::int16_t saturate_int16(float v);

struct MotorCommands {
  std::array<std::uint16_t, 4> m{};  // M1 front-right, M2 back-right, M3 back-left, M4 front-left
  bool capped = false;               // true when the "lower all motors" rule took effect
};

/// `yaw` is control->yaw, i.e. already negated relative to pid_rate.yaw_output.
MotorCommands mix_legacy(std::int32_t thrust, std::int16_t roll, std::int16_t pitch, std::int16_t yaw);

}  // namespace snnpilot::sim
