<?xml version="1.0" encoding="UTF-8"?>
<!--
  Fast DDS 2.9: loopback only, no multicast, no shared memory. Loaded by
  scole::dds::apply_config("loopback") (and FASTRTPS_DEFAULT_PROFILES_FILE for children).
  - One UDPv4 transport whitelisted to 127.0.0.1; builtin transports (UDPv4 on every
    interface, SHM) off.
  - Discovery: unicast metatraffic locator and initial peer 127.0.0.1. Initial peers are
    probed for participant ids 0..maxInitialPeersRange-1 (default 4): 60, like Cyclone's
    MaxAutoParticipantIndex, since both vendors share one port range per domain.
  - Default writer profile: heartbeat period 50 ms and NACK suppression 5 ms.
    - The Fast DDS default period of 3 s delays acknowledgements to a Cyclone reader by 3 s
      and stalls a KEEP_ALL writer; the 5 ms period used before woke every process's
      event thread about once a step for heartbeats and their acknowledgements.
    - The default NACK suppression of 0 arms a timer on the event thread at every write, for
      each matched reader (it turns the sample from "underway" to "unacknowledged"); 5 ms
      serves the writes of 5 ms with one.
    - fig6 over Fast DDS, 3000 steps: 1,863-1,953 steps/s before, 2,218-2,473 after; the bare
      4-ring 190 -> 138 us a lap (docs/performance.md). A lost sample is repaired at the next
      heartbeat: within 55 ms.
  - Default reader profile: acknowledge heartbeats at once. The 5 ms default
    heartbeatResponseDelay throttles a Cyclone writer (its unacknowledged-data window opens
    only as acknowledgements come in): 100 samples of 600 doubles Cyclone -> Fast DDS took
    43 ms with it, 7 ms without (Cyclone -> Cyclone: 4-7 ms).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>scole_udpv4_loopback</transport_id>
        <type>UDPv4</type>
        <interfaceWhiteList>
          <address>127.0.0.1</address>
        </interfaceWhiteList>
        <maxInitialPeersRange>60</maxInitialPeersRange>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="scole_loopback_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>scole_udpv4_loopback</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <defaultUnicastLocatorList>
          <locator>
            <udpv4>
              <address>127.0.0.1</address>
            </udpv4>
          </locator>
        </defaultUnicastLocatorList>
        <builtin>
          <metatrafficUnicastLocatorList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </metatrafficUnicastLocatorList>
          <initialPeersList>
            <locator>
              <udpv4>
                <address>127.0.0.1</address>
              </udpv4>
            </locator>
          </initialPeersList>
        </builtin>
      </rtps>
    </participant>

    <data_writer profile_name="scole_default_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod>
          <sec>0</sec>
          <nanosec>50000000</nanosec>
        </heartbeatPeriod>
        <nackSupressionDuration>
          <sec>0</sec>
          <nanosec>5000000</nanosec>
        </nackSupressionDuration>
      </times>
    </data_writer>

    <data_reader profile_name="scole_default_reader" is_default_profile="true">
      <times>
        <heartbeatResponseDelay>
          <sec>0</sec>
          <nanosec>0</nanosec>
        </heartbeatResponseDelay>
      </times>
    </data_reader>
  </profiles>
</dds>
