<?xml version="1.0" encoding="UTF-8"?>
<!-- The simulated Crazyflie flown by the merged SNN (imu + setpoint -> torque), in lockstep over Fast DDS.
     Make a network first (untrained: it will not fly well; a trained one comes from the trainer):
       snnpilot weights init --kind merged --out models/merged.snnw
       snnpilot run pipelines/sim_merged_snn.xml
     New weights hot-swap in flight: snnpilot weights push models/merged_v2.snnw -->
<pipeline name="sim_merged_snn" vehicle="cf1">
  <dds profiles="../config/dds_default.xml"/>
  <component type="merged_snn" name="snn">
    <param name="model" value="models/merged.snnw"/>
  </component>
  <component type="commander" name="commander">
    <param name="profile" value="step"/>
    <param name="seed" value="1"/>
  </component>
  <component type="bridge_sim" name="bridge">
    <param name="mode" value="lockstep"/>
    <param name="seconds" value="7.5"/>
    <param name="seed" value="1"/>
  </component>
</pipeline>
