<!-- One run of the main job (scripts/main_job.sh): the formation in simulation (launch/sim_formation.launch:
     headless, sonar on for the safety layer, recorded for the runs in a world) and the recorder. The simulator
     starts paused and counts the recorder among the nodes it
     waits for (listeners:=1: it subscribes to every robot's ground_truth, cmd_vel and observer_state and to the
     broadcast), so the bag holds the run from t = 0. The recorder is required and stops itself after `duration` s
     of sim time (rosbag counts ros::Time, i.e. /clock), which ends the launch with the bag closed.
       roslaunch launch/main_job.launch spec:=scenarios/switch3.yaml design:=/tmp/switch3.design.yaml \
                 mode:=decentralized bag:=/tmp/b.bag duration:=160 robot_topics:="/robot1/cmd_vel ..." -->
<launch>
  <arg name="spec" doc="formation spec file"/>
  <arg name="design" doc="design file written by design_formation for this spec"/>
  <arg name="mode" default="decentralized" doc="decentralized | centralized"/>
  <arg name="sync" default="true" doc="sync mode (docs/simulator.md): the same result on any machine, flat out"/>
  <arg name="sync_timeout" default="10.0" doc="[s] wall: sync mode gives up, naming the node it waits for"/>
  <arg name="rate_factor" default="$(eval 0 if sync else 10)" doc="simulator speed (sync mode: an upper bound, 0 none)"/>
  <arg name="pose_source" default="ground_truth"/>
  <arg name="marker_radius" default="0.18" doc="[m] radius of the robots drawn in rviz (the paper's 30 m wide example
       needs larger ones to be seen)"/>
  <arg name="bag" doc="output bag path"/>
  <arg name="duration" doc="[s] of simulated time to record"/>
  <arg name="robot_topics" doc="every robot's ground_truth, cmd_vel and observer_state topics (and its sonar/0..7
       for a run in a world)"/>
  <arg name="start_timeout" default="120" doc="[s] wall for every node to come up before the run fails"/>
  <arg name="safety" default="true" doc="the sonar safety layer (sonar on)"/>
  <arg name="command_model" default="protocol" doc="the simulator's command model (docs/simulator.md): protocol as an
       AmigoBot's driver and firmware execute cmd_vel | ideal exactly (the paper's unconstrained example)"/>
  <arg name="supervisor" default="false" doc="the drop-out supervisor (docs/dropout.md)"/>
  <arg name="link" default="false" doc="a lossy link on the broadcast and every cmd_vel (docs/link_emulator.md)"/>
  <arg name="link_delay" default="0.05"/>
  <arg name="link_jitter" default="0.02"/>
  <arg name="link_loss" default="0.1"/>
  <arg name="link_seed" default="1"/>
  <arg name="link_topics" value="$(eval '/platoon/state_sent' if link else '')" doc="the broadcaster's own output"/>
  <arg name="failures" default="[]" doc="failure_schedule's actions, e.g. [{t: 30, action: fail, robot: robot3}]"/>

  <param name="/use_sim_time" value="true"/>
  <param name="/platoon_broadcaster/robot_radius" value="$(arg marker_radius)"/>
  <include file="$(dirname)/sim_formation.launch">
    <arg name="spec" value="$(arg spec)"/>
    <arg name="design" value="$(arg design)"/>
    <arg name="mode" value="$(arg mode)"/>
    <arg name="pose_source" value="$(arg pose_source)"/>
    <arg name="rate_factor" value="$(arg rate_factor)"/>
    <arg name="sync" value="$(arg sync)"/>
    <arg name="sync_timeout" value="$(arg sync_timeout)"/>
    <arg name="sonar_rate" value="$(eval 10.0 if safety else 0.0)"/>
    <arg name="safety" value="$(arg safety)"/>
    <arg name="command_model" value="$(arg command_model)"/>
    <arg name="supervisor" value="$(arg supervisor)"/>
    <arg name="sync_extra_nodes" value="$(eval '' if failures == '[]' else '/failure_schedule/sync')"/>
    <arg name="link" value="$(arg link)"/>
    <arg name="link_delay" value="$(arg link_delay)"/>
    <arg name="link_jitter" value="$(arg link_jitter)"/>
    <arg name="link_loss" value="$(arg link_loss)"/>
    <arg name="link_seed" value="$(arg link_seed)"/>
    <arg name="rviz" value="false"/>
    <arg name="record" value="false"/>
    <arg name="listeners" value="1" doc="the recorder below"/>
    <arg name="start_timeout" value="$(arg start_timeout)"/>
  </include>

  <!-- What the figures, the summary and the rviz capture need: the broadcast, each robot's ground truth, commands
       and controller state (and sonar readings when on), the rviz markers (trails are cumulative in each marker message), the map, static tf
       and the collision count. Topics are named, not matched by a regex: rosbag subscribes to regex matches only
       once the clock runs, and the simulator waits for this recorder before it lets the clock run. -->
  <node pkg="rosbag" type="record" name="main_job_record" required="true"
        args="--duration=$(arg duration) -O $(arg bag) /platoon/state /platoon/command /platoon/markers /map /tf_static
              /amigobot_sim/collisions /platoon/design $(arg link_topics) $(arg robot_topics)"/>
  <node unless="$(eval failures == '[]')" pkg="formation_supervisor" type="failure_schedule" name="failure_schedule"
        output="screen">
    <rosparam param="actions" subst_value="true">$(arg failures)</rosparam>
  </node>
</launch>
