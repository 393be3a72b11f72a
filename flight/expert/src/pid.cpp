#include "snnpilot/expert/pid.hpp"

#include <algorithm>
#include <cmath>

namespace snnpilot::expert {

namespace {
float wrap_180(float a) {
  if (a > 180.0f) return a - 360.0f;
  if (a < -180.0f) return a + 360.0f;
  return a;
}
}  // namespace

void pid_reset(PidState& s) {
  s.error = 0;
  s.prev_measured = 0;
  s.integ = 0;
  s.deriv = 0;
}

float pid_update(const PidGains& g, PidState& s, float desired, float measured, float dt_s,
                 bool is_yaw_angle) {
  s.desired = desired;
  s.error = desired - measured;
  if (is_yaw_angle) s.error = wrap_180(s.error);
  s.out_p = g.kp * s.error;

  // D on the measurement: a setpoint step gives no derivative kick.
  float delta = -(measured - s.prev_measured);
  if (is_yaw_angle) delta = wrap_180(delta);
  s.deriv = delta / dt_s;
  if (std::isnan(s.deriv)) s.deriv = 0;
  s.out_d = g.kd * s.deriv;

  s.integ += s.error * dt_s;
  if (g.i_limit != 0) s.integ = std::clamp(s.integ, -g.i_limit, g.i_limit);
  s.out_i = g.ki * s.integ;

  float out = s.out_p + s.out_i + s.out_d;
  if (std::isnan(out)) out = 0;
  s.output = out;
  s.prev_measured = measured;
  return out;
}

}  // namespace snnpilot::expert
