<?xml version="1.0"?>
<!-- A validation condition (the demo's model selection flies it; no test does): a constant gyro bias per
     flight, SD 2 deg/s per axis. -->
<simulator name="gyro_bias_2">
  <param name="imu.gyro_bias_sd_dps" value="2"/>
</simulator>
