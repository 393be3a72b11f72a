<?xml version="1.0" encoding="UTF-8"?>
<!-- One host: Fast DDS's builtin transports, shared memory first and UDPv4 beside it. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <participant profile_name="snnpilot_default">
      <rtps>
        <name>snnpilot</name>
        <useBuiltinTransports>true</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
