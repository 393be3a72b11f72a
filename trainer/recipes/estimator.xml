<?xml version="1.0"?>
<!-- The attitude estimator of the paper (docs/method.md §2): 6 IMU columns → 150 LIF → 150 recurrent LIF →
     pitch, roll. Keys: `snnpilot train --list-keys`; override any with
     `snnpilot train --set key=value`. -->
<recipe name="estimator">
  <param name="network" value="estimator"/>
  <param name="inputs" value="gyro.x, gyro.y, gyro.z, acc.x, acc.y, acc.z"/>
  <!-- Gyro ×0.2, not the paper's ×0.01. In a held tilt the filter's estimate rests on a gyro rate of only
       ≈4 deg/s (the acc correction pulls it back; the PID keeps it at the setpoint), 0.04 input units at
       ×0.01: the network under-read held tilts by 3-4 deg and the merged SNN drifted during every hold.
       Measured (`snnpilot steptest --runs 10`, the demo's controller merged with estimators trained
       220 epochs on the demo's data, pruned to 150-100-80; seeds 1 / 2): gyro ×0.01 4.05 deg; ×0.05 3.76 / 3.79;
       ×0.1 3.45 / 3.30; ×0.2 3.01 / 3.22; ×0.4 3.12 (PID 2.72). The validation RMSE moves the other way
       (1.5 deg at ×0.01, 1.8 at ×0.2): it is dominated by fast manoeuvres, not by holds. -->
  <param name="input_scales" value="0.2, 0.2, 0.2, 1.0, 1.0, 0.3"/>
  <param name="outputs" value="stateEstimate.pitch, stateEstimate.roll"/>
  <param name="output_scales" value="0.05, 0.05"/>
  <!-- The complementary filter itself, as 16 integrator-neuron pairs per axis in est.l2 set from its gain
       (docs/method.md §9), and the readout frozen: the network is the filter. Measured on the validation
       seeds (`snnpilot steptest --controller split --estimator E --model C --runs 10 --seed 50001`, C the
       default demo's final controller): a learned estimator (this recipe without the three lines below,
       220 epochs) 2.96 deg, 3 fallback engagements, plateau up to 2.86 deg in the holds; the filter pairs
       alone 3.01, 0 engagements, plateau 0.68 (the controller's own: 0.66 on the expert's filter); the
       pairs with the other neurons' readout trained (100 epochs, freeze empty) 3.11, 0, 1.15. What the other
       neurons could add, the filter's yaw-rate coupling in turning flight, costs held-tilt accuracy. -->
  <!-- The pairs are the whole estimator: est.l2 holds just them (4 × 16), est.l1 the one neuron a layer
       needs (its spikes reach nothing). The paper's 150-150 with the same pairs flies the same and spikes
       and adds for nothing (their readout stays zero). -->
  <param name="layer_sizes" value="1, 64"/>
  <param name="filter_pairs" value="16"/>
  <param name="filter_range_deg" value="30"/>
  <param name="freeze" value="readout.w"/>
  <param name="integral_removal" value="none"/>
  <param name="target_shift" value="2"/>            <!-- public config: 2 steps -->
  <!-- The complementary filter's roll/pitch is, in flight, a leaky integral of the gyro (τ = 2.5 s:
       k = twoKp/2 = 0.4 /s; a quadrotor's accelerometer sees thrust, not gravity direction). A sequence that starts
       mid-flight from a zero state cannot know the attitude it starts at, so the first 2000 steps (4 s ≈ 1.6τ)
       are run but not scored, and the synaptic currents start with time constants up to 3 s. Measured (60
       epochs, validation roll RMSE): on 10 simulated minutes 4.8° with the default leaks (≈16 ms) and
       seq 1000 / skip 100, 3.8° with these leaks, 3.1° with seq 3000 / skip 1000; on 30 minutes with
       seq 4000 / skip 2000, 2.1°. -->
  <param name="synapse_tau_ms" value="4, 3000"/>
  <param name="seq_len" value="4000"/>              <!-- paper: 2000 -->
  <param name="train_stride" value="500"/>
  <param name="validation_stride" value="4000"/>
  <param name="skip_steps" value="2000"/>           <!-- public config: 100 -->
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
  <param name="batch" value="8"/>
  <param name="batches_per_epoch" value="10"/>
  <!-- 1: with the pairs and the readout fixed nothing that reaches the output learns (the paper's 400 train a
       learned estimator: filter_pairs=0, freeze empty, layer_sizes 150,150). -->
  <param name="epochs" value="1"/>
  <param name="validate_every" value="2"/>
  <param name="checkpoint_every" value="10"/>
  <param name="threads" value="2"/>
  <param name="seed" value="1"/>
</recipe>
