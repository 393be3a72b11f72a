<?xml version="1.0"?>
<!-- The assurance component's own parameters: paramgen (common/gen) makes AssuranceParams and its
     declaration table from this file. The switch's rule (`fallback.*`) is flight/expert/fallback.xml. -->
<params struct="AssuranceParams" namespace="snnpilot::assurance" binding="assurance_binding"
        doc="What the assurance component is configured with besides the rule (`fallback.*`).">
  <double name="expert_timeout_ms" member="expert_timeout_ms" default="20.0" unit="ms" min="0.1" max="10000.0" doc="an SNN torque waits this long for the shadow expert's torque and sample of its step, then goes out unchecked (counted as unchecked_steps)"/>
</params>
