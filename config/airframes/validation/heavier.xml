<?xml version="1.0"?>
<!-- A validation airframe (the demo's model selection flies it; no test does): +20 % mass, and so +20 %
     inertia, 50 ms motor lag, 2 steps of torque delay. Not the test's `heavy`. -->
<simulator name="heavier">
  <param name="airframe.mass_kg" value="0.042"/>
  <param name="motor.tau_s" value="0.05"/>
  <param name="link.torque_delay_steps" value="2"/>
</simulator>
