<?xml version="1.0"?>
<!-- The expert component's own parameters: paramgen (common/gen) makes ExpertComponentParams and its
     declaration table from this file. The gains (ExpertParams) are declared by flight/expert. -->
<params struct="ExpertComponentParams" namespace="snnpilot::expert" binding="expert_component_binding"
        doc="What the expert component is configured with besides the gains.">
  <enumtype name="ShadowIntegrals" values="running|held" doc="the roll/pitch attitude integrals in shadow: integrating on every step, or held while another controller flies (expert/fallback.hpp)"/>
  <string name="flown_by" member="flown_by" default="expert" doc="recorded as flown_by in samples: `expert`, or the flying model's name when in shadow"/>
  <double name="sample_drain_s" member="sample_drain_s" default="5.0" unit="s" min="0.0" max="600.0" doc="on stop, wait up to this long for the recorder/trainer to acknowledge every sample (a ground station still catching up after a cut link)"/>
  <enum name="shadow_integrals" member="shadow_integrals" type="ShadowIntegrals" names="kShadowIntegralsNames" default="running" doc="`running`: the roll/pitch attitude integrals integrate on every step (the expert flying, or the firmware fork's shadow); `held`: in shadow, they integrate only on steps after one the expert flew, read from `flown` (the assurance's `torque`: flagged expert fallback or source `expert`)"/>
</params>
