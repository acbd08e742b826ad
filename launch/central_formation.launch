<!-- The central machine's part of a formation on real robots (wall clock): the design (made at launch from the spec,
     or a design file), the platoon broadcaster (the exogenous unit) reading the robots' poses from pose_source,
     the formation sequencer, the centralised baseline when mode:=centralized, and an optional bag. Included by
     hw_formation.launch and by the launch file that `rosrun formation_control fleet_launch` writes; the robots'
     parts are robot_formation.launch. Pose sources (docs/fleet_file.md): tf (map -> <robot>/base_link, e.g. the
     drivers' odometry or a localiser), pose_topic (geometry_msgs/PoseStamped per robot, pose_topic_pattern),
     odometry_topic (nav_msgs/Odometry per robot, odometry_topic_pattern). -->
<launch>
  <arg name="spec" doc="formation spec file"/>
  <arg name="scenario" default="$(eval spec.split('/')[-1].rsplit('.', 1)[0])" doc="bag name"/>
  <arg name="design" default="" doc="design file; empty: design_formation designs the spec at launch"/>
  <arg name="mode" default="decentralized" doc="decentralized | centralized (the centralised baseline runs here)"/>
  <arg name="pose_source" default="tf" doc="tf | pose_topic | odometry_topic"/>
  <arg name="pose_topic_pattern" default="{robot}/pose" doc="pose_topic: PoseStamped topic, {robot} = name"/>
  <arg name="odometry_topic_pattern" default="{robot}/odom" doc="odometry_topic: Odometry topic, {robot} = name"/>
  <arg name="rate" default="20.0" doc="broadcast and controller rate [Hz]"/>
  <arg name="timeout" default="0.3" doc="input age at which a robot stops [s]"/>
  <arg name="safety" default="true" doc="whether the robots run the sonar safety layer (the centralised baseline
       then commands safety_demand)"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="/tmp/formation_hw_$(arg scenario).bag"/>
  <arg name="mode_is_valid" value="$(eval ['decentralized', 'centralized'].index(mode))"/>
  <arg name="pose_source_is_valid" value="$(eval ['tf', 'pose_topic', 'odometry_topic'].index(pose_source))"/>

  <param name="/use_sim_time" value="false"/>
  <param if="$(eval design == '')" name="/formation/design_yaml"
         command="rosrun observer_design design_formation $(arg spec) -o -"/>
  <param unless="$(eval design == '')" name="/formation/design_yaml" textfile="$(arg design)"/>
  <rosparam command="load" file="$(arg spec)" ns="/formation/spec"/>

  <node pkg="formation_control" type="platoon_broadcaster" name="platoon_broadcaster" output="screen" required="true">
    <param name="rate" value="$(arg rate)"/>
    <param name="timeout" value="$(arg timeout)"/>
    <param name="pose_source" value="$(arg pose_source)"/>
    <param name="pose_topic_pattern" value="$(arg pose_topic_pattern)"/>
    <param name="odometry_topic_pattern" value="$(arg odometry_topic_pattern)"/>
  </node>
  <node pkg="formation_control" type="formation_sequencer" name="formation_sequencer" output="screen"
        required="true"/>
  <node if="$(eval mode == 'centralized')" pkg="formation_control" type="centralized_controller"
        name="centralized_controller" output="screen" required="true">
    <param name="rate" value="$(arg rate)"/>
    <param name="timeout" value="$(arg timeout)"/>
    <param if="$(arg safety)" name="command_topic" value="safety_demand"/>
    <param if="$(arg safety)" name="applied_topic" value="safety_applied"/>
  </node>
  <node if="$(arg record)" pkg="rosbag" type="record" name="record" output="screen"
        args="-O $(arg bag) -e '/platoon/state|/platoon/command|/rosout|/diagnostics|/[^/]+/(odom|pose|cmd_vel|observer_state|battery|safety_demand|safety_intervention_time)'"/>
</launch>
