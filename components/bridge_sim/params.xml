<?xml version="1.0"?>
<!-- The bridge_sim component's parameters: paramgen (common/gen) makes BridgeSimParams and its declaration
     table from this file. The simulator's own parameters are bridge_crazyflie/sim/params.xml. -->
<params struct="BridgeSimParams" namespace="snnpilot::sim" binding="bridge_sim_binding"
        doc="What the bridge_sim component is configured with besides SimParams.">
  <include header="snnpilot/commander/commander.hpp"/>
  <enumtype name="Mode" values="lockstep|realtime" doc="lockstep: a step advances when its torque arrived (or after deadline_ms); realtime: every 2 ms."/>
  <string name="sim_config" member="sim_config" default="" doc="simulator XML over config/crazyflie_teensy.xml (empty: that file alone)"/>
  <int name="seed" member="seed" type="std::uint64_t" default="1" min="0" max="1e15" doc="seed of sensor noise, biases, turbulence and disturbances"/>
  <enum name="mode" member="mode" type="Mode" names="kModeNames" default="lockstep" doc="lockstep: advance when step t's torque arrived; realtime: every 2 ms"/>
  <double name="seconds" member="seconds" default="10.0" unit="s" min="0" max="1e7" doc="simulated time, then end the run (0: until stopped)"/>
  <double name="deadline_ms" member="deadline_ms" default="200.0" unit="ms" min="0.1" max="60000" doc="lockstep: wait this long for a torque, then hold the last one (a miss)"/>
  <double name="start_timeout_s" member="start_timeout_s" default="10.0" unit="s" min="0" max="3600" doc="wait this long for the subscribers below before starting anyway"/>
  <int name="min_imu_subscribers" member="min_imu_subscribers" default="1" min="0" max="100" doc="start when this many imu subscribers matched"/>
  <int name="min_pose_subscribers" member="min_pose_subscribers" default="0" min="0" max="100" doc="start when this many pose subscribers matched (e.g. a commander and a logger)"/>
  <enum name="disturbance" member="disturbance" type="commander::DisturbanceMode" names="commander::kDisturbanceModeNames" default="off" doc="disturbance added to the received torque (augmentation)"/>
</params>
