// The Crazyflie's PID (pid.c): P on the error, I = ki·∫e dt clamped to ±i_limit (in error·s), D on the
// measurement (no derivative kick on setpoint steps), yaw-angle errors wrapped to ±180°. Float, as on
// the drone; D and output filters are off in the CF2 defaults and not modelled.
#pragma once

namespace snnpilot::expert {

struct PidGains {
  float kp = 0, ki = 0, kd = 0;
  float i_limit = 0;  // bound of the integral of the error (not of outI); 0 = unbounded

  bool operator==(const PidGains&) const = default;
};

/// Everything pid.c keeps, including the last P/I/D terms a learner wants as targets.
struct PidState {
  float desired = 0;
  float error = 0;
  float prev_measured = 0;
  float integ = 0;
  float deriv = 0;
  float out_p = 0, out_i = 0, out_d = 0;
  float output = 0;
};

/// pidReset: error, previous measurement, integral and derivative to zero.
void pid_reset(PidState& s);

/// One update; returns P + I + D. `dt_s` is the loop period (2 ms at 500 Hz).
float pid_update(const PidGains& g, PidState& s, float desired, float measured, float dt_s,
                 bool is_yaw_angle);

}  // namespace snnpilot::expert
