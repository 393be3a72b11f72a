#include "snnpilot/sim/params.hpp"

#include <filesystem>
#include <string>

#include "snnpilot/common/xml.hpp"

#ifndef SNNPILOT_SOURCE_DIR
#define SNNPILOT_SOURCE_DIR "."
#endif

namespace snnpilot::sim {

const ParamTable& sim_param_table() {
  // docs/method.md §4. The 35 g airframe: Teensy 4.0 deck and 20 mm motors (paper).
  static const ParamTable table = {
      param_double("airframe.mass_kg", 0.035, "kg", 0.01, 0.2,
                   "take-off mass (35 g: Teensy deck, 20 mm motors)"),
      param_double("airframe.inertia_ref_xx", 16.57e-6, "kg*m^2", 1e-7, 1e-3,
                   "roll inertia measured at inertia_ref_mass_kg (Förster 2015)"),
      param_double("airframe.inertia_ref_yy", 16.66e-6, "kg*m^2", 1e-7, 1e-3,
                   "pitch inertia at the reference mass"),
      param_double("airframe.inertia_ref_zz", 29.26e-6, "kg*m^2", 1e-7, 1e-3,
                   "yaw inertia at the reference mass"),
      param_double("airframe.inertia_ref_mass_kg", 0.029, "kg", 0.01, 0.2,
                   "mass the reference inertia belongs to; inertia scales by mass/this (35 g: +21 %)"),
      param_double("airframe.arm_length_m", 0.046, "m", 0.01, 0.5, "centre to motor axis (X layout)"),
      param_double("airframe.yaw_torque_per_thrust_m", 0.006, "m", 0.0, 0.05,
                   "rotor reaction torque per newton of thrust (firmware: 0.005-0.007)"),
      param_double("airframe.drag_xy_ns_per_m", 0.01, "N*s/m", 0.0, 1.0,
                   "linear (rotor) drag along body x and y (Förster 2015: ~0.006 at 27 g hover)"),
      param_double("airframe.drag_z_ns_per_m", 0.01, "N*s/m", 0.0, 1.0, "linear drag along body z"),
      param_double("airframe.rot_drag_nms_per_rad", 1e-7, "N*m*s/rad", 0.0, 1e-3, "rotational damping"),
      param_double("motor.tau_s", 0.03, "s", 0.0, 0.2,
                   "first-order motor lag time constant (30-70 ms, not fitted to logs)"),
      param_double("motor.max_thrust_n", 0.18, "N", 0.05, 1.0,
                   "thrust of one motor at full command (thrust-upgrade kit, closest to 20 mm motors)"),
      param_double("motor.fit_a2", 0.0915, "", 0.0, 1.0, "Bitcraze thrust fit, u^2 coefficient (shape)"),
      param_double("motor.fit_a1", 0.0677, "", 0.0, 1.0, "Bitcraze thrust fit, u coefficient (shape)"),
      param_double(
          "motor.thrust_scale_m1", 1.0, "", 0.5, 1.5,
          "thrust of M1 (front-right) over the fit's at every command (imbalance: a weak motor < 1)"),
      param_double("motor.thrust_scale_m2", 1.0, "", 0.5, 1.5, "thrust of M2 (back-right) over the fit's"),
      param_double("motor.thrust_scale_m3", 1.0, "", 0.5, 1.5, "thrust of M3 (back-left) over the fit's"),
      param_double("motor.thrust_scale_m4", 1.0, "", 0.5, 1.5, "thrust of M4 (front-left) over the fit's"),
      param_double("battery.sag_per_min", 0.0, "1/min", 0.0, 0.5,
                   "fraction of full thrust lost per minute of flight (linear in time from step 0; 0 = off)"),
      param_double("battery.min_fraction", 0.7, "", 0.1, 1.0,
                   "floor of that fraction: full thrust never falls below this share of the fit's"),
      param_double("env.gravity_mps2", 9.81, "m/s^2", 0.0, 20.0, "gravitational acceleration"),
      param_bool("env.ground_enabled", true, "a floor at z = 0 the drone cannot fall through"),
      param_double("env.turbulence_torque_sd_nm", 2e-5, "N*m", 0.0, 1e-2,
                   "SD of a slowly varying random body torque (air, prop imbalance); spreads repeated runs"),
      param_double("env.turbulence_tau_s", 0.3, "s", 0.001, 100.0, "correlation time of that torque"),
      param_double("disturb.torque_roll_nm", 0.0, "N*m", -2e-3, 2e-3,
                   "constant roll torque (CoM offset: 2 mm at hover ~7e-4); > 0 rolls right (+x), as a + "
                   "roll command"),
      param_double("disturb.torque_pitch_nm", 0.0, "N*m", -2e-3, 2e-3,
                   "constant pitch torque; > 0 raises the nose (legacy pitch grows), as a + pitch command"),
      param_double("disturb.torque_sd_nm", 0.0, "N*m", 0.0, 5e-4,
                   "SD of a per-flight random part added to each of those two (drawn from the seed)"),
      param_double("disturb.torque_onset_s", 0.0, "s", 0.0, 3600.0,
                   "flight time the constant torque starts at (0 = from the start)"),
      param_int("sim.rk4_substeps", 1, "", 1, 100, "RK4 steps per 1 kHz tick (1 = integrate at 1 kHz)"),
      param_double("imu.gyro_noise_density_dps_rthz", 0.01, "deg/s/sqrt(Hz)", 0.0, 10.0,
                   "gyro white noise density"),
      param_double("imu.acc_noise_density_g_rthz", 300e-6, "g/sqrt(Hz)", 0.0, 1.0,
                   "accelerometer white noise density"),
      param_double(
          "imu.gyro_bias_sd_dps", 0.1, "deg/s", 0.0, 20.0,
          "spread of the constant gyro bias per flight (left after the firmware's rest calibration)"),
      param_double("imu.acc_bias_sd_g", 0.004, "g", 0.0, 0.5,
                   "spread of the constant accelerometer bias per flight"),
      param_double("imu.gyro_bias_rw_dps_rts", 0.005, "deg/s/sqrt(s)", 0.0, 10.0, "gyro bias random walk"),
      param_double("imu.acc_bias_rw_g_rts", 0.0002, "g/sqrt(s)", 0.0, 1.0, "accelerometer bias random walk"),
      param_double("imu.gyro_vibration_sd_dps", 8.0, "deg/s", 0.0, 200.0,
                   "motor vibration on the gyro at full thrust (scales with thrust), before the low-pass"),
      param_double("imu.acc_vibration_sd_g", 0.5, "g", 0.0, 10.0,
                   "motor vibration on the accelerometer at full thrust, before the low-pass"),
      param_double("imu.gyro_lpf_hz", 80.0, "Hz", 0.0, 499.0, "firmware gyro Butterworth cutoff (0 = off)"),
      param_double("imu.acc_lpf_hz", 30.0, "Hz", 0.0, 499.0,
                   "firmware accelerometer Butterworth cutoff (0 = off)"),
      param_double("imu.gyro_range_dps", 2000.0, "deg/s", 100.0, 5000.0, "gyro full scale (clips)"),
      param_double("imu.acc_range_g", 16.0, "g", 2.0, 32.0, "accelerometer full scale (clips)"),
      param_int("link.torque_delay_steps", 1, "steps", 0, 63,
                "control steps (2 ms) between a torque command and the mixer using it (deck reply: 1)"),
      param_double("init.z_m", 1.0, "m", 0.0, 100.0, "start height; above 0 the drone starts hovering"),
      param_double("init.roll_deg", 0.0, "deg", -90.0, 90.0, "start roll"),
      param_double("init.pitch_deg", 0.0, "deg", -90.0, 90.0, "start pitch (legacy sign, nose up > 0)"),
      param_double("init.yaw_deg", 0.0, "deg", -180.0, 180.0, "start yaw"),
      param_int(
          "seed", 1, "", 0, 9.0e15,
          "seed of the sensor noise and biases, and (streams of their own) the torque draw and --randomize"),
  };
  return table;
}

SimParams sim_params_from(const ParamSet& s) {
  SimParams p;
  p.mass_kg = s.get_double("airframe.mass_kg");
  p.inertia_ref_xx = s.get_double("airframe.inertia_ref_xx");
  p.inertia_ref_yy = s.get_double("airframe.inertia_ref_yy");
  p.inertia_ref_zz = s.get_double("airframe.inertia_ref_zz");
  p.inertia_ref_mass_kg = s.get_double("airframe.inertia_ref_mass_kg");
  p.arm_length_m = s.get_double("airframe.arm_length_m");
  p.yaw_torque_per_thrust_m = s.get_double("airframe.yaw_torque_per_thrust_m");
  p.drag_xy_ns_per_m = s.get_double("airframe.drag_xy_ns_per_m");
  p.drag_z_ns_per_m = s.get_double("airframe.drag_z_ns_per_m");
  p.rot_drag_nms_per_rad = s.get_double("airframe.rot_drag_nms_per_rad");
  p.motor_tau_s = s.get_double("motor.tau_s");
  p.motor_max_thrust_n = s.get_double("motor.max_thrust_n");
  p.motor_fit_a2 = s.get_double("motor.fit_a2");
  p.motor_fit_a1 = s.get_double("motor.fit_a1");
  for (int i = 0; i < 4; ++i)
    p.motor_thrust_scale[i] = s.get_double("motor.thrust_scale_m" + std::to_string(i + 1));
  p.battery_sag_per_min = s.get_double("battery.sag_per_min");
  p.battery_min_fraction = s.get_double("battery.min_fraction");
  p.gravity_mps2 = s.get_double("env.gravity_mps2");
  p.ground_enabled = s.get_bool("env.ground_enabled");
  p.turbulence_torque_sd_nm = s.get_double("env.turbulence_torque_sd_nm");
  p.turbulence_tau_s = s.get_double("env.turbulence_tau_s");
  p.torque_offset_roll_nm = s.get_double("disturb.torque_roll_nm");
  p.torque_offset_pitch_nm = s.get_double("disturb.torque_pitch_nm");
  p.torque_offset_sd_nm = s.get_double("disturb.torque_sd_nm");
  p.torque_offset_onset_s = s.get_double("disturb.torque_onset_s");
  p.rk4_substeps = static_cast<int>(s.get_int("sim.rk4_substeps"));
  p.gyro_noise_density_dps_rthz = s.get_double("imu.gyro_noise_density_dps_rthz");
  p.acc_noise_density_g_rthz = s.get_double("imu.acc_noise_density_g_rthz");
  p.gyro_bias_sd_dps = s.get_double("imu.gyro_bias_sd_dps");
  p.acc_bias_sd_g = s.get_double("imu.acc_bias_sd_g");
  p.gyro_bias_rw_dps_rts = s.get_double("imu.gyro_bias_rw_dps_rts");
  p.acc_bias_rw_g_rts = s.get_double("imu.acc_bias_rw_g_rts");
  p.gyro_vibration_sd_dps = s.get_double("imu.gyro_vibration_sd_dps");
  p.acc_vibration_sd_g = s.get_double("imu.acc_vibration_sd_g");
  p.gyro_lpf_hz = s.get_double("imu.gyro_lpf_hz");
  p.acc_lpf_hz = s.get_double("imu.acc_lpf_hz");
  p.gyro_range_dps = s.get_double("imu.gyro_range_dps");
  p.acc_range_g = s.get_double("imu.acc_range_g");
  p.torque_delay_steps = static_cast<int>(s.get_int("link.torque_delay_steps"));
  p.init_z_m = s.get_double("init.z_m");
  p.init_roll_deg = s.get_double("init.roll_deg");
  p.init_pitch_deg = s.get_double("init.pitch_deg");
  p.init_yaw_deg = s.get_double("init.yaw_deg");
  p.seed = static_cast<std::uint64_t>(s.get_int("seed"));
  return p;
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
