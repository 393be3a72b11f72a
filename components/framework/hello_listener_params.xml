<?xml version="1.0"?>
<!-- The hello_listener component's parameters: paramgen (common/gen) makes ListenerParams and its
     declaration table from this file. hello_talker's are hello_talker_params.xml. -->
<params struct="ListenerParams" namespace="snnpilot::framework" binding="listener_binding"
        doc="What hello_listener is configured with: when the run ends, the output and the topic.">
  <int name="expect" member="expect" type="std::uint64_t" default="10" min="0" max="1e9" doc="messages to receive, then end the run (0: never)"/>
  <double name="timeout_s" member="timeout_s" default="0.0" unit="s" min="0.0" max="1e6" doc="end the run with exit code 3 if not done by then (0: never)"/>
  <bool name="quiet" member="quiet" default="false" doc="do not print each message"/>
  <string name="topic" member="topic" default="chatter" doc="topic to listen on"/>
</params>
