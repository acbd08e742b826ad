<launch>
  <!-- An emulated AmigoBot on a pseudo-terminal and the driver connected to it: try the driver without a robot.
       rostopic pub -r 10 /robot1/cmd_vel geometry_msgs/Twist '{linear: {x: 0.2}}' -->
  <arg name="robot" default="robot1"/>
  <arg name="pty" default="/tmp/amigobot_$(arg robot)"/>
  <arg name="subtype" default="amigo-sh"/>
  <node pkg="amigobot_driver" type="amigobot_emulator" name="$(arg robot)_emulator" output="screen"
        args="--pty $(arg pty) --subtype $(arg subtype) --name $(arg robot) --room 3"/>
  <include file="$(dirname)/amigobot_driver.launch">
    <arg name="robot" value="$(arg robot)"/>
    <arg name="port" value="$(arg pty)"/>
  </include>
</launch>
