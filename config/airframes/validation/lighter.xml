<?xml version="1.0"?>
<!-- A validation airframe (the demo's model selection flies it; no test does): -26 % mass, and so
     -26 % inertia, 18 ms motor lag: the lightest and fastest corner of config/randomize.xml, beyond the
     test's `light`, so choosing on it does not tune to that. A network with too little phase margin
     oscillates here through a hold; on a milder airframe (30 g, 22 ms) almost none did, so the count did
     not rank them. -->
<simulator name="lighter">
  <param name="airframe.mass_kg" value="0.026"/>
  <param name="motor.tau_s" value="0.018"/>
</simulator>
