<?xml version="1.0"?>
<!-- A heavier, slower airframe for evaluation (`--sim-config config/airframes/heavy.xml`): +30 % mass, and
     so +30 % inertia (it scales with mass/inertia_ref_mass_kg), 40 ms motor lag, one more control step
     of torque delay. (With 50 ms or more on top of the rest, the expert's own 10 deg steps hold a rate
     error over 35 deg/s for 25 steps and more: the runtime-assurance rule would engage.) -->
<simulator name="heavy">
  <param name="airframe.mass_kg" value="0.0455"/>
  <param name="motor.tau_s" value="0.04"/>
  <param name="link.torque_delay_steps" value="2"/>
</simulator>
