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
  <!-- A lossy wireless link (docs/link_emulator.md) emulated on a wired lab: on the broadcast, and with
       command_link on the centralised baseline's commands (its per-robot link nodes are the including file's). -->
  <arg name="link" default="false" doc="a link emulator between the broadcaster and the robots"/>
  <arg name="link_delay" default="0.0" doc="[s] mean one-way delay"/>
  <arg name="link_jitter" default="0.0" doc="[s] standard deviation of the jitter"/>
  <arg name="link_loss" default="0.0" doc="probability that a message is lost"/>
  <arg name="link_reorder" default="0.0"/>
  <arg name="link_reorder_delay" default="0.0" doc="[s]"/>
  <arg name="link_seed" default="1"/>
  <arg name="link_outages" default="[]" doc="[[start, duration], ...] s from the first broadcast"/>
  <arg name="command_link" default="false" doc="centralized: the baseline publishes ROBOT/(safety_demand or cmd_vel)_sent
       for a link node per robot"/>
  <arg name="supervisor" default="false" doc="the drop-out supervisor (docs/dropout.md): a lost robot is designed
       out and the others re-form"/>
  <arg name="loss_timeout" default="1.0" doc="[s] supervisor: pose or heartbeat age at which a robot is lost"/>
  <arg name="rejoin_after" default="2.0" doc="[s] supervisor: a lost robot rejoins after being seen this long"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="/tmp/formation_hw_$(arg scenario).bag"/>
  <arg name="mode_is_valid" value="$(eval ['decentralized', 'centralized'].index(mode))"/>
  <arg name="pose_source_is_valid" value="$(eval ['tf', 'pose_topic', 'odometry_topic'].index(pose_source))"/>

  <param name="/use_sim_time" value="false"/>
  <param if="$(eval design == '')" name="/formation/design_yaml"
         command="rosrun observer_design design_formation $(arg spec) -o -"/>
  <param unless="$(eval design == '')" name="/formation/design_yaml" textfile="$(arg design)"/>
  <rosparam command="load" file="$(arg spec)" ns="/formation/spec"/>

  <!-- The supervisor sees a robot's poses where the broadcaster does; with tf (made from each driver's odometry or a
       localiser) it watches the drivers' odometry topics. -->
  <node if="$(arg supervisor)" pkg="formation_supervisor" type="formation_supervisor" name="formation_supervisor"
        output="screen" required="true">
    <param name="spec_file" value="$(arg spec)"/>
    <param name="loss_timeout" value="$(arg loss_timeout)"/>
    <param name="heartbeat_timeout" value="$(arg loss_timeout)"/>
    <param name="rejoin_after" value="$(arg rejoin_after)"/>
    <param name="pose_source" value="$(eval 'odometry_topic' if pose_source == 'tf' else pose_source)"/>
    <param name="pose_topic_pattern" value="$(arg pose_topic_pattern)"/>
    <param name="odometry_topic_pattern" value="$(eval '{robot}/odom' if pose_source == 'tf' else odometry_topic_pattern)"/>
  </node>
  <node pkg="formation_control" type="platoon_broadcaster" name="platoon_broadcaster" output="screen" required="true">
    <param name="rate" value="$(arg rate)"/>
    <param name="timeout" value="$(arg timeout)"/>
    <param name="pose_source" value="$(arg pose_source)"/>
    <param name="pose_topic_pattern" value="$(arg pose_topic_pattern)"/>
    <param name="odometry_topic_pattern" value="$(arg odometry_topic_pattern)"/>
    <param if="$(arg link)" name="state_topic" value="/platoon/state_sent"/>
  </node>
  <node if="$(arg link)" pkg="formation_control" type="link_emulator" name="link" ns="/platoon" output="screen"
        required="true">
    <remap from="/platoon/in" to="/platoon/state_sent"/>
    <remap from="/platoon/out" to="/platoon/state"/>
    <param name="type" value="formation_control/PlatoonState"/>
    <param name="delay" value="$(arg link_delay)"/>
    <param name="jitter" value="$(arg link_jitter)"/>
    <param name="loss" value="$(arg link_loss)"/>
    <param name="reorder" value="$(arg link_reorder)"/>
    <param name="reorder_delay" value="$(arg link_reorder_delay)"/>
    <param name="seed" value="$(arg link_seed)"/>
    <rosparam param="outages" subst_value="true">$(arg link_outages)</rosparam>
  </node>
  <node pkg="formation_control" type="formation_sequencer" name="formation_sequencer" output="screen"
        required="true"/>
  <node if="$(eval mode == 'centralized')" pkg="formation_control" type="centralized_controller"
        name="centralized_controller" output="screen" required="true">
    <param name="rate" value="$(arg rate)"/>
    <param name="timeout" value="$(arg timeout)"/>
    <param name="command_topic" value="$(eval ('safety_demand' if safety else 'cmd_vel') + ('_sent' if command_link else ''))"/>
    <param if="$(arg safety)" name="applied_topic" value="safety_applied"/>
    <param name="compensate_broadcast_age" value="$(arg link)"/>
    <!-- The feed-forward lead: the link's delay and the robots' command path (one SIP cycle, 0.1 s). -->
    <param name="command_latency" value="$(eval (float(link_delay) if command_link else 0.0) + 0.1)"/>
  </node>
  <node if="$(arg record)" pkg="rosbag" type="record" name="record" output="screen"
        args="-O $(arg bag) -e '/platoon/state|/platoon/command|/rosout|/diagnostics|/[^/]+/(odom|pose|cmd_vel|observer_state|battery|safety_demand|safety_intervention_time)'"/>
</launch>
