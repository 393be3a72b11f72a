<?xml version="1.0" encoding="UTF-8"?>
<!-- The air side: the simulated Crazyflie flown by the merged SNN, the expert in shadow, the runtime-
     assurance switch between them, and the ground link. Pair it with pipelines/ground.xml (commander,
     recorder, trainer) on the same vehicle name:

       snnpilot weights init --kind merged --out models/merged.snnw        (or a trained one)
       snnpilot run pipelines/air.xml --set snn.model=models/merged.snnw    (model file: --set, default below)
       snnpilot run pipelines/ground.xml                                    (another process or machine)

     Two machines: both with --dds config/dds_two_hosts.xml (edit its addresses). Another drone: --vehicle cf2
     on both sides (topics are rt/<vehicle>/...; one ground process per vehicle).

       imu, pose ──► snn ─► torque_snn ──┐
       imu, setpoint ► expert ─► torque_expert, sample ─► assurance ─► torque ─► bridge
       pose ─► (ground: commander) ─► setpoint_ground ─► ground_link ─► setpoint
       sample ─► (ground: recorder, trainer) ─► weights ─► snn                                   -->
<pipeline name="air" vehicle="cf1">
  <dds profiles="../config/dds_one_host.xml"/>
  <!-- one setpoint per pose: the ground's, or held / a level failsafe when the link is quiet -->
  <component type="ground_link" name="ground_link"/>
  <component type="merged_snn" name="snn">
    <param name="model" value="models/merged.snnw"/>
    <remap from="torque" to="torque_snn"/>
  </component>
  <component type="expert" name="expert">
    <param name="flown_by" value="snn"/>
    <!-- its attitude integrals integrate only after steps it flew (expert/fallback.hpp): it reads who
         flew from the assurance's torque -->
    <param name="shadow_integrals" value="held"/>
    <remap from="torque" to="torque_expert"/>
    <remap from="flown" to="torque"/>
    <remap from="attitude" to="attitude_expert"/>
  </component>
  <!-- the expert's torque replaces the SNN's on a step whose rate error exceeds 35 deg/s -->
  <component type="assurance" name="assurance"/>
  <component type="bridge_sim" name="bridge">
    <param name="mode" value="realtime"/>
    <param name="seconds" value="60"/>
    <param name="seed" value="1"/>
    <param name="min_imu_subscribers" value="2"/>   <!-- snn, expert -->
    <param name="min_pose_subscribers" value="2"/>  <!-- ground_link, the ground's commander -->
    <param name="start_timeout_s" value="30"/>
  </component>
</pipeline>
