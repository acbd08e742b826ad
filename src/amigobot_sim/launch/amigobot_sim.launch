<!-- N simulated AmigoBots from a formation spec. Owns /clock, so it sets /use_sim_time for everyone.
     Example: roslaunch amigobot_sim amigobot_sim.launch scenario:=$(find amigobot_sim)/../../scenarios/wedge3.yaml rate_factor:=10 -->
<launch>
  <arg name="scenario" doc="path of a formation spec (robots, limits, scenario.initial_poses, scenario.world)"/>
  <arg name="rate_factor" default="1.0" doc="1 = real time, 10 = ten times faster, 0 = as fast as possible"/>
  <arg name="world" default="" doc="world file (map_server YAML or walls/boxes YAML) overriding the spec's
       scenario.world; empty = the spec's world, or no obstacles when it names none"/>
  <arg name="lockstep" default="false" doc="advance only through the ~step service"/>
  <arg name="odometry_noise" default="true"/>
  <arg name="seed" default="1"/>
  <arg name="sonar_rate" default="10.0" doc="firings per second of each transducer; 0 disables sonar"/>
  <arg name="command_model" default="ideal" doc="protocol: cmd_vel executed as a driver and the firmware would
       (whole mm/s and deg/s with remainder carrying, one SIP cycle late, firmware accelerations); ideal: exactly"/>
  <arg name="command_carry" default="true" doc="with command_model protocol: the driver's remainder carrying"/>
  <arg name="firmware_latency" default="0.1" doc="[s] with command_model protocol: command to firmware action"/>
  <arg name="as_nodelet" default="false"/>
  <arg name="manager" default="amigobot_sim_manager"/>

  <param name="/use_sim_time" value="true"/>

  <group unless="$(arg as_nodelet)">
    <node pkg="amigobot_sim" type="amigobot_sim_node" name="amigobot_sim" output="screen" required="true">
      <param name="scenario" value="$(arg scenario)"/>
      <param name="rate_factor" value="$(arg rate_factor)"/>
      <param name="world" value="$(arg world)"/>
      <param name="lockstep" value="$(arg lockstep)"/>
      <param name="odometry_noise" value="$(arg odometry_noise)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="sonar_rate" value="$(arg sonar_rate)"/>
      <param name="command_model" value="$(arg command_model)"/>
      <param name="command_carry" value="$(arg command_carry)"/>
      <param name="firmware_latency" value="$(arg firmware_latency)"/>
    </node>
  </group>
  <group if="$(arg as_nodelet)">
    <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen"/>
    <node pkg="nodelet" type="nodelet" name="amigobot_sim" args="load amigobot_sim/Simulator $(arg manager)"
          output="screen">
      <param name="scenario" value="$(arg scenario)"/>
      <param name="rate_factor" value="$(arg rate_factor)"/>
      <param name="world" value="$(arg world)"/>
      <param name="lockstep" value="$(arg lockstep)"/>
      <param name="odometry_noise" value="$(arg odometry_noise)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="sonar_rate" value="$(arg sonar_rate)"/>
      <param name="command_model" value="$(arg command_model)"/>
      <param name="command_carry" value="$(arg command_carry)"/>
      <param name="firmware_latency" value="$(arg firmware_latency)"/>
    </node>
  </group>
</launch>
