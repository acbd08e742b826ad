<library path="lib/libamigobot_sim_ros">
  <class name="amigobot_sim/Simulator" type="amigobot_sim::SimulatorNodelet" base_class_type="nodelet::Nodelet">
    <description>N simulated AmigoBots (odometry, sonar, ground truth, /clock) behind the amigobot_driver interface.</description>
  </class>
</library>
