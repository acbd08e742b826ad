<library path="lib/libamigobot_driver_ros">
  <class name="amigobot_driver/Driver" type="amigobot_driver::DriverNodelet" base_class_type="nodelet::Nodelet">
    <description>AmigoBot driver (ARIA protocol over serial or TCP): cmd_vel in; odom, tf, sonar, battery,
      motor_state, diagnostics out. Same class as amigobot_driver_node.</description>
  </class>
</library>
