<?xml version="1.0" encoding="UTF-8"?>
<!-- cotrans: the Cyclone DDS configuration of the ros2 switch of `cotrans run`, `plant` and
     `agent` (docs/transport.md, "ROS 2 out of the box"). Every process of the team uses
     exactly this text; a ROS 2 node sees the team with
       CYCLONEDDS_URI=file://<repo>/config/cyclonedds-ros2.xml
       RMW_IMPLEMENTATION=rmw_cyclonedds_cpp  ROS_DOMAIN_ID=<the team's domain>
     Cyclone's default interface selection (the first multicast-capable interface, else
     loopback), multicast discovery where the interface has it, and unicast discovery of the
     participants on this host (Peer localhost, participant indices 0..60), which needs no
     multicast. Works on a machine with only loopback too. Shared memory (iceoryx) off. -->
<CycloneDDS>
  <Domain Id="any">
    <General>
      <AllowMulticast>default</AllowMulticast>
    </General>
    <Discovery>
      <ParticipantIndex>auto</ParticipantIndex>
      <MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>
      <Peers>
        <Peer Address="localhost"/>
      </Peers>
    </Discovery>
    <SharedMemory>
      <Enable>false</Enable>
    </SharedMemory>
  </Domain>
</CycloneDDS>
