<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS default participant profile of the NAO stack's nodes when discovery is on
     this machine only (nao_ros_common/discovery.py): UDPv4 bound to 127.0.0.1 and shared
     memory, no other transport, so no socket listens on another interface. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <transport_descriptors>
    <transport_descriptor>
      <transport_id>nao_loopback_udp</transport_id>
      <type>UDPv4</type>
      <interfaceWhiteList>
        <address>127.0.0.1</address>
      </interfaceWhiteList>
    </transport_descriptor>
    <transport_descriptor>
      <transport_id>nao_shm</transport_id>
      <type>SHM</type>
    </transport_descriptor>
  </transport_descriptors>
  <participant profile_name="nao_loopback_only" is_default_profile="true">
    <rtps>
      <userTransports>
        <transport_id>nao_loopback_udp</transport_id>
        <transport_id>nao_shm</transport_id>
      </userTransports>
      <useBuiltinTransports>false</useBuiltinTransports>
    </rtps>
  </participant>
</profiles>
