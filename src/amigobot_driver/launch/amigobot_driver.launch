<launch>
  <!-- One AmigoBot: the driver node in the robot's namespace. port: /dev/ttyUSB0, or host:port for a
       simulator (MobileSim/AMRISim listen on 8101, 8102, ...) or a WiBox. -->
  <arg name="robot" default="robot1"/>
  <arg name="port" default="/dev/ttyUSB0"/>
  <arg name="initial_pose" default="[0.0, 0.0, 0.0]"/>
  <arg name="config" default="$(find amigobot_driver)/config/amigobot_driver.yaml"/>
  <group ns="$(arg robot)">
    <node pkg="amigobot_driver" type="amigobot_driver_node" name="amigobot_driver" output="screen" required="false">
      <rosparam command="load" file="$(arg config)"/>
      <param name="port" value="$(arg port)"/>
      <rosparam param="initial_pose" subst_value="true">$(arg initial_pose)</rosparam>
    </node>
  </group>
</launch>
