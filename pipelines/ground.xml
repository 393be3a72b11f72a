<?xml version="1.0" encoding="UTF-8"?>
<!-- The ground side of pipelines/air.xml: the commander (its setpoints go to the air's ground_link as
     setpoint_ground), the recorder (every sample the air flew, as CSV) and the online trainer (an
     append-only dataset; it fine-tunes the network the air flies, read from `weights_flying`, and sends a
     round's model up on `weights` only when it beats the flying one on validation loss and on seeded step
     tests in the in-process simulator; the air's SNN hot-swaps it).

       snnpilot run pipelines/ground.xml [--vehicle cf2] [--dds config/dds_two_hosts.xml]
         [--set commander.profile=manual] [--set trainer.dataset_dir=data/online]

     Samples use the `record` QoS (reliable, TRANSIENT_LOCAL, 15000 deep): after a cut link, or a restart of
     the recorder or trainer, the ground catches up on everything the air still holds (30 s at 500 Hz). -->
<pipeline name="ground" vehicle="cf1">
  <dds profiles="../config/dds_one_host.xml"/>
  <component type="commander" name="commander">
    <param name="profile" value="step"/>
    <param name="seed" value="1"/>
    <remap from="setpoint" to="setpoint_ground"/>
  </component>
  <component type="recorder" name="recorder">
    <param name="out" value="data/ground"/>
  </component>
  <component type="trainer" name="trainer">
    <param name="dataset_dir" value="data/online"/>
    <param name="recipe" value="trainer/recipes/merged_online.xml"/>
  </component>
</pipeline>
