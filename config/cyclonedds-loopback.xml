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
      <!-- A sample of up to 62000 bytes in one datagram, unfragmented (the defaults, 14720 and
           1344 bytes, cut a 16 KB PlantState into 13 fragments in 2 datagrams, and a 48 KiB
           record batch into 37 in 4). Loopback only: on a network of 1500-byte frames, IP
           would fragment such datagrams instead (cyclonedds-unicast-peers.xml.in keeps the
           defaults). -->
      <MaxMessageSize>65000B</MaxMessageSize>
      <FragmentSize>62000B</FragmentSize>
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
    <!-- Each receive thread takes its messages from buffers of this size (the default is
         128 KiB). With unfragmented samples of 16 KB and 128 KiB, a bare ring of 4 took 270-370 us
         a lap against 190 with the defaults; with 1 MiB, 165-175
         (docs/performance.md, "Cut: Cyclone's datagrams and receive buffers"). -->
    <Sizing>
      <ReceiveBufferChunkSize>1MiB</ReceiveBufferChunkSize>
    </Sizing>
    <Internal>
      <WriterLingerDuration>20 ms</WriterLingerDuration>
    </Internal>
  </Domain>
</CycloneDDS>
