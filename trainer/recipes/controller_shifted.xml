<?xml version="1.0"?>
<!-- The time-shifted variant of controller.xml (targets 8 steps ahead, as the demo's time-shifted
     variants; the paper's ≈6), with the same hand-set pairs for the PID's integrals (controller.xml
     says why). Keys: `snnpilot train --list-keys`; override any with `snnpilot train --set key=value`. -->
<recipe name="controller_shifted">
  <param name="network" value="controller"/>
  <!-- 200 neurons, as controller.xml (it says why) -->
  <param name="layer_sizes" value="200"/>
  <param name="inputs" value="controller.roll, controller.pitch, controller.yawRate, gyro.x, gyro.y, gyro.z,
                              stateEstimate.pitch, stateEstimate.roll"/>
  <param name="input_scales" value="0.03, 0.03, 0.03, 0.03, 0.03, 0.03, 0.05, 0.05"/>
  <param name="outputs" value="pid_rate.roll_output, pid_rate.pitch_output, pid_rate.yaw_output"/>
  <param name="output_scales" value="5e-5, 5e-5, 5e-5"/>
  <!-- the PID integrals' share of the torque: the rate integral, and the attitude integral through the
       rate loop's P gain (250) -->
  <param name="integral_columns" value="pid_rate.roll_outI+250*pid_attitude.roll_outI,
                                        pid_rate.pitch_outI+250*pid_attitude.pitch_outI, pid_rate.yaw_outI"/>
  <param name="integral_removal" value="initial"/>
  <param name="integral_path" value="separate"/>
  <!-- 2 pairs per integral, the expert's gains (pid_attitude_ki, pid_rate_ki, pid_yaw_rate_ki): the last 20
       neurons -->
  <param name="pid_integral_pairs" value="2"/>
  <!-- the paper: ≈6; with 8 the validation airframes engage the fallback less (docs/results.md,
       "Target shift") -->
  <param name="target_shift" value="8"/>
  <!-- the rate PID's D part (on the measured rate), taken derivative_shift steps ahead instead of
       target_shift: led by 8 steps it is the gyro's vibration 16 ms ahead, which no network can
       predict, so it learns too little of the PID's high-frequency lead (docs/method.md "The target
       shift") -->
  <param name="derivative_columns" value="pid_rate.roll_outD, pid_rate.pitch_outD, pid_rate.yaw_outD"/>
  <param name="derivative_shift" value="5"/>        <!-- the D part 5 steps ahead, not 8 (docs/results.md, "The slow error") -->
  <param name="integrators" value="10"/>            <!-- the paper's 10; the pairs take their place -->
  <param name="seq_len" value="1000"/>
  <param name="train_stride" value="250"/>
  <param name="validation_stride" value="1000"/>
  <param name="skip_steps" value="100"/>
  <param name="loss_mse" value="1"/>                <!-- paper: MSE + 0.5·(1 − ρ) -->
  <param name="loss_pearson" value="0.5"/>
  <!-- the error's slow part (a 300 ms low-pass), weighed 3 times: per step the gyro's vibration in the
       target swamps a torque error held for a second, which a closed loop does not filter out (it shows as
       a wandering hold and a slow answer to a constant torque; docs/results.md, "The slow error") -->
  <param name="loss_lowpass" value="3"/>
  <param name="lowpass_ms" value="300"/>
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
