<!-- Benchmark: broadcast-to-cmd_vel latency inside one nodelet manager (wall clock). N observer controllers and
     the probe in one manager; the probe prints the figures and shuts down.
       roslaunch formation_control latency.launch design:=/path/to/design.yaml -->
<launch>
  <arg name="design" doc="design file"/>
  <arg name="broadcasts" default="400"/>
  <arg name="manager" default="latency_manager"/>
  <param name="/use_sim_time" value="false"/>
  <param name="/formation/design_yaml" textfile="$(arg design)"/>
  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen" required="true">
    <param name="num_worker_threads" value="2"/>
  </node>
  <node pkg="formation_control" type="spawn_controllers" name="spawn_controllers" output="screen">
    <param name="manager" value="/$(arg manager)"/>
    <param name="timeout" value="1.0"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="latency_probe" output="screen" required="true"
        args="load formation_control/LatencyProbe $(arg manager) --no-bond">
    <param name="broadcasts" value="$(arg broadcasts)"/>
  </node>
</launch>
