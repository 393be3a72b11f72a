<?xml version="1.0"?>
<!-- The simulated Crazyflie's parameters: paramgen (common/gen) makes the SimParams struct and its
     declaration table from this file. config/crazyflie_teensy.xml lists every value; `snnpilot sim-config`
     writes it. -->
<params struct="SimParams" namespace="snnpilot::sim" binding="sim_param_binding"
        doc="Typed simulator parameters (SI units unless the name says otherwise).">
  <group doc="airframe (docs/method.md §4: the 35 g Teensy-deck airframe, 20 mm motors)">
    <double name="airframe.mass_kg" member="mass_kg" default="0.035" unit="kg" min="0.01" max="0.2" doc="take-off mass (35 g: Teensy deck, 20 mm motors)"/>
    <double name="airframe.inertia_ref_xx" member="inertia_ref_xx" default="16.57e-6" unit="kg*m^2" min="1e-7" max="1e-3" doc="roll inertia measured at inertia_ref_mass_kg (Förster 2015)"/>
    <double name="airframe.inertia_ref_yy" member="inertia_ref_yy" default="16.66e-6" unit="kg*m^2" min="1e-7" max="1e-3" doc="pitch inertia at the reference mass"/>
    <double name="airframe.inertia_ref_zz" member="inertia_ref_zz" default="29.26e-6" unit="kg*m^2" min="1e-7" max="1e-3" doc="yaw inertia at the reference mass"/>
    <double name="airframe.inertia_ref_mass_kg" member="inertia_ref_mass_kg" default="0.029" unit="kg" min="0.01" max="0.2" doc="mass the reference inertia belongs to; inertia scales by mass/this (35 g: +21 %)"/>
    <double name="airframe.arm_length_m" member="arm_length_m" default="0.046" unit="m" min="0.01" max="0.5" doc="centre to motor axis (X layout)"/>
    <double name="airframe.yaw_torque_per_thrust_m" member="yaw_torque_per_thrust_m" default="0.006" unit="m" min="0.0" max="0.05" doc="rotor reaction torque per newton of thrust (firmware: 0.005-0.007)"/>
    <double name="airframe.drag_xy_ns_per_m" member="drag_xy_ns_per_m" default="0.01" unit="N*s/m" min="0.0" max="1.0" doc="linear (rotor) drag along body x and y (Förster 2015: ~0.006 at 27 g hover)"/>
    <double name="airframe.drag_z_ns_per_m" member="drag_z_ns_per_m" default="0.01" unit="N*s/m" min="0.0" max="1.0" doc="linear drag along body z"/>
    <double name="airframe.rot_drag_nms_per_rad" member="rot_drag_nms_per_rad" default="1e-7" unit="N*m*s/rad" min="0.0" max="1e-3" doc="rotational damping"/>
  </group>
  <group doc="motors">
    <double name="motor.tau_s" member="motor_tau_s" default="0.03" unit="s" min="0.0" max="0.2" doc="first-order motor lag time constant (30-70 ms, not fitted to logs)"/>
    <double name="motor.max_thrust_n" member="motor_max_thrust_n" default="0.18" unit="N" min="0.05" max="1.0" doc="thrust of one motor at full command (thrust-upgrade kit, closest to 20 mm motors)"/>
    <double name="motor.fit_a2" member="motor_fit_a2" default="0.0915" min="0.0" max="1.0" doc="Bitcraze thrust fit, u^2 coefficient (shape)"/>
    <double name="motor.fit_a1" member="motor_fit_a1" default="0.0677" min="0.0" max="1.0" doc="Bitcraze thrust fit, u coefficient (shape)"/>
    <double name="motor.thrust_scale_m1" member="motor_thrust_scale[0]" default="1.0" min="0.5" max="1.5" doc="thrust of M1 (front-right) over the fit's at every command (imbalance: a weak motor &lt; 1)"/>
    <double name="motor.thrust_scale_m2" member="motor_thrust_scale[1]" default="1.0" min="0.5" max="1.5" doc="thrust of M2 (back-right) over the fit's"/>
    <double name="motor.thrust_scale_m3" member="motor_thrust_scale[2]" default="1.0" min="0.5" max="1.5" doc="thrust of M3 (back-left) over the fit's"/>
    <double name="motor.thrust_scale_m4" member="motor_thrust_scale[3]" default="1.0" min="0.5" max="1.5" doc="thrust of M4 (front-left) over the fit's"/>
  </group>
  <group doc="battery: full thrust is max(battery.min_fraction, 1 - battery.sag_per_min · t/60 s) of the fit's">
    <double name="battery.sag_per_min" member="battery_sag_per_min" default="0.0" unit="1/min" min="0.0" max="0.5" doc="fraction of full thrust lost per minute of flight (linear in time from step 0; 0 = off)"/>
    <double name="battery.min_fraction" member="battery_min_fraction" default="0.7" min="0.1" max="1.0" doc="floor of that fraction: full thrust never falls below this share of the fit's"/>
  </group>
  <group doc="environment">
    <double name="env.gravity_mps2" member="gravity_mps2" default="9.81" unit="m/s^2" min="0.0" max="20.0" doc="gravitational acceleration"/>
    <bool name="env.ground_enabled" member="ground_enabled" default="true" doc="a floor at z = 0 the drone cannot fall through"/>
    <double name="env.turbulence_torque_sd_nm" member="turbulence_torque_sd_nm" default="2e-5" unit="N*m" min="0.0" max="1e-2" doc="SD of a slowly varying random body torque (air, prop imbalance); spreads repeated runs"/>
    <double name="env.turbulence_tau_s" member="turbulence_tau_s" default="0.3" unit="s" min="0.001" max="100.0" doc="correlation time of that torque"/>
  </group>
  <group doc="a constant body torque (CoM offset), signs as the TorqueCommand's: roll &gt; 0 rolls right (+τx), pitch &gt; 0 raises the nose (−τy); plus a per-flight normal draw on each axis">
    <double name="disturb.torque_roll_nm" member="torque_offset_roll_nm" default="0.0" unit="N*m" min="-2e-3" max="2e-3" doc="constant roll torque (CoM offset: 2 mm at hover ~7e-4); &gt; 0 rolls right (+x), as a + roll command"/>
    <double name="disturb.torque_pitch_nm" member="torque_offset_pitch_nm" default="0.0" unit="N*m" min="-2e-3" max="2e-3" doc="constant pitch torque; &gt; 0 raises the nose (legacy pitch grows), as a + pitch command"/>
    <double name="disturb.torque_sd_nm" member="torque_offset_sd_nm" default="0.0" unit="N*m" min="0.0" max="5e-4" doc="SD of a per-flight random part added to each of those two (drawn from the seed)"/>
    <double name="disturb.torque_onset_s" member="torque_offset_onset_s" default="0.0" unit="s" min="0.0" max="3600.0" doc="flight time the constant torque starts at (0 = from the start)"/>
  </group>
  <group doc="integration">
    <int name="sim.rk4_substeps" member="rk4_substeps" default="1" min="1" max="100" doc="RK4 steps per 1 kHz tick (1 = integrate at 1 kHz)"/>
  </group>
  <group doc="IMU">
    <double name="imu.gyro_noise_density_dps_rthz" member="gyro_noise_density_dps_rthz" default="0.01" unit="deg/s/sqrt(Hz)" min="0.0" max="10.0" doc="gyro white noise density"/>
    <double name="imu.acc_noise_density_g_rthz" member="acc_noise_density_g_rthz" default="300e-6" unit="g/sqrt(Hz)" min="0.0" max="1.0" doc="accelerometer white noise density"/>
    <double name="imu.gyro_bias_sd_dps" member="gyro_bias_sd_dps" default="0.1" unit="deg/s" min="0.0" max="20.0" doc="spread of the constant gyro bias per flight (left after the firmware's rest calibration)"/>
    <double name="imu.acc_bias_sd_g" member="acc_bias_sd_g" default="0.004" unit="g" min="0.0" max="0.5" doc="spread of the constant accelerometer bias per flight"/>
    <double name="imu.gyro_bias_rw_dps_rts" member="gyro_bias_rw_dps_rts" default="0.005" unit="deg/s/sqrt(s)" min="0.0" max="10.0" doc="gyro bias random walk"/>
    <double name="imu.acc_bias_rw_g_rts" member="acc_bias_rw_g_rts" default="0.0002" unit="g/sqrt(s)" min="0.0" max="1.0" doc="accelerometer bias random walk"/>
    <double name="imu.gyro_vibration_sd_dps" member="gyro_vibration_sd_dps" default="8.0" unit="deg/s" min="0.0" max="200.0" doc="motor vibration on the gyro at full thrust (scales with thrust), before the low-pass"/>
    <double name="imu.acc_vibration_sd_g" member="acc_vibration_sd_g" default="0.5" unit="g" min="0.0" max="10.0" doc="motor vibration on the accelerometer at full thrust, before the low-pass"/>
    <double name="imu.gyro_lpf_hz" member="gyro_lpf_hz" default="80.0" unit="Hz" min="0.0" max="499.0" doc="firmware gyro Butterworth cutoff (0 = off)"/>
    <double name="imu.acc_lpf_hz" member="acc_lpf_hz" default="30.0" unit="Hz" min="0.0" max="499.0" doc="firmware accelerometer Butterworth cutoff (0 = off)"/>
    <double name="imu.gyro_range_dps" member="gyro_range_dps" default="2000.0" unit="deg/s" min="100.0" max="5000.0" doc="gyro full scale (clips)"/>
    <double name="imu.acc_range_g" member="acc_range_g" default="16.0" unit="g" min="2.0" max="32.0" doc="accelerometer full scale (clips)"/>
  </group>
  <group doc="link to the controller (the deck's reply carries the previous step's output)">
    <int name="link.torque_delay_steps" member="torque_delay_steps" default="1" unit="steps" min="0" max="63" doc="control steps (2 ms) between a torque command and the mixer using it (deck reply: 1)"/>
  </group>
  <group doc="initial condition">
    <double name="init.z_m" member="init_z_m" default="1.0" unit="m" min="0.0" max="100.0" doc="start height; above 0 the drone starts hovering"/>
    <double name="init.roll_deg" member="init_roll_deg" default="0.0" unit="deg" min="-90.0" max="90.0" doc="start roll"/>
    <double name="init.pitch_deg" member="init_pitch_deg" default="0.0" unit="deg" min="-90.0" max="90.0" doc="start pitch (legacy sign, nose up &gt; 0)"/>
    <double name="init.yaw_deg" member="init_yaw_deg" default="0.0" unit="deg" min="-180.0" max="180.0" doc="start yaw"/>
  </group>
  <group doc="randomness">
    <int name="seed" member="seed" type="std::uint64_t" default="1" min="0" max="9.0e15" doc="seed of the sensor noise and biases, and (streams of their own) the torque draw and --randomize"/>
  </group>
</params>
