<?xml version="1.0" encoding="UTF-8"?>
<!-- The simulated Crazyflie flown by the split SNNs: estimator_snn -> attitude -> controller_snn -> torque,
     in lockstep over Fast DDS. Each network has its own weights topic (KEEP_LAST 1 keeps one blob per topic).
       snnpilot weights init --kind estimator --out models/estimator.snnw
       snnpilot weights init --kind controller --out models/controller.snnw
       snnpilot run pipelines/sim_split_snn.xml
       snnpilot weights push models/controller_v2.snnw --topic weights_controller -->
<pipeline name="sim_split_snn" vehicle="cf1">
  <dds profiles="../config/dds_default.xml"/>
  <component type="estimator_snn" name="estimator">
    <param name="model" value="models/estimator.snnw"/>
    <remap from="weights" to="weights_estimator"/>
  </component>
  <component type="controller_snn" name="controller">
    <param name="model" value="models/controller.snnw"/>
    <remap from="weights" to="weights_controller"/>
  </component>
  <component type="commander" name="commander">
    <param name="profile" value="step"/>
    <param name="seed" value="1"/>
  </component>
  <component type="bridge_sim" name="bridge">
    <param name="mode" value="lockstep"/>
    <param name="seconds" value="7.5"/>
    <param name="seed" value="1"/>
    <param name="min_imu_subscribers" value="2"/>
  </component>
</pipeline>
