<?xml version="1.0"?>
<!-- The nominal airframe with a gyro bias of a few deg/s per flight (`--sim-config
     config/airframes/gyro_bias.xml`): each flight draws a constant bias per axis with this SD, the
     rest calibration's residue on a warm or knocked sensor. The expert's filter and integrals reject it. -->
<simulator name="gyro_bias">
  <param name="imu.gyro_bias_sd_dps" value="3"/>
</simulator>
