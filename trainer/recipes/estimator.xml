<?xml version="1.0"?>
<!-- The attitude estimator of the paper (REFERENCE.md §2): 6 IMU columns → 150 LIF → 150 recurrent LIF →
     pitch, roll. Keys: trainer/README.md (or `snnpilot train --list-keys`); override any with
     `snnpilot train --set key=value`. -->
<recipe name="estimator">
  <param name="network" value="estimator"/>
  <param name="inputs" value="gyro.x, gyro.y, gyro.z, acc.x, acc.y, acc.z"/>
  <param name="input_scales" value="0.01, 0.01, 0.01, 1.0, 1.0, 0.3"/>
  <param name="outputs" value="stateEstimate.pitch, stateEstimate.roll"/>
  <param name="output_scales" value="0.05, 0.05"/>
  <param name="integral_removal" value="none"/>
  <param name="target_shift" value="2"/>            <!-- public config: 2 steps -->
  <param name="seq_len" value="1000"/>              <!-- paper: 2000; 1000 trains twice as many updates per second -->
  <param name="train_stride" value="250"/>
  <param name="validation_stride" value="1000"/>
  <param name="skip_steps" value="100"/>            <!-- public config: first 100 steps not scored -->
  <param name="loss_mse" value="0"/>
  <param name="loss_smooth_l1" value="1"/>          <!-- public config: smooth-L1 -->
  <param name="loss_pearson" value="0"/>
  <param name="surrogate_height" value="1"/>
  <param name="surrogate_slope" value="5.477"/>     <!-- public config: k = s² = 30 -->
  <param name="optimizer" value="radam"/>
  <param name="lr" value="2e-3"/>                   <!-- public config 5e-4 over 400 epochs; faster here, cosine down -->
  <param name="lr_schedule" value="cosine"/>
  <param name="lr_min" value="1e-4"/>
  <param name="clip_norm" value="1"/>
  <param name="batch" value="32"/>
  <param name="batches_per_epoch" value="10"/>
  <param name="epochs" value="400"/>                <!-- the paper's 400; 150 reach ≈1.3° RMSE -->
  <param name="validate_every" value="2"/>
  <param name="checkpoint_every" value="10"/>
  <param name="threads" value="2"/>
  <param name="seed" value="1"/>
</recipe>
