<!-- One real AmigoBot and its own observer controller, meant to run on the robot's own machine
     (machine:=NAME of a <machine> declared by the including file). Included once per robot by hw_formation.launch. -->
<launch>
  <arg name="robot"/>
  <arg name="port" doc="serial device, or host:port for TCP"/>
  <arg name="initial_pose" doc="[x, y, theta] in map: the static map -> odom transform"/>
  <arg name="machine" default="localhost"/>
  <arg name="controller" default="true" doc="false: the centralised baseline drives this robot"/>
  <arg name="rate" default="20.0"/>
  <arg name="timeout" default="0.3"/>
  <group ns="$(arg robot)">
    <node machine="$(arg machine)" pkg="amigobot_driver" type="amigobot_driver_node" name="amigobot_driver"
          output="screen" required="true">
      <rosparam command="load" file="$(find amigobot_driver)/config/amigobot_driver.yaml"/>
      <param name="port" value="$(arg port)"/>
      <rosparam param="initial_pose" subst_value="true">$(arg initial_pose)</rosparam>
    </node>
    <node if="$(arg controller)" machine="$(arg machine)" pkg="formation_control" type="observer_controller" name="observer_controller"
          output="screen" required="true">
      <param name="robot" value="$(arg robot)"/>
      <param name="rate" value="$(arg rate)"/>
      <param name="timeout" value="$(arg timeout)"/>
    </node>
  </group>
</launch>
