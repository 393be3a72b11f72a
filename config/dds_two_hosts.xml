<?xml version="1.0" encoding="UTF-8"?>
<!-- Two hosts (ground station and drone) over UDP unicast: no multicast, the peer listed as an initial
     peer, only the link's interface used, large socket buffers, and a flow controller on the weights
     writer so a blob never starves the 500 Hz topics. Edit the addresses for your link (the defaults match
     the network-namespace test, scripts/netns-link: ground 10.77.0.1, air 10.77.0.2).

     Fast DDS 2.9 (Debian 12) reads flow controllers from XML only in the per-writer form below
     (<throughputController> in a <data_writer>, with <publishMode> ASYNCHRONOUS); the
     <flow_controller_descriptor_list> element of later releases is not parsed by 2.9. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>snnpilot_link</transport_id>
        <type>UDPv4</type>
        <sendBufferSize>4194304</sendBufferSize>
        <receiveBufferSize>4194304</receiveBufferSize>
        <interfaceWhiteList>
          <address>10.77.0.1</address>
          <address>10.77.0.2</address>
        </interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="snnpilot_two_hosts">
      <rtps>
        <name>snnpilot</name>
        <builtin>
          <discovery_config>
            <!-- A peer silent this long is dropped. 20 s rides out a short cut (the test cuts 5 s) with
                 every endpoint still matched, so reliable writers retransmit what the cut held back;
                 after a longer cut the TRANSIENT_LOCAL `record` history (samples) is replayed on
                 rediscovery instead. -->
            <leaseDuration>
              <sec>20</sec>
            </leaseDuration>
            <leaseAnnouncement>
              <sec>1</sec>
            </leaseAnnouncement>
          </discovery_config>
          <metatrafficUnicastLocatorList>
            <locator/>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>10.77.0.1</address>
              </udpv4>
            </locator>
            <locator>
              <udpv4>
                <address>10.77.0.2</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
        <sendSocketBufferSize>4194304</sendSocketBufferSize>
        <listenSocketBufferSize>4194304</listenSocketBufferSize>
        <userTransports>
          <transport_id>snnpilot_link</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <!-- The `weights` QoS profile (framework/qos.hpp) for this link. An XML profile replaces the code's
         defaults entirely, so every policy of the profile is restated: reliable, TRANSIENT_LOCAL, keep
         last 1, asynchronous publishing, at most 128 KB per 5 ms (≈ 26 MB/s; a 0.3 MB blob takes ≈ 12 ms).
         Lower bytesPerPeriod for a slower radio link. -->
    <data_writer profile_name="snnpilot.weights">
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
      <topic>
        <historyQos>
          <kind>KEEP_LAST</kind>
          <depth>1</depth>
        </historyQos>
      </topic>
      <throughputController>
        <bytesPerPeriod>131072</bytesPerPeriod>
        <periodMillisecs>5</periodMillisecs>
      </throughputController>
    </data_writer>
  </profiles>
</dds>
