<?xml version="1.0"?>
<!-- The runtime-assurance switch's rule (fallback.hpp): paramgen (common/gen) makes FallbackRule and its
     declaration table from this file. -->
<params struct="FallbackRule" namespace="snnpilot::expert" binding="fallback_binding"
        doc="When the expert takes over from the SNN, and when it hands back (fallback.hpp).">
  <double name="fallback.limit_dps" member="limit_dps" type="float" default="35.0" unit="deg/s" min="1.0" max="2000.0" doc="rate error (shadow expert's rate setpoint - gyro) beyond which the expert may take over"/>
  <int name="fallback.engage_steps" member="engage_steps" default="25" unit="steps" min="1" max="5000" doc="consecutive 2 ms steps over the limit before the expert takes over"/>
  <int name="fallback.release_steps" member="release_steps" default="250" unit="steps" min="1" max="50000" doc="consecutive 2 ms steps under the limit before control is handed back"/>
  <bool name="fallback.include_yaw" member="include_yaw" default="false" doc="also watch the yaw-rate error (the SNN is not told the yaw angle)"/>
</params>
