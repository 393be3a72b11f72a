<?xml version="1.0"?>
<!-- The nominal airframe with a constant body torque from the start (`--sim-config
     config/airframes/offset.xml`): 7e-4 N*m of roll (a 2 mm lateral CoM offset at hover thrust 0.343 N,
     rolling right) and -4e-4 N*m of pitch (nose down). -->
<simulator name="offset">
  <param name="disturb.torque_roll_nm" value="7e-4"/>
  <param name="disturb.torque_pitch_nm" value="-4e-4"/>
</simulator>
