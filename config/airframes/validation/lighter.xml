<?xml version="1.0"?>
<!-- A validation airframe (the demo's model selection flies it; no test does): -14 % mass, and so
     -14 % inertia, 22 ms motor lag. Not the test's `light`, so choosing on it does not tune to that. -->
<simulator name="lighter">
  <param name="airframe.mass_kg" value="0.030"/>
  <param name="motor.tau_s" value="0.022"/>
</simulator>
