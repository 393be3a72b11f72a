<?xml version="1.0"?>
<!-- Online fine-tuning of the merged network in flight (the `trainer` component of pipelines/ground.xml):
     the network's own inputs, outputs and scales (snn_runtime spec.hpp, docs/method.md §2), short rounds.
     `epochs` is per round; override any key with the component's `set` parameter ("epochs=5;lr=1e-4"). -->
<recipe name="merged_online">
  <param name="network" value="merged"/>
  <param name="integral_removal" value="full"/>
  <param name="seq_len" value="500"/>
  <param name="train_stride" value="250"/>
  <param name="validation_stride" value="500"/>
  <param name="skip_steps" value="100"/>
  <param name="loss_mse" value="1"/>
  <param name="loss_pearson" value="0.5"/>
  <param name="optimizer" value="radam"/>
  <!-- Fine-tuning a flying network on what it flew: 3e-4, not 1e-3. Measured on a first-round network
       (scripts/first-round-network: step test 7.49 deg on the check seeds 50001-50003, 7.25 on seeds 1-10)
       and the 120,000 samples a lockstep air/ground loop recorded with it. One round of this recipe from
       that network (snnpilot train with init, seeds 1-6), flown on the check seeds: lr 1e-3 7.10-8.10 deg
       (5 of 6 worse than the flying network); 3e-4 5.69-6.38 (6 of 6 better; 5.80-6.30 on seeds 1-10);
       1e-4 5.67-7.50. -->
  <param name="lr" value="3e-4"/>
  <param name="batch" value="8"/>
  <param name="batches_per_epoch" value="5"/>
  <param name="epochs" value="10"/>
  <param name="validate_every" value="1"/>
  <param name="threads" value="1"/>
  <param name="seed" value="1"/>
</recipe>
