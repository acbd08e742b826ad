<!-- One run of the main job (scripts/main_job.sh), in two parts on one master, started in this order:
       part:=record  the recorder, subscribed to every topic the figures need before anything publishes; it is
                     required and stops itself after `duration` s of sim time (rosbag counts ros::Time, i.e.
                     /clock), which ends this part with the bag closed;
       part:=sim     the formation in simulation (launch/sim_formation.launch: headless, no sonar), whose
                     clock starts only now, so that the bag holds the run from its first sim step.
     (The simulator's clock runs from its start, while the other nodes load: a recorder started with it would
     miss the first seconds, at rate_factor 10 up to 10 s of sim time.)
       roslaunch launch/main_job.launch part:=record bag:=/tmp/b.bag duration:=180 robot_topics:="/robot1/cmd_vel ..."
       roslaunch launch/main_job.launch part:=sim spec:=scenarios/switch3.yaml design:=/tmp/switch3.design.yaml \
                 mode:=decentralized -->
<launch>
  <arg name="part" doc="record | sim"/>
  <arg name="part_is_valid" value="$(eval ['record', 'sim'].index(part))"/>
  <arg name="spec" default="" doc="sim: formation spec file"/>
  <arg name="design" default="" doc="sim: design file written by design_formation for this spec"/>
  <arg name="mode" default="decentralized" doc="sim: decentralized | centralized"/>
  <arg name="rate_factor" default="10" doc="sim: simulator speed-up; formation_control's system rostests use 10"/>
  <arg name="pose_source" default="ground_truth"/>
  <arg name="marker_radius" default="0.18" doc="sim: [m] radius of the robots drawn in rviz (the paper's 30 m wide example
       needs larger ones to be seen)"/>
  <arg name="bag" default="" doc="record: output bag path"/>
  <arg name="duration" default="0" doc="record: [s] of simulated time to record"/>
  <arg name="robot_topics" default="" doc="record: every robot's ground_truth, cmd_vel and observer_state topics"/>

  <param name="/use_sim_time" value="true"/>

  <group if="$(eval part == 'sim')">
    <param name="/platoon_broadcaster/robot_radius" value="$(arg marker_radius)"/>
    <include file="$(dirname)/sim_formation.launch">
      <arg name="spec" value="$(arg spec)"/>
      <arg name="design" value="$(arg design)"/>
      <arg name="mode" value="$(arg mode)"/>
      <arg name="pose_source" value="$(arg pose_source)"/>
      <arg name="rate_factor" value="$(arg rate_factor)"/>
      <arg name="sonar_rate" value="0"/>
      <arg name="rviz" value="false"/>
      <arg name="record" value="false"/>
    </include>
  </group>

  <!-- What the figures, the summary and the rviz capture need: the broadcast, each robot's ground truth, commands
       and controller state, the rviz markers (trails are cumulative in each marker message), the map, static tf
       and the collision count. Topics are named, not matched by a regex: rosbag polls the master for regex
       matches only once per wall second. -->
  <node if="$(eval part == 'record')" pkg="rosbag" type="record" name="main_job_record" required="true"
        args="--duration=$(arg duration) -O $(arg bag) /platoon/state /platoon/command /platoon/markers /map /tf_static
              /amigobot_sim/collisions $(arg robot_topics)"/>
</launch>
