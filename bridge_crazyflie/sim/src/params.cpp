#include "snnpilot/sim/params.hpp"

#include <filesystem>
#include <string>

#include "snnpilot/common/param_binding.hpp"
#include "snnpilot/common/xml.hpp"

#ifndef SNNPILOT_SOURCE_DIR
#define SNNPILOT_SOURCE_DIR "."
#endif

namespace snnpilot::sim {

namespace {

// Where motor.thrust_scale_mK goes (an array element, not a member).
ParamBinding<SimParams>::Store thrust_scale(int k) {
  return [k](SimParams& p, const ParamValue& v) { p.motor_thrust_scale[k] = std::get<double>(v); };
}

const ParamBinding<SimParams>& sim_param_binding() {
  // docs/method.md §4. The 35 g airframe: Teensy 4.0 deck and 20 mm motors (paper).
  static const ParamBinding<SimParams> binding =
      ParamBinding<SimParams>()
          .bind(&SimParams::mass_kg, param_double("airframe.mass_kg", 0.035, "kg", 0.01, 0.2,
                                                  "take-off mass (35 g: Teensy deck, 20 mm motors)"))
          .bind(&SimParams::inertia_ref_xx,
                param_double("airframe.inertia_ref_xx", 16.57e-6, "kg*m^2", 1e-7, 1e-3,
                             "roll inertia measured at inertia_ref_mass_kg (Förster 2015)"))
          .bind(&SimParams::inertia_ref_yy, param_double("airframe.inertia_ref_yy", 16.66e-6, "kg*m^2", 1e-7,
                                                         1e-3, "pitch inertia at the reference mass"))
          .bind(&SimParams::inertia_ref_zz, param_double("airframe.inertia_ref_zz", 29.26e-6, "kg*m^2", 1e-7,
                                                         1e-3, "yaw inertia at the reference mass"))
          .bind(&SimParams::inertia_ref_mass_kg,
                param_double(
                    "airframe.inertia_ref_mass_kg", 0.029, "kg", 0.01, 0.2,
                    "mass the reference inertia belongs to; inertia scales by mass/this (35 g: +21 %)"))
          .bind(&SimParams::arm_length_m, param_double("airframe.arm_length_m", 0.046, "m", 0.01, 0.5,
                                                       "centre to motor axis (X layout)"))
          .bind(&SimParams::yaw_torque_per_thrust_m,
                param_double("airframe.yaw_torque_per_thrust_m", 0.006, "m", 0.0, 0.05,
                             "rotor reaction torque per newton of thrust (firmware: 0.005-0.007)"))
          .bind(&SimParams::drag_xy_ns_per_m,
                param_double("airframe.drag_xy_ns_per_m", 0.01, "N*s/m", 0.0, 1.0,
                             "linear (rotor) drag along body x and y (Förster 2015: ~0.006 at 27 g hover)"))
          .bind(&SimParams::drag_z_ns_per_m,
                param_double("airframe.drag_z_ns_per_m", 0.01, "N*s/m", 0.0, 1.0, "linear drag along body z"))
          .bind(&SimParams::rot_drag_nms_per_rad, param_double("airframe.rot_drag_nms_per_rad", 1e-7,
                                                               "N*m*s/rad", 0.0, 1e-3, "rotational damping"))
          .bind(&SimParams::motor_tau_s,
                param_double("motor.tau_s", 0.03, "s", 0.0, 0.2,
                             "first-order motor lag time constant (30-70 ms, not fitted to logs)"))
          .bind(&SimParams::motor_max_thrust_n,
                param_double(
                    "motor.max_thrust_n", 0.18, "N", 0.05, 1.0,
                    "thrust of one motor at full command (thrust-upgrade kit, closest to 20 mm motors)"))
          .bind(&SimParams::motor_fit_a2, param_double("motor.fit_a2", 0.0915, "", 0.0, 1.0,
                                                       "Bitcraze thrust fit, u^2 coefficient (shape)"))
          .bind(&SimParams::motor_fit_a1, param_double("motor.fit_a1", 0.0677, "", 0.0, 1.0,
                                                       "Bitcraze thrust fit, u coefficient (shape)"))
          .bind_with(
              param_double(
                  "motor.thrust_scale_m1", 1.0, "", 0.5, 1.5,
                  "thrust of M1 (front-right) over the fit's at every command (imbalance: a weak motor < 1)"),
              thrust_scale(0))
          .bind_with(param_double("motor.thrust_scale_m2", 1.0, "", 0.5, 1.5,
                                  "thrust of M2 (back-right) over the fit's"),
                     thrust_scale(1))
          .bind_with(param_double("motor.thrust_scale_m3", 1.0, "", 0.5, 1.5,
                                  "thrust of M3 (back-left) over the fit's"),
                     thrust_scale(2))
          .bind_with(param_double("motor.thrust_scale_m4", 1.0, "", 0.5, 1.5,
                                  "thrust of M4 (front-left) over the fit's"),
                     thrust_scale(3))
          .bind(
              &SimParams::battery_sag_per_min,
              param_double(
                  "battery.sag_per_min", 0.0, "1/min", 0.0, 0.5,
                  "fraction of full thrust lost per minute of flight (linear in time from step 0; 0 = off)"))
          .bind(&SimParams::battery_min_fraction,
                param_double("battery.min_fraction", 0.7, "", 0.1, 1.0,
                             "floor of that fraction: full thrust never falls below this share of the fit's"))
          .bind(&SimParams::gravity_mps2,
                param_double("env.gravity_mps2", 9.81, "m/s^2", 0.0, 20.0, "gravitational acceleration"))
          .bind(&SimParams::ground_enabled,
                param_bool("env.ground_enabled", true, "a floor at z = 0 the drone cannot fall through"))
          .bind(&SimParams::turbulence_torque_sd_nm,
                param_double(
                    "env.turbulence_torque_sd_nm", 2e-5, "N*m", 0.0, 1e-2,
                    "SD of a slowly varying random body torque (air, prop imbalance); spreads repeated runs"))
          .bind(&SimParams::turbulence_tau_s, param_double("env.turbulence_tau_s", 0.3, "s", 0.001, 100.0,
                                                           "correlation time of that torque"))
          .bind(&SimParams::torque_offset_roll_nm,
                param_double(
                    "disturb.torque_roll_nm", 0.0, "N*m", -2e-3, 2e-3,
                    "constant roll torque (CoM offset: 2 mm at hover ~7e-4); > 0 rolls right (+x), as a + "
                    "roll command"))
          .bind(&SimParams::torque_offset_pitch_nm,
                param_double(
                    "disturb.torque_pitch_nm", 0.0, "N*m", -2e-3, 2e-3,
                    "constant pitch torque; > 0 raises the nose (legacy pitch grows), as a + pitch command"))
          .bind(
              &SimParams::torque_offset_sd_nm,
              param_double("disturb.torque_sd_nm", 0.0, "N*m", 0.0, 5e-4,
                           "SD of a per-flight random part added to each of those two (drawn from the seed)"))
          .bind(&SimParams::torque_offset_onset_s,
                param_double("disturb.torque_onset_s", 0.0, "s", 0.0, 3600.0,
                             "flight time the constant torque starts at (0 = from the start)"))
          .bind(&SimParams::rk4_substeps, param_int("sim.rk4_substeps", 1, "", 1, 100,
                                                    "RK4 steps per 1 kHz tick (1 = integrate at 1 kHz)"))
          .bind(&SimParams::gyro_noise_density_dps_rthz,
                param_double("imu.gyro_noise_density_dps_rthz", 0.01, "deg/s/sqrt(Hz)", 0.0, 10.0,
                             "gyro white noise density"))
          .bind(&SimParams::acc_noise_density_g_rthz,
                param_double("imu.acc_noise_density_g_rthz", 300e-6, "g/sqrt(Hz)", 0.0, 1.0,
                             "accelerometer white noise density"))
          .bind(
              &SimParams::gyro_bias_sd_dps,
              param_double(
                  "imu.gyro_bias_sd_dps", 0.1, "deg/s", 0.0, 20.0,
                  "spread of the constant gyro bias per flight (left after the firmware's rest calibration)"))
          .bind(&SimParams::acc_bias_sd_g,
                param_double("imu.acc_bias_sd_g", 0.004, "g", 0.0, 0.5,
                             "spread of the constant accelerometer bias per flight"))
          .bind(&SimParams::gyro_bias_rw_dps_rts,
                param_double("imu.gyro_bias_rw_dps_rts", 0.005, "deg/s/sqrt(s)", 0.0, 10.0,
                             "gyro bias random walk"))
          .bind(&SimParams::acc_bias_rw_g_rts, param_double("imu.acc_bias_rw_g_rts", 0.0002, "g/sqrt(s)", 0.0,
                                                            1.0, "accelerometer bias random walk"))
          .bind(&SimParams::gyro_vibration_sd_dps,
                param_double(
                    "imu.gyro_vibration_sd_dps", 8.0, "deg/s", 0.0, 200.0,
                    "motor vibration on the gyro at full thrust (scales with thrust), before the low-pass"))
          .bind(&SimParams::acc_vibration_sd_g,
                param_double("imu.acc_vibration_sd_g", 0.5, "g", 0.0, 10.0,
                             "motor vibration on the accelerometer at full thrust, before the low-pass"))
          .bind(&SimParams::gyro_lpf_hz, param_double("imu.gyro_lpf_hz", 80.0, "Hz", 0.0, 499.0,
                                                      "firmware gyro Butterworth cutoff (0 = off)"))
          .bind(&SimParams::acc_lpf_hz, param_double("imu.acc_lpf_hz", 30.0, "Hz", 0.0, 499.0,
                                                     "firmware accelerometer Butterworth cutoff (0 = off)"))
          .bind(&SimParams::gyro_range_dps,
                param_double("imu.gyro_range_dps", 2000.0, "deg/s", 100.0, 5000.0, "gyro full scale (clips)"))
          .bind(&SimParams::acc_range_g,
                param_double("imu.acc_range_g", 16.0, "g", 2.0, 32.0, "accelerometer full scale (clips)"))
          .bind(&SimParams::torque_delay_steps,
                param_int(
                    "link.torque_delay_steps", 1, "steps", 0, 63,
                    "control steps (2 ms) between a torque command and the mixer using it (deck reply: 1)"))
          .bind(&SimParams::init_z_m, param_double("init.z_m", 1.0, "m", 0.0, 100.0,
                                                   "start height; above 0 the drone starts hovering"))
          .bind(&SimParams::init_roll_deg,
                param_double("init.roll_deg", 0.0, "deg", -90.0, 90.0, "start roll"))
          .bind(&SimParams::init_pitch_deg, param_double("init.pitch_deg", 0.0, "deg", -90.0, 90.0,
                                                         "start pitch (legacy sign, nose up > 0)"))
          .bind(&SimParams::init_yaw_deg,
                param_double("init.yaw_deg", 0.0, "deg", -180.0, 180.0, "start yaw"))
          .bind(&SimParams::seed, param_int("seed", 1, "", 0, 9.0e15,
                                            "seed of the sensor noise and biases, and (streams of their own) "
                                            "the torque draw and --randomize"));
  return binding;
}

}  // namespace

const ParamTable& sim_param_table() {
  return sim_param_binding().table();
}

SimParams sim_params_from(const ParamSet& s) {
  return sim_param_binding().read(s);
}

SimParams default_sim_params() {
  return sim_params_from(resolve_params(sim_param_table(), {}, "simulator"));
}

RawParams read_sim_config(const std::string& path) {
  const auto doc = xml::load(path, "simulator");
  return xml::read_params(doc, doc.root());
}

SimParams load_sim_params(const std::vector<std::string>& files, const RawParams& overrides) {
  RawParams raw;
  for (const auto& f : files) {
    for (auto& [k, v] : read_sim_config(f)) raw[k] = v;
  }
  for (auto& [k, v] : overrides) raw[k] = v;
  return sim_params_from(resolve_params(sim_param_table(), raw, "simulator"));
}

std::vector<std::string> config_files(const std::vector<std::string>& extra) {
  std::vector<std::string> files;
  const std::string repo_config = std::string(SNNPILOT_SOURCE_DIR) + "/config/crazyflie_teensy.xml";
  if (std::filesystem::exists(repo_config)) files.push_back(repo_config);
  for (const auto& f : extra)
    if (!f.empty()) files.push_back(f);
  return files;
}

}  // namespace snnpilot::sim
