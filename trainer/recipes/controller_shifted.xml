<?xml version="1.0"?>
<!-- The attitude controller of the paper (REFERENCE.md §2): setpoints, gyro and attitude → 130 recurrent
     LIF (10 integrator neurons with leaks and threshold fixed to 1) → roll/pitch/yaw torque, trained on the
     rate-PID output minus its integral, 6 steps ahead: the paper's time-shifted variant. Keys:
     trainer/README.md; override any with `snnpilot train --set key=value`. -->
<recipe name="controller_shifted">
  <param name="network" value="controller"/>
  <param name="inputs" value="controller.roll, controller.pitch, controller.yawRate, gyro.x, gyro.y, gyro.z,
                              stateEstimate.pitch, stateEstimate.roll"/>
  <!-- Not the paper's 0.03 (setpoints, gyro) and 0.05 (attitude). The PID's torque is about
       1500·(setpoint − attitude) − 250·gyro (attitude kp 6 × rate kp 250): the network needs the
       difference of its setpoint and attitude inputs, and a gyro gain a sixth of that per degree. Here
       the two attitude inputs share one scale, ×0.1, and gyro x/y get ×0.06 (yaw stays ×0.03).
       Measured with session 4's demo data, DAgger set and estimator, the demo's two rounds (shift 6),
       merged and pruned to 150-100-80 by scripts/eval-pair (40 step-test runs: 10 from seed 30001,
       10 from 1, 20 from 40001; mean per-run RMSE of each set, fallback engagements):
         the paper's scales                        2.91 / 2.90 / 2.93 deg, 10
         these, controller seed 1 / seed 2         2.78 / 2.78 / 2.81 deg, 6;  2.87 / 2.90 / 2.88 deg, 5
         attitude ×0.15, gyro ×0.06                2.75 / 2.81 / 2.80 deg, 6
         attitude ×0.15, gyro ×0.03                48 engagements;  gyro ×0.1 or ×0.15: 18
       (PID 2.72 deg on the first set.) -->
  <param name="input_scales" value="0.1, 0.1, 0.03, 0.06, 0.06, 0.03, 0.1, 0.1"/>
  <param name="outputs" value="pid_rate.roll_output, pid_rate.pitch_output, pid_rate.yaw_output"/>
  <param name="output_scales" value="5e-5, 5e-5, 5e-5"/>
  <param name="integral_columns" value="pid_rate.roll_outI, pid_rate.pitch_outI, pid_rate.yaw_outI"/>
  <param name="integral_removal" value="full"/>
  <param name="target_shift" value="6"/>            <!-- paper: ≈6 steps -->
  <param name="integrators" value="10"/>            <!-- paper: 10 integrator neurons -->
  <param name="seq_len" value="1000"/>
  <param name="train_stride" value="250"/>
  <param name="validation_stride" value="1000"/>
  <param name="skip_steps" value="100"/>
  <param name="loss_mse" value="1"/>                <!-- paper: MSE + 0.5·(1 − ρ) -->
  <param name="loss_pearson" value="0.5"/>
  <param name="surrogate_height" value="1"/>
  <param name="surrogate_slope" value="7.746"/>     <!-- public config: k = s² = 60 -->
  <param name="optimizer" value="radam"/>
  <param name="lr" value="4e-3"/>                   <!-- public config -->
  <param name="lr_schedule" value="cosine"/>
  <param name="lr_min" value="2e-4"/>
  <param name="clip_norm" value="1"/>
  <param name="batch" value="32"/>
  <param name="batches_per_epoch" value="10"/>
  <param name="epochs" value="150"/>
  <param name="validate_every" value="2"/>
  <param name="checkpoint_every" value="10"/>
  <param name="threads" value="2"/>
  <param name="seed" value="1"/>
</recipe>
