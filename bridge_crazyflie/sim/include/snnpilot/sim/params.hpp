// Every parameter of the simulated Crazyflie, declared once with unit, range and meaning.
// Defaults are docs/method.md §4 (the 35 g Teensy-deck airframe); config/crazyflie_teensy.xml lists them
// all, and `--sim-config FILE` overrides any subset.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "snnpilot/common/params.hpp"

namespace snnpilot::sim {

/// Typed simulator parameters (SI units unless the name says otherwise).
struct SimParams {
  // airframe
  double mass_kg;
  double inertia_ref_xx, inertia_ref_yy, inertia_ref_zz;  // kg·m² at inertia_ref_mass_kg
  double inertia_ref_mass_kg;
  double arm_length_m;             // centre to motor; the X layout lever is arm·√½
  double yaw_torque_per_thrust_m;  // reaction torque per newton of thrust
  double drag_xy_ns_per_m, drag_z_ns_per_m;
  double rot_drag_nms_per_rad;
  // motors
  double motor_tau_s;
  double motor_max_thrust_n;                 // thrust of one motor at command 65535
  double motor_fit_a2, motor_fit_a1;         // shape of the Bitcraze fit a2·u² + a1·u, u = command/65535
  std::array<double, 4> motor_thrust_scale;  // per motor (M1..M4), times the fit's thrust
  // battery: full thrust is max(battery_min_fraction, 1 - battery_sag_per_min · t/60 s) of the fit's
  double battery_sag_per_min;
  double battery_min_fraction;
  // environment
  double gravity_mps2;
  bool ground_enabled;
  double turbulence_torque_sd_nm;  // stationary SD of a random body torque (air, prop imbalance)
  double turbulence_tau_s;         // its correlation time (Ornstein–Uhlenbeck)
  // a constant body torque (CoM offset), signs as the TorqueCommand's: roll > 0 rolls right (+τx),
  // pitch > 0 raises the nose (−τy); plus a per-flight normal draw of SD torque_offset_sd_nm on each axis
  double torque_offset_roll_nm, torque_offset_pitch_nm;
  double torque_offset_sd_nm;
  double torque_offset_onset_s;  // flight time it starts at
  // integration
  int rk4_substeps;  // RK4 steps per 1 kHz tick (1 = 1 kHz)
  // IMU
  double gyro_noise_density_dps_rthz, acc_noise_density_g_rthz;
  double gyro_bias_sd_dps, acc_bias_sd_g;
  double gyro_bias_rw_dps_rts, acc_bias_rw_g_rts;
  double gyro_vibration_sd_dps, acc_vibration_sd_g;  // at full thrust, white, before the low-pass
  double gyro_lpf_hz, acc_lpf_hz;
  double gyro_range_dps, acc_range_g;
  // link to the controller (the deck's reply carries the previous step's output)
  int torque_delay_steps;
  // initial condition
  double init_z_m, init_roll_deg, init_pitch_deg, init_yaw_deg;
  // randomness
  std::uint64_t seed;

  /// Inertia diagonal scaled by mass (kg·m²).
  double ixx() const { return inertia_ref_xx * mass_kg / inertia_ref_mass_kg; }
  double iyy() const { return inertia_ref_yy * mass_kg / inertia_ref_mass_kg; }
  double izz() const { return inertia_ref_zz * mass_kg / inertia_ref_mass_kg; }
};

/// The declaration table (names, defaults, units, ranges, meaning).
const ParamTable& sim_param_table();

/// Typed parameters from a resolved set.
SimParams sim_params_from(const ParamSet& set);

/// The defaults of the table.
SimParams default_sim_params();

/// Reads `<simulator><param name=".." value=".."/>...</simulator>` (file:line errors on bad XML).
RawParams read_sim_config(const std::string& path);

/// Loads the files in order (later ones override earlier ones), then `overrides` (e.g. `seed` from the
/// command line), and checks everything against the table. An unknown or out-of-range parameter throws
/// Error with its file and line.
SimParams load_sim_params(const std::vector<std::string>& files, const RawParams& overrides = {});

/// The files a run's simulator is configured from: the repository's config/crazyflie_teensy.xml (when it
/// exists), then `extra` in order (empty names skipped), each overriding the one before.
std::vector<std::string> config_files(const std::vector<std::string>& extra = {});

}  // namespace snnpilot::sim
