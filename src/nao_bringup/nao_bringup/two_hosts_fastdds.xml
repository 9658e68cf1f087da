<?xml version="1.0" encoding="UTF-8"?>
<!-- Fast DDS profile of two_hosts' processes (nao_bringup/two_hosts.py): reliable writers
     announce their history every 50 ms instead of Fast DDS's default 3 s. After a link
     cut, a reliable reader delivers nothing newer until the samples lost in the cut are
     accounted for, which waits for the writer's next heartbeat: with 3 s the estimates
     took up to 2.5 s to cross again (docs/reliability.md, "Two hosts"). -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <data_writer profile_name="nao_two_hosts_writer" is_default_profile="true">
    <times>
      <heartbeatPeriod>
        <sec>0</sec>
        <nanosec>50000000</nanosec>
      </heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
