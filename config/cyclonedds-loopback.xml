<?xml version="1.0" encoding="UTF-8"?>
<!--
  Cyclone DDS 0.10: loopback only, no multicast. Every SCOLE process on one host uses it
  (CYCLONEDDS_URI, set by scole::dds::apply_config("loopback")).
  - lo only; unicast discovery to 127.0.0.1 (Cyclone probes the ports of participant
    indices 0..MaxAutoParticipantIndex there).
  - ParticipantIndex auto allows 10 participants per domain and host unless
    MaxAutoParticipantIndex is raised: 60 here (the 14-process ring fits, with room for
    Fast DDS participants, which share the same port range).
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain Id="any">
    <General>
      <Interfaces>
        <NetworkInterface name="lo"/>
      </Interfaces>
      <AllowMulticast>false</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <Peers>
        <Peer address="127.0.0.1"/>
      </Peers>
    </Discovery>
    <!-- A writer deleted with samples not acknowledged (the finish grant to members killed
         after a failure) waits this long for them (default 1 s; 100 ms was most of a failed
         run's teardown). Every acknowledgement that matters came long before (the
         lock-stepped chain), and the orchestrator of a run that ends well waits for the
         finish grant's acknowledgements itself when members joined (Grants::finish). -->
    <Internal>
      <WriterLingerDuration>20 ms</WriterLingerDuration>
    </Internal>
  </Domain>
</CycloneDDS>
