<!-- Two real AmigoBots by hand: central_formation.launch here, and each robot's driver and observer controller
     (robot_formation.launch) on its own machine (robotN_address; the default runs everything here), poses from tf
     (odometry, as in the paper's experiment). Written for the two-robot specs (line2, the paper's experiment). For
     any N, use a fleet file: rosrun formation_control fleet_launch FLEET.yaml SPEC (docs/deployment.md).
       roslaunch launch/hw_formation.launch scenario:=line2 robot1_port:=/dev/ttyUSB0 robot2_port:=192.168.1.12:8101 -->
<launch>
  <arg name="scenario" default="line2"/>
  <arg name="spec" default="$(dirname)/../scenarios/$(arg scenario).yaml"/>
  <arg name="design" default="" doc="design file; empty: design_formation designs the spec at launch"/>
  <arg name="mode" default="decentralized" doc="decentralized | centralized (the centralised baseline runs here)"/>
  <arg name="pose_source" default="tf" doc="tf | pose_topic | odometry_topic (central_formation.launch)"/>
  <arg name="rate" default="20.0"/>
  <arg name="timeout" default="0.3"/>
  <arg name="robot1" default="robot1"/>
  <arg name="robot2" default="robot2"/>
  <arg name="robot1_port" default="/dev/ttyUSB0"/>
  <arg name="robot2_port" default="/dev/ttyUSB1"/>
  <arg name="robot1_initial_pose" default="[-0.4, -0.5, 1.5708]" doc="must match the spec's initial_poses"/>
  <arg name="robot2_initial_pose" default="[-0.6, 0.6, 0.0]"/>
  <arg name="robot1_address" default="localhost"/>
  <arg name="robot2_address" default="localhost"/>
  <arg name="env_loader" default="/opt/formation_ws/devel/env.sh" doc="env script on the robots' machines"/>
  <arg name="safety" default="true" doc="a sonar safety layer on every robot (docs/architecture.md); false: the
       controllers drive cmd_vel directly"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="/tmp/formation_hw_$(arg scenario).bag"/>

  <machine name="localhost" address="localhost" default="true"/>
  <machine name="$(arg robot1)_host" address="$(arg robot1_address)" env-loader="$(arg env_loader)" default="never"
           unless="$(eval robot1_address == 'localhost')"/>
  <machine name="$(arg robot2)_host" address="$(arg robot2_address)" env-loader="$(arg env_loader)" default="never"
           unless="$(eval robot2_address == 'localhost')"/>

  <include file="$(dirname)/central_formation.launch">
    <arg name="spec" value="$(arg spec)"/>
    <arg name="scenario" value="$(arg scenario)"/>
    <arg name="design" value="$(arg design)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="pose_source" value="$(arg pose_source)"/>
    <arg name="rate" value="$(arg rate)"/>
    <arg name="timeout" value="$(arg timeout)"/>
    <arg name="safety" value="$(arg safety)"/>
    <arg name="record" value="$(arg record)"/>
    <arg name="bag" value="$(arg bag)"/>
  </include>

  <include file="$(dirname)/robot_formation.launch">
    <arg name="robot" value="$(arg robot1)"/>
    <arg name="port" value="$(arg robot1_port)"/>
    <arg name="initial_pose" value="$(arg robot1_initial_pose)"/>
    <arg name="machine" value="$(eval 'localhost' if robot1_address == 'localhost' else robot1 + '_host')"/>
    <arg name="controller" value="$(eval mode == 'decentralized')"/>
    <arg name="rate" value="$(arg rate)"/>
    <arg name="timeout" value="$(arg timeout)"/>
    <arg name="safety" value="$(arg safety)"/>
  </include>
  <include file="$(dirname)/robot_formation.launch">
    <arg name="robot" value="$(arg robot2)"/>
    <arg name="port" value="$(arg robot2_port)"/>
    <arg name="initial_pose" value="$(arg robot2_initial_pose)"/>
    <arg name="machine" value="$(eval 'localhost' if robot2_address == 'localhost' else robot2 + '_host')"/>
    <arg name="controller" value="$(eval mode == 'decentralized')"/>
    <arg name="rate" value="$(arg rate)"/>
    <arg name="timeout" value="$(arg timeout)"/>
    <arg name="safety" value="$(arg safety)"/>
  </include>

</launch>
