<?xml version="1.0"?>
<!-- The simulated Crazyflie (35 g Teensy-deck airframe), docs/method.md section 4. Every parameter of
     bridge_crazyflie/sim/params.xml, with its default; a file given to the sim-config option may list any subset.
     Regenerate with: snnpilot sim-config > config/crazyflie_teensy.xml -->
<simulator name="crazyflie_teensy">
  <param name="airframe.mass_kg" value="0.035"/>  <!-- kg [0.01, 0.2]: take-off mass (35 g: Teensy deck, 20 mm motors) -->
  <param name="airframe.inertia_ref_xx" value="1.657e-05"/>  <!-- kg*m^2 [1e-07, 0.001]: roll inertia measured at inertia_ref_mass_kg (Förster 2015) -->
  <param name="airframe.inertia_ref_yy" value="1.666e-05"/>  <!-- kg*m^2 [1e-07, 0.001]: pitch inertia at the reference mass -->
  <param name="airframe.inertia_ref_zz" value="2.926e-05"/>  <!-- kg*m^2 [1e-07, 0.001]: yaw inertia at the reference mass -->
  <param name="airframe.inertia_ref_mass_kg" value="0.029"/>  <!-- kg [0.01, 0.2]: mass the reference inertia belongs to; inertia scales by mass/this (35 g: +21 %) -->
  <param name="airframe.arm_length_m" value="0.046"/>  <!-- m [0.01, 0.5]: centre to motor axis (X layout) -->
  <param name="airframe.yaw_torque_per_thrust_m" value="0.006"/>  <!-- m [0, 0.05]: rotor reaction torque per newton of thrust (firmware: 0.005-0.007) -->
  <param name="airframe.drag_xy_ns_per_m" value="0.01"/>  <!-- N*s/m [0, 1]: linear (rotor) drag along body x and y (Förster 2015: ~0.006 at 27 g hover) -->
  <param name="airframe.drag_z_ns_per_m" value="0.01"/>  <!-- N*s/m [0, 1]: linear drag along body z -->
  <param name="airframe.rot_drag_nms_per_rad" value="1e-07"/>  <!-- N*m*s/rad [0, 0.001]: rotational damping -->
  <param name="motor.tau_s" value="0.03"/>  <!-- s [0, 0.2]: first-order motor lag time constant (30-70 ms, not fitted to logs) -->
  <param name="motor.max_thrust_n" value="0.18"/>  <!-- N [0.05, 1]: thrust of one motor at full command (thrust-upgrade kit, closest to 20 mm motors) -->
  <param name="motor.fit_a2" value="0.0915"/>  <!-- [0, 1]: Bitcraze thrust fit, u^2 coefficient (shape) -->
  <param name="motor.fit_a1" value="0.0677"/>  <!-- [0, 1]: Bitcraze thrust fit, u coefficient (shape) -->
  <param name="motor.thrust_scale_m1" value="1"/>  <!-- [0.5, 1.5]: thrust of M1 (front-right) over the fit's at every command (imbalance: a weak motor < 1) -->
  <param name="motor.thrust_scale_m2" value="1"/>  <!-- [0.5, 1.5]: thrust of M2 (back-right) over the fit's -->
  <param name="motor.thrust_scale_m3" value="1"/>  <!-- [0.5, 1.5]: thrust of M3 (back-left) over the fit's -->
  <param name="motor.thrust_scale_m4" value="1"/>  <!-- [0.5, 1.5]: thrust of M4 (front-left) over the fit's -->
  <param name="battery.sag_per_min" value="0"/>  <!-- 1/min [0, 0.5]: fraction of full thrust lost per minute of flight (linear in time from step 0; 0 = off) -->
  <param name="battery.min_fraction" value="0.7"/>  <!-- [0.1, 1]: floor of that fraction: full thrust never falls below this share of the fit's -->
  <param name="env.gravity_mps2" value="9.81"/>  <!-- m/s^2 [0, 20]: gravitational acceleration -->
  <param name="env.ground_enabled" value="true"/>  <!--: a floor at z = 0 the drone cannot fall through -->
  <param name="env.turbulence_torque_sd_nm" value="2e-05"/>  <!-- N*m [0, 0.01]: SD of a slowly varying random body torque (air, prop imbalance); spreads repeated runs -->
  <param name="env.turbulence_tau_s" value="0.3"/>  <!-- s [0.001, 100]: correlation time of that torque -->
  <param name="disturb.torque_roll_nm" value="0"/>  <!-- N*m [-0.002, 0.002]: constant roll torque (CoM offset: 2 mm at hover ~7e-4); > 0 rolls right (+x), as a + roll command -->
  <param name="disturb.torque_pitch_nm" value="0"/>  <!-- N*m [-0.002, 0.002]: constant pitch torque; > 0 raises the nose (legacy pitch grows), as a + pitch command -->
  <param name="disturb.torque_sd_nm" value="0"/>  <!-- N*m [0, 0.0005]: SD of a per-flight random part added to each of those two (drawn from the seed) -->
  <param name="disturb.torque_onset_s" value="0"/>  <!-- s [0, 3600]: flight time the constant torque starts at (0 = from the start) -->
  <param name="sim.rk4_substeps" value="1"/>  <!-- [1, 100]: RK4 steps per 1 kHz tick (1 = integrate at 1 kHz) -->
  <param name="imu.gyro_noise_density_dps_rthz" value="0.01"/>  <!-- deg/s/sqrt(Hz) [0, 10]: gyro white noise density -->
  <param name="imu.acc_noise_density_g_rthz" value="0.0003"/>  <!-- g/sqrt(Hz) [0, 1]: accelerometer white noise density -->
  <param name="imu.gyro_bias_sd_dps" value="0.1"/>  <!-- deg/s [0, 20]: spread of the constant gyro bias per flight (left after the firmware's rest calibration) -->
  <param name="imu.acc_bias_sd_g" value="0.004"/>  <!-- g [0, 0.5]: spread of the constant accelerometer bias per flight -->
  <param name="imu.gyro_bias_rw_dps_rts" value="0.005"/>  <!-- deg/s/sqrt(s) [0, 10]: gyro bias random walk -->
  <param name="imu.acc_bias_rw_g_rts" value="0.0002"/>  <!-- g/sqrt(s) [0, 1]: accelerometer bias random walk -->
  <param name="imu.gyro_vibration_sd_dps" value="8"/>  <!-- deg/s [0, 200]: motor vibration on the gyro at full thrust (scales with thrust), before the low-pass -->
  <param name="imu.acc_vibration_sd_g" value="0.5"/>  <!-- g [0, 10]: motor vibration on the accelerometer at full thrust, before the low-pass -->
  <param name="imu.gyro_lpf_hz" value="80"/>  <!-- Hz [0, 499]: firmware gyro Butterworth cutoff (0 = off) -->
  <param name="imu.acc_lpf_hz" value="30"/>  <!-- Hz [0, 499]: firmware accelerometer Butterworth cutoff (0 = off) -->
  <param name="imu.gyro_range_dps" value="2000"/>  <!-- deg/s [100, 5000]: gyro full scale (clips) -->
  <param name="imu.acc_range_g" value="16"/>  <!-- g [2, 32]: accelerometer full scale (clips) -->
  <param name="link.torque_delay_steps" value="1"/>  <!-- steps [0, 63]: control steps (2 ms) between a torque command and the mixer using it (deck reply: 1) -->
  <param name="init.z_m" value="1"/>  <!-- m [0, 100]: start height; above 0 the drone starts hovering -->
  <param name="init.roll_deg" value="0"/>  <!-- deg [-90, 90]: start roll -->
  <param name="init.pitch_deg" value="0"/>  <!-- deg [-90, 90]: start pitch (legacy sign, nose up > 0) -->
  <param name="init.yaw_deg" value="0"/>  <!-- deg [-180, 180]: start yaw -->
  <param name="seed" value="1"/>  <!-- [0, 9e+15]: seed of the sensor noise and biases, and (streams of their own) the torque draw and --randomize -->
</simulator>
