<?xml version="1.0" encoding="UTF-8"?>
<!-- UDPv4 only (a real link) with a flow controller on the weights writer, so that a weight blob
     (100 KB - 1 MB) goes out in slices and never holds the 500 Hz topics (imu, setpoint, torque) back.
     64 KiB every 4 ms = 16 MiB/s: a 336 KiB merged blob is on the wire in ~21 ms (under 50 ms), and
     no slice is larger than what a 500 Hz period can absorb next to the streams. Fast DDS 2.9 syntax:
     a throughputController on the data_writer profile (checked: libfastrtps 2.9.1 parses it, not the
     newer flow_controller_descriptor_list).
     (To be unified with dds_two_hosts.xml by the lead; the bench's blob rows use it: bench/README.md.) -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>snnpilot_udp_flow</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="snnpilot_flow_udp">
      <rtps>
        <name>snnpilot</name>
        <userTransports>
          <transport_id>snnpilot_udp_flow</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <!-- The whole writer QoS of the `weights` profile (an XML profile replaces the built-in one). -->
    <data_writer profile_name="snnpilot.weights">
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <qos>
        <reliability>
          <kind>RELIABLE</kind>
        </reliability>
        <durability>
          <kind>TRANSIENT_LOCAL</kind>
        </durability>
        <publishMode>
          <kind>ASYNCHRONOUS</kind>
        </publishMode>
      </qos>
      <!-- 2.9's XML knows no flow_controller_descriptor_list (that parser came later): its
           throughputController on the writer makes the same FIFO flow controller for this writer. -->
      <throughputController>
        <bytesPerPeriod>65536</bytesPerPeriod>
        <periodMillisecs>4</periodMillisecs>
      </throughputController>
    </data_writer>
  </profiles>
</dds>
