#include "snnpilot/sim/mixer.hpp"

#include <algorithm>
#include <cmath>

namespace snnpilot::sim {

std::int16_t saturate_int16(float v) {
  if (!std::isfinite(v)) return 0;
  if (v > 32767.0f) return 32767;
  if (v < -32767.0f) return -32767;  // like the firmware: -INT16_MAX so that negating stays in range
  return static_cast<std::int16_t>(v);
}

MotorCommands mix_legacy(std::int32_t thrust, std::int16_t roll, std::int16_t pitch, std::int16_t yaw) {
  // The firmware computes `int16_t r = control->roll / 2.0f;` — a float halving truncated toward zero.
  const auto r = static_cast<std::int32_t>(static_cast<std::int16_t>(roll / 2.0f));
  const auto p = static_cast<std::int32_t>(static_cast<std::int16_t>(pitch / 2.0f));
  const std::int32_t y = yaw;
  const std::array<std::int32_t, 4> uncapped = {thrust - r + p + y, thrust - r - p - y, thrust + r - p + y,
                                                thrust + r + p - y};
  const std::int32_t highest = *std::max_element(uncapped.begin(), uncapped.end());
  constexpr std::int32_t kMax = 65535;
  const std::int32_t reduction = highest > kMax ? highest - kMax : 0;
  MotorCommands out;
  out.capped = reduction > 0;
  for (std::size_t i = 0; i < 4; ++i) {
    out.m[i] = static_cast<std::uint16_t>(std::clamp(uncapped[i] - reduction, std::int32_t{0}, kMax));
  }
  return out;
}

}  // namespace snnpilot::sim
