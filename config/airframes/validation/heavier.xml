<?xml version="1.0"?>
<!-- A validation airframe (the demo's model selection flies it; no test does): +20 % mass, and so +20 %
     inertia, 45 ms motor lag, 2 steps of torque delay. Not the test's `heavy`. The expert's own longest
     stretch over the 35 deg/s limit here is 23 steps of the switch's 25 (docs/results.md, "The validation
     conditions and the model selection"). -->
<simulator name="heavier">
  <param name="airframe.mass_kg" value="0.042"/>
  <param name="motor.tau_s" value="0.045"/>
  <param name="link.torque_delay_steps" value="2"/>
</simulator>
