<?xml version="1.0"?>
<!-- A validation condition (the demo's model selection flies it; no test does): a constant body torque
     from the start, -5e-4 N*m of roll (rolling left) and 6e-4 N*m of pitch (nose up). Not the test's
     `offset`: other signs and sizes. -->
<simulator name="torque">
  <param name="disturb.torque_roll_nm" value="-5e-4"/>
  <param name="disturb.torque_pitch_nm" value="6e-4"/>
</simulator>
