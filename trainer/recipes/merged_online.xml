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
  <param name="lr" value="1e-3"/>
  <param name="batch" value="8"/>
  <param name="batches_per_epoch" value="5"/>
  <param name="epochs" value="10"/>
  <param name="validate_every" value="1"/>
  <param name="threads" value="1"/>
  <param name="seed" value="1"/>
</recipe>
