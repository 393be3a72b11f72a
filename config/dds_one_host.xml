<?xml version="1.0" encoding="UTF-8"?>
<!-- One host, shared memory only (pipelines/air.xml and pipelines/ground.xml on the same machine, or any
     pipeline split across processes there). Segments of 8 MB so a weight blob (0.3 MB for the paper's
     merged network, more for research networks) fits beside the 500 Hz traffic. For two machines use
     dds_two_hosts.xml. -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>snnpilot_shm</transport_id>
        <type>SHM</type>
        <segment_size>8388608</segment_size>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="snnpilot_one_host">
      <rtps>
        <name>snnpilot</name>
        <userTransports>
          <transport_id>snnpilot_shm</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
