<?xml version="1.0" encoding="UTF-8"?>
<!--
  Tether's default Cyclone DDS configuration: works on a bare machine without multicast.
  Loopback only, unicast discovery to localhost. ParticipantIndex auto is required: without it
  Cyclone 0.10 finds no peer over unicast. MaxAutoParticipantIndex bounds the processes (each DDS
  participant takes one index; the link emulator takes two) that can run at once on this host;
  tests and benchmarks run several concurrently. For two hosts, replace the interface and add the
  peer's address. Used by every Tether executable unless CYCLONEDDS_URI is already set.
-->
<CycloneDDS xmlns="https://cdds.io/config">
  <Domain id="any">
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
        <Peer address="localhost"/>
      </Peers>
    </Discovery>
    <Tracing>
      <Verbosity>warning</Verbosity>
      <OutputFile>stderr</OutputFile>
    </Tracing>
  </Domain>
</CycloneDDS>
