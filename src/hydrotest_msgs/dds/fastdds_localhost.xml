<?xml version="1.0" encoding="UTF-8"?>
<!--
  hydrotest default transport: this machine only.
  Shared memory for same-host exchange (fast) plus UDPv4 bound to loopback for
  discovery and fallback; the builtin transports (UDP on every interface,
  multicast) are switched off, so no DDS packet leaves the machine.
  Multi-host use is an explicit opt-in: point FASTRTPS_DEFAULT_PROFILES_FILE at
  your own profile and set ROS_AUTOMATIC_DISCOVERY_RANGE=SUBNET before
  sourcing the workspace (see README, "Networking").
-->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>hydrotest_shm</transport_id>
      <type>SHM</type>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>hydrotest_udp_loopback</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="hydrotest_localhost" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>hydrotest_shm</transport_id>
        <transport_id>hydrotest_udp_loopback</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
