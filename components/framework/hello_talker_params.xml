<?xml version="1.0"?>
<!-- The hello_talker component's parameters: paramgen (common/gen) makes TalkerParams and its declaration
     table from this file. hello_listener's are hello_listener_params.xml. -->
<params struct="TalkerParams" namespace="snnpilot::framework" binding="talker_binding"
        doc="What hello_talker is configured with: its rate, how many messages and the topic.">
  <double name="rate_hz" member="rate_hz" default="10.0" unit="Hz" min="0.1" max="10000.0" doc="how often to publish"/>
  <int name="count" member="count" type="std::uint64_t" default="0" min="0" max="1e9" doc="messages to publish, then stop publishing (0: until stopped)"/>
  <string name="topic" member="topic" default="chatter" doc="topic to publish on"/>
</params>
