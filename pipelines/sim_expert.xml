<?xml version="1.0" encoding="UTF-8"?>
<!-- The simulated Crazyflie flown by its own flight stack, in lockstep over Fast DDS, recorded.
     snnpilot run pipelines/sim_expert.xml          (any component can be moved to another process with
     snnpilot component TYPE --param ...; lockstep keeps the run deterministic wherever they are) -->
<pipeline name="sim_expert" vehicle="cf1">
  <dds profiles="../config/dds_default.xml"/>
  <component type="bridge_sim" name="bridge">
    <param name="mode" value="lockstep"/>
    <param name="seconds" value="7.5"/>
    <param name="seed" value="1"/>
  </component>
  <component type="commander" name="commander">
    <param name="profile" value="step"/>
    <param name="seed" value="1"/>
  </component>
  <component type="expert" name="expert"/>
  <component type="recorder" name="recorder">
    <param name="out" value="data/sim_expert"/>
  </component>
</pipeline>
