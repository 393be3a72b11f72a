<?xml version="1.0"?>
<!-- The bridge_replay component's parameters: paramgen (common/gen) makes ReplayParams and its declaration
     table from this file. -->
<params struct="ReplayParams" namespace="snnpilot::replay" binding="replay_binding"
        doc="What the bridge_replay component is configured with: the log, its pace and the start.">
  <string name="file" member="file" required="true" doc="flight log (CSV, Crazyflie log names)"/>
  <double name="speed" member="speed" default="1.0" unit="x" min="0.0" max="1000.0" doc="1: the log's own rate; 0: as fast as possible"/>
  <int name="wait_for_subscribers" member="wait_for_subscribers" default="0" min="0" max="64" doc="start only when this many readers matched each topic (or after wait_timeout_ms)"/>
  <int name="wait_timeout_ms" member="wait_timeout_ms" type="std::int64_t" default="2000" unit="ms" min="0" max="600000" doc="longest wait for the subscribers"/>
  <int name="start_delay_ms" member="start_delay_ms" type="std::int64_t" default="0" unit="ms" min="0" max="600000" doc="pause after the wait (a writer can see a reader matched before the reader sees it)"/>
  <bool name="shutdown_when_done" member="shutdown_when_done" default="false" doc="end the run (exit code 0) after the last row"/>
</params>
