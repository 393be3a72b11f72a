<?xml version="1.0"?>
<!-- The commander's parameters: paramgen (common/gen) makes the CommanderParams struct and its declaration
     table from this file. `snnpilot components` lists them with the commander component's own. -->
<params struct="CommanderParams" namespace="snnpilot::commander" binding="commander_binding"
        doc="The commander's profiles and outer loops (the position PIDs have no D: PidGains::kd stays 0).">
  <include header="snnpilot/expert/pid.hpp"/>
  <member name="pos_xy" type="expert::PidGains" doc="horizontal position PID"/>
  <member name="pos_z" type="expert::PidGains" doc="altitude PID"/>
  <member name="vel_xy" type="expert::PidGains" doc="horizontal velocity PID"/>
  <member name="vel_z" type="expert::PidGains" doc="vertical velocity PID"/>
  <group doc="position controller (Crazyflie defaults): position P(I) → velocity setpoint, velocity PI → roll/pitch, thrust">
    <double name="pos.xy_kp" member="pos_xy.kp" default="2.0" unit="1/s" min="0" max="100" doc="position P gain (m/s per m), CF default"/>
    <double name="pos.xy_ki" member="pos_xy.ki" default="0.0" unit="1/s^2" min="0" max="100" doc="position I gain"/>
    <double name="pos.xy_ilimit" member="pos_xy.i_limit" default="2.0" unit="m*s" min="0" max="100" doc="position integral bound"/>
    <double name="pos.z_kp" member="pos_z.kp" default="2.0" unit="1/s" min="0" max="100" doc="altitude P gain (m/s per m)"/>
    <double name="pos.z_ki" member="pos_z.ki" default="0.5" unit="1/s^2" min="0" max="100" doc="altitude I gain"/>
    <double name="pos.z_ilimit" member="pos_z.i_limit" default="2.0" unit="m*s" min="0" max="100" doc="altitude integral bound"/>
    <double name="vel.xy_kp" member="vel_xy.kp" default="25.0" unit="deg/(m/s)" min="0" max="1000" doc="velocity P gain (deg of tilt per m/s)"/>
    <double name="vel.xy_ki" member="vel_xy.ki" default="1.0" unit="deg/m" min="0" max="1000" doc="velocity I gain"/>
    <double name="vel.xy_ilimit" member="vel_xy.i_limit" default="20.0" unit="m" min="0" max="1000" doc="velocity integral bound"/>
    <double name="vel.z_kp" member="vel_z.kp" default="25.0" unit="1/(m/s)" min="0" max="1000" doc="vertical velocity P gain (times thrust_scale)"/>
    <double name="vel.z_ki" member="vel_z.ki" default="15.0" unit="1/m" min="0" max="1000" doc="vertical velocity I gain (times thrust_scale)"/>
    <double name="vel.z_ilimit" member="vel_z.i_limit" default="1.5" unit="m" min="0" max="100" doc="vertical velocity integral bound"/>
    <double name="pos.vxy_max_mps" member="vxy_max_mps" default="1.0" unit="m/s" min="0.01" max="10" doc="horizontal velocity setpoint bound"/>
    <double name="pos.vz_max_mps" member="vz_max_mps" default="1.0" unit="m/s" min="0.01" max="10" doc="vertical velocity setpoint bound"/>
    <double name="pos.rp_limit_deg" member="rp_limit_deg" default="20.0" unit="deg" min="1" max="45" doc="roll/pitch setpoint bound of the position controller"/>
    <double name="thrust.base" member="thrust_base" default="0.0" min="0" max="65535" doc="hover thrust; 0 = what the simulator needs (CF: 36000 stock)"/>
    <double name="thrust.scale" member="thrust_scale" default="1000.0" min="0" max="1e5" doc="thrust per unit of vertical velocity PID output"/>
    <double name="thrust.min" member="thrust_min" default="20000.0" min="0" max="65535" doc="lowest thrust the altitude hold commands"/>
    <int name="pos.divider" member="position_divider" default="5" unit="steps" min="1" max="100" doc="control steps per position update (5: 100 Hz)"/>
  </group>
  <group doc="hover profile">
    <double name="hover.z_m" member="hover_z_m" default="1.0" unit="m" min="0.1" max="10" doc="hover height"/>
    <double name="hover.seconds" member="hover_seconds" default="60.0" unit="s" min="0.1" max="86400" doc="length of the hover profile"/>
  </group>
  <group doc="step test (docs/method.md §6)">
    <double name="step.amplitude_deg" member="step_amplitude_deg" default="10.0" unit="deg" min="0" max="45" doc="roll step size (paper: 10)"/>
    <double name="step.t0_s" member="step_t0_s" default="2.0" unit="s" min="0" max="60" doc="level before the first step"/>
    <double name="step.t1_s" member="step_t1_s" default="1.5" unit="s" min="0" max="60" doc="time at +amplitude"/>
    <double name="step.t2_s" member="step_t2_s" default="1.5" unit="s" min="0" max="60" doc="time at -amplitude"/>
    <double name="step.t3_s" member="step_t3_s" default="2.5" unit="s" min="0" max="60" doc="level after the steps"/>
  </group>
  <group doc="position step">
    <double name="position.step_x_m" member="pos_step_x_m" default="1.0" unit="m" min="-10" max="10" doc="position step in x"/>
    <double name="position.hold_s" member="pos_hold_s" default="3.0" unit="s" min="0" max="600" doc="hover at the origin first"/>
    <double name="position.out_s" member="pos_out_s" default="5.0" unit="s" min="0" max="600" doc="time at the stepped position"/>
    <double name="position.back_s" member="pos_back_s" default="5.0" unit="s" min="0" max="600" doc="time back at the origin"/>
  </group>
  <group doc="manual flight: a pilot's stick, kept in the room">
    <double name="manual.max_angle_deg" member="manual_max_angle_deg" default="20.0" unit="deg" min="0" max="45" doc="largest roll/pitch the pilot commands"/>
    <double name="manual.max_yaw_rate_dps" member="manual_max_yaw_rate_dps" default="90.0" unit="deg/s" min="0" max="500" doc="largest yaw rate the pilot commands"/>
    <double name="manual.min_bw_radps" member="manual_min_bw_radps" default="1.0" unit="rad/s" min="0.1" max="100" doc="slowest stick bandwidth"/>
    <double name="manual.max_bw_radps" member="manual_max_bw_radps" default="15.0" unit="rad/s" min="0.1" max="100" doc="fastest stick bandwidth"/>
    <double name="manual.hold_probability" member="manual_hold_probability" default="0.2" min="0" max="1" doc="chance a segment is a short level hold"/>
    <double name="manual.min_dwell_s" member="manual_min_dwell_s" default="0.15" unit="s" min="0.01" max="60" doc="shortest time the stick rests on one target (drawn as 1–4 stick time constants)"/>
    <double name="manual.max_dwell_s" member="manual_max_dwell_s" default="3.0" unit="s" min="0.01" max="60" doc="longest time the stick rests on one target"/>
    <double name="manual.room_kp_deg_per_m" member="manual_room_kp_deg_per_m" default="4.0" unit="deg/m" min="0" max="100" doc="how hard the pilot steers back to the room centre"/>
    <double name="manual.room_kd_deg_per_mps" member="manual_room_kd_deg_per_mps" default="6.0" unit="deg/(m/s)" min="0" max="100" doc="pilot's damping of drift"/>
    <double name="manual.z_min_m" member="manual_z_min_m" default="0.6" unit="m" min="0.1" max="10" doc="lowest height the pilot flies at"/>
    <double name="manual.z_max_m" member="manual_z_max_m" default="1.6" unit="m" min="0.1" max="10" doc="highest height the pilot flies at"/>
    <double name="manual.seconds" member="manual_seconds" default="1200.0" unit="s" min="1" max="86400" doc="length of the manual profile (20 min)"/>
  </group>
</params>
