<?xml version="1.0"?>
<!-- The ground_link component's parameters: paramgen (common/gen) makes GroundLinkParams and its
     declaration table from this file. -->
<params struct="GroundLinkParams" namespace="snnpilot::ground_link" binding="ground_link_binding"
        doc="What the ground_link component is configured with: when a setpoint is held and the ground lost.">
  <enumtype name="OnLoss" values="level|last" doc="The setpoint flown while the ground is lost."/>
  <double name="hold_after_ms" member="hold_after_ms" default="5.0" unit="ms" min="0.1" max="10000.0" doc="while the ground is present, a pose waits this long for the ground's setpoint of its seq, then the last one is held for that step"/>
  <double name="lost_after_ms" member="lost_after_ms" default="250.0" unit="ms" min="1.0" max="60000.0" doc="no ground setpoint for this long while poses keep coming: the ground is lost"/>
  <enum name="on_loss" member="on_loss" type="OnLoss" names="kOnLossNames" default="level" doc="setpoint flown while the ground is lost: level (roll 0, pitch 0, yaw rate 0, last thrust) or last (the last ground setpoint)"/>
</params>
