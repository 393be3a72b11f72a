<?xml version="1.0" encoding="UTF-8"?>
<!-- UDPv4 only (no shared memory), e.g. to test the network path on one host. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>snnpilot_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>1048576</sendBufferSize>
        <receiveBufferSize>1048576</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="snnpilot_udp">
      <rtps>
        <name>snnpilot</name>
        <userTransports>
          <transport_id>snnpilot_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
