<?xml version="1.0" encoding="UTF-8" ?>
<!-- Fast DDS participant profile of the graph's processes and of scripts/hkros2.py (hk_common.discovery sets it
     through FASTRTPS_DEFAULT_PROFILES_FILE unless the user has set a profile file of their own).
     A new participant announces itself 20 times at 50 ms intervals instead of 5 at 100 ms, and every 100 ms
     afterwards instead of every 3 s: a participant that joins later (a stock `ros2 ... no-daemon` call, which
     spins 0.5 s) learns of the graph's participants only from their periodic announcements (measured: at 3 s it
     took 2.1-2.8 s, at 1 s up to 1.6 s; announcing every 100 ms costs a few hundred small packets a second on
     the loopback). Writers send their heartbeat every 100 ms instead of 3 s: a late joiner then receives the
     transient-local graph information (which nodes exist: ros_discovery_info) at once. -->
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="hk_quick_discovery" is_default_profile="true">
    <rtps>
      <builtin>
        <discovery_config>
          <initialAnnouncements>
            <count>20</count>
            <period><sec>0</sec><nanosec>50000000</nanosec></period>
          </initialAnnouncements>
          <leaseAnnouncement><sec>0</sec><nanosec>100000000</nanosec></leaseAnnouncement>
        </discovery_config>
      </builtin>
    </rtps>
  </participant>
  <data_writer profile_name="hk_quick_heartbeat" is_default_profile="true">
    <times>
      <heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod>
    </times>
  </data_writer>
</profiles>
