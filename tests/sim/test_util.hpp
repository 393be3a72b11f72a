// Helpers shared by the simulator tests: noise-free parameters and a hover command with optional torques.
#pragma once

#include "snnpilot/sim/params.hpp"
#include "snnpilot/sim/simulator.hpp"

namespace snnpilot::sim::testing {

/// The default airframe with every sensor noise, bias and vibration and the turbulence set to zero.
inline SimParams quiet_params() {
  SimParams p = default_sim_params();
  p.gyro_noise_density_dps_rthz = p.acc_noise_density_g_rthz = 0;
  p.gyro_bias_sd_dps = p.acc_bias_sd_g = p.gyro_bias_rw_dps_rts = p.acc_bias_rw_g_rts = 0;
  p.gyro_vibration_sd_dps = p.acc_vibration_sd_g = 0;
  p.turbulence_torque_sd_nm = 0;
  return p;
}

/// The simulator's hover thrust with the given torques.
inline TorqueCommand hover_cmd(const Simulator& sim, float roll = 0, float pitch = 0, float yaw = 0) {
  TorqueCommand c;
  c.thrust = float(sim.hover_command());
  c.roll = roll;
  c.pitch = pitch;
  c.yaw = yaw;
  return c;
}

}  // namespace snnpilot::sim::testing
