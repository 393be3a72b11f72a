<?xml version="1.0" encoding="UTF-8"?>
<!-- Bench only (bench/README.md, 10 kHz loss rows): UDPv4 only. The streams keep their QoS
     (sensor best effort, command reliable) but with a 1000-deep history on both ends, so a stall of the
     receiving process up to 100 ms at 10 kHz does not overwrite a sample before it is taken: what is
     left as loss is the transport's. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>bench_udp</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="snnpilot_bench_udp">
      <rtps>
        <name>snnpilot_bench</name>
        <userTransports>
          <transport_id>bench_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <data_writer profile_name="snnpilot.sensor">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1000</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
    </data_writer>
    <data_reader profile_name="snnpilot.sensor">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1000</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>BEST_EFFORT</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
    </data_reader>
    <data_writer profile_name="snnpilot.command">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1000</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
    </data_writer>
    <data_reader profile_name="snnpilot.command">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1000</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>VOLATILE</kind>
        </durability>
      </qos>
    </data_reader>
  </profiles>
</dds>
