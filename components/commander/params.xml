<?xml version="1.0"?>
<!-- The commander component's own parameters: paramgen (common/gen) makes CommanderComponentParams and its
     declaration table from this file. The profiles' and loops' parameters are flight/commander/params.xml. -->
<params struct="CommanderComponentParams" namespace="snnpilot::commander" binding="commander_component_binding"
        doc="What the commander component is configured with besides CommanderParams.">
  <string name="profile" member="profile" default="hover" doc="step | hover | manual | position | a CSV file t,roll,pitch,yaw_rate[,thrust]"/>
  <int name="seed" member="seed" type="std::uint64_t" default="1" min="0" max="1e15" doc="seed of the manual pilot"/>
  <string name="sim_config" member="sim_config" default="" doc="simulator XML whose hover thrust is the base thrust when thrust.base is 0 (empty: config/crazyflie_teensy.xml)"/>
</params>
