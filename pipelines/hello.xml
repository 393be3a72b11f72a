<?xml version="1.0" encoding="UTF-8"?>
<!-- The smallest pipeline: a talker and a listener in one process, over Fast DDS (shared memory).
     snnpilot run pipelines/hello.xml -->
<pipeline name="hello" vehicle="cf1">
  <dds profiles="../config/dds_default.xml"/>
  <component type="hello_talker" name="talker">
    <param name="rate_hz" value="20"/>
  </component>
  <component type="hello_listener" name="listener">
    <param name="expect" value="10"/>
    <param name="timeout_s" value="10"/>
  </component>
</pipeline>
