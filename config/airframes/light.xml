<?xml version="1.0"?>
<!-- A lighter, faster airframe for evaluation (`--sim-config config/airframes/light.xml`): -20 % mass, and
     so -20 % inertia (it scales with mass/inertia_ref_mass_kg), 20 ms motor lag; the deck's one step of
     torque delay. -->
<simulator name="light">
  <param name="airframe.mass_kg" value="0.028"/>
  <param name="motor.tau_s" value="0.02"/>
</simulator>
