<class_libraries>
<library path="lib/libformation_control_ros">
  <class name="formation_control/PlatoonBroadcaster" type="formation_control::PlatoonBroadcasterNodelet"
         base_class_type="nodelet::Nodelet">
    <description>The exogenous unit: robot poses to the platoon functions on /platoon/state.</description>
  </class>
  <class name="formation_control/ObserverController" type="formation_control::ObserverControllerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>One robot's decentralised functional-observer controller: odom + /platoon/state to cmd_vel.</description>
  </class>
  <class name="formation_control/CentralizedController" type="formation_control::CentralizedControllerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>The centralised baseline u = F S for every robot.</description>
  </class>
  <class name="formation_control/FormationSequencer" type="formation_control::FormationSequencerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Runs the scenario's schedule of shapes and headings; a service switches by hand.</description>
  </class>
  <class name="formation_control/SafetyLayer" type="formation_control::SafetyLayerNodelet"
         base_class_type="nodelet::Nodelet">
    <description>One robot's sonar safety layer: the controller's demand and the robot's sonar to cmd_vel.</description>
  </class>
  <class name="formation_control/LinkEmulator" type="formation_control::LinkEmulatorNodelet"
         base_class_type="nodelet::Nodelet">
    <description>A lossy wireless link: in (any type) to out with delay, jitter, loss, reordering and outages.</description>
  </class>
</library>
<library path="lib/libformation_control_bench">
  <class name="formation_control/LatencyProbe" type="formation_control::LatencyProbeNodelet"
         base_class_type="nodelet::Nodelet">
    <description>Benchmark: plays the broadcaster and odometry, prints broadcast-to-cmd_vel latency.</description>
  </class>
</library>
</class_libraries>
