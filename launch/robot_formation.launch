<!-- One real AmigoBot and its own observer controller, meant to run on the robot's own machine
     (machine:=NAME of a <machine> declared by the including file). Included once per robot by hw_formation.launch.
     With safety:=true (the default) the controller and the robot's sonar safety layer run as nodelets in one
     manager (<robot>/manager) next to the driver: the controller's demand goes to the layer (safety_demand), the
     layer drives cmd_vel from the driver's sonar/<k> and answers with what it applied (safety_applied). The driver
     publishes what it sent to the robot (cmd_vel_applied, whole mm/s and deg/s): the observer integrates that. -->
<launch>
  <arg name="robot"/>
  <arg name="port" doc="serial device, or host:port for TCP"/>
  <arg name="initial_pose" default="[0.0, 0.0, 0.0]" doc="[x, y, theta] in map: the static map -> odom transform"/>
  <arg name="publish_map_transform" default="true" doc="false: a localiser publishes map -> odom (initial pose unused)"/>
  <arg name="subtype" default="" doc="force amigo | amigo-sh; empty: what the robot reports"/>
  <arg name="machine" default="" doc="a machine declared by the including file; empty: this machine"/>
  <arg name="controller" default="true" doc="false: the centralised baseline drives this robot"/>
  <arg name="rate" default="20.0"/>
  <arg name="timeout" default="0.3"/>
  <arg name="safety" default="true" doc="the sonar safety layer between the controller and cmd_vel"/>
  <arg name="command_latency" default="0.1" doc="[s] the controller takes a track's feed-forward this far ahead: the
       robot's command path (the firmware acts about one SIP cycle after a command)"/>
  <arg name="carry_remainder" default="true" doc="the driver carries each command's rounding remainder into the
       next (docs/amigobot_protocol.md, Command resolution); false only to show the plateau without it"/>
  <arg name="design_wait" default="120" doc="[s] how long the robot's controller and safety layer wait for the
       central machine's design (/formation/design_yaml) when this robot is started first"/>
  <group ns="$(arg robot)">
    <node machine="$(arg machine)" pkg="amigobot_driver" type="amigobot_driver_node" name="amigobot_driver"
          output="screen" required="true">
      <rosparam command="load" file="$(find amigobot_driver)/config/amigobot_driver.yaml"/>
      <param name="port" value="$(arg port)"/>
      <param name="subtype" value="$(arg subtype)"/>
      <param name="publish_map_transform" value="$(arg publish_map_transform)"/>
      <param name="carry_remainder" value="$(arg carry_remainder)"/>
      <rosparam param="initial_pose" subst_value="true">$(arg initial_pose)</rosparam>
    </node>
    <node if="$(eval controller and not safety)" machine="$(arg machine)" pkg="formation_control" type="observer_controller" name="observer_controller"
          output="screen" required="true">
      <param name="robot" value="$(arg robot)"/>
      <param name="rate" value="$(arg rate)"/>
      <param name="timeout" value="$(arg timeout)"/>
      <param name="design_wait" value="$(arg design_wait)"/>
      <param name="robot_applied_topic" value="cmd_vel_applied"/>
      <param name="command_latency" value="$(arg command_latency)"/>
    </node>
    <group if="$(arg safety)">
      <node machine="$(arg machine)" pkg="nodelet" type="nodelet" name="manager" args="manager" output="screen"
            required="true"/>
      <node machine="$(arg machine)" pkg="nodelet" type="nodelet" name="safety_layer" output="screen" required="true"
            args="load formation_control/SafetyLayer manager --no-bond">
        <param name="robot" value="$(arg robot)"/>
        <param name="design_wait" value="$(arg design_wait)"/>
      </node>
      <node if="$(arg controller)" machine="$(arg machine)" pkg="nodelet" type="nodelet" name="observer_controller"
            output="screen" required="true" args="load formation_control/ObserverController manager --no-bond">
        <param name="robot" value="$(arg robot)"/>
        <param name="rate" value="$(arg rate)"/>
        <param name="timeout" value="$(arg timeout)"/>
        <param name="design_wait" value="$(arg design_wait)"/>
        <param name="command_topic" value="safety_demand"/>
        <param name="applied_topic" value="safety_applied"/>
        <param name="robot_applied_topic" value="cmd_vel_applied"/>
        <param name="command_latency" value="$(arg command_latency)"/>
      </node>
    </group>
  </group>
</launch>
