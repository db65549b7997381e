<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS participant profile: UDPv4 on the loopback interface only, no shared memory.
     With ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET (under LOCALHOST rmw_fastrtps adds its own shared
     memory transport); used by benchmarks/bench_dds_transport.py, see docs/design/dds_transport.md. -->
<dds xmlns="http://www.eprosima.com">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>udp_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="udp_loopback_only" is_default_profile="true">
      <rtps>
        <userTransports><transport_id>udp_loopback</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
  </profiles>
</dds>
