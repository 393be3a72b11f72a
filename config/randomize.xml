<?xml version="1.0"?>
<!-- Per-flight randomisation of the simulated airframe for recordings (`snnpilot record|dagger
     --randomize config/randomize.xml`). Each flight draws every value below from its seed, uniformly in
     [lo, hi] (dist="loguniform": uniform in log; an int parameter: an integer in lo..hi), and the draws
     replace the configured values; OUT/airframes.csv lists them per flight file. Names and bounds are
     checked against bridge_crazyflie/sim/params.xml. -->
<randomize>
  <!-- 26-46 g (35 g nominal: -25 % to +30 %, a bare frame to one with a heavy deck and battery); the inertia
       below also scales with mass (inertia_ref_mass_kg 29 g). It contains the robustness test's heavy and
       light airframes (config/airframes/): the network has seen airframes like them, not them. -->
  <param name="airframe.mass_kg" lo="0.026" hi="0.046"/>
  <!-- reference inertias +-20 % (Foerster 2015: 16.57e-6, 16.66e-6, 29.26e-6) -->
  <param name="airframe.inertia_ref_xx" lo="1.33e-05" hi="1.99e-05"/>
  <param name="airframe.inertia_ref_yy" lo="1.33e-05" hi="2.00e-05"/>
  <param name="airframe.inertia_ref_zz" lo="2.34e-05" hi="3.51e-05"/>
  <!-- motor lag 18-70 ms (docs/method.md §4: 30-70 ms; faster motors or new propellers below that) -->
  <param name="motor.tau_s" lo="0.018" hi="0.07" dist="loguniform"/>
  <!-- the deck's reply: one or two control steps -->
  <param name="link.torque_delay_steps" lo="1" hi="2"/>
  <!-- vibration at full thrust, half to twice the nominal 8 deg/s and 0.5 g -->
  <param name="imu.gyro_vibration_sd_dps" lo="4" hi="16" dist="loguniform"/>
  <param name="imu.acc_vibration_sd_g" lo="0.25" hi="1" dist="loguniform"/>
  <!-- the gyro bias left after the rest calibration -->
  <param name="imu.gyro_bias_sd_dps" lo="0.05" hi="0.5"/>
  <!-- spread of the constant body torque (a 2 mm CoM offset at hover: 7e-4 N*m) -->
  <param name="disturb.torque_sd_nm" lo="0" hi="5e-04"/>
  <!-- motor/propeller imbalance, +-5 % per motor -->
  <param name="motor.thrust_scale_m1" lo="0.95" hi="1.05"/>
  <param name="motor.thrust_scale_m2" lo="0.95" hi="1.05"/>
  <param name="motor.thrust_scale_m3" lo="0.95" hi="1.05"/>
  <param name="motor.thrust_scale_m4" lo="0.95" hi="1.05"/>
  <!-- up to 4 % of full thrust lost per minute (10 % over a 2.5 min flight) -->
  <param name="battery.sag_per_min" lo="0" hi="0.04"/>
</randomize>
