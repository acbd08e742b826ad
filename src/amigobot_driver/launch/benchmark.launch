<launch>
  <!-- Prints cmd_vel-to-wire latency and the driver node's CPU use (the benchmark node owns the emulator). -->
  <arg name="pty" default="/tmp/amigobot_ros_benchmark"/>
  <group ns="robot1">
    <node pkg="amigobot_driver" type="amigobot_driver_node" name="amigobot_driver" output="log">
      <param name="port" value="$(arg pty)"/>
      <param name="reconnect_delay" value="0.2"/>
    </node>
  </group>
  <node pkg="amigobot_driver" type="amigobot_driver_ros_benchmark" name="benchmark" output="screen" required="true">
    <param name="pty" value="$(arg pty)"/>
  </node>
</launch>
