<?xml version="1.0" encoding="UTF-8"?>
<!-- Two hosts (ground station and drone) over UDP unicast: no multicast, the peer listed as an initial
     peer, only the link's interface used. Edit the addresses for your link (the defaults match the
     network-namespace test: ground 10.77.0.1, air 10.77.0.2). -->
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
        <userTransports>
          <transport_id>snnpilot_link</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
