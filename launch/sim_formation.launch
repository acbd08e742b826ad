<!-- A formation in simulation: designs the spec (or takes a design file), starts amigobot_sim with the spec's
     robots, initial poses, limits and world (scenario.world; world:= overrides it), the platoon broadcaster, one
     observer controller per robot (or the centralised baseline), one sonar safety layer per robot (safety:=true,
     the default), the formation sequencer, optionally a lossy wireless link on the broadcast and on every cmd_vel
     (link:=true, docs/link_emulator.md), and optionally rviz and a bag. Everything on sim time.
       roslaunch launch/sim_formation.launch scenario:=switch3 link:=true link_delay:=0.05 link_jitter:=0.02 link_loss:=0.1
       roslaunch launch/sim_formation.launch scenario:=wedge3 mode:=decentralized rviz:=true
       roslaunch launch/sim_formation.launch spec:=/path/to/spec.yaml design:=/path/to/design.yaml -->
<launch>
  <arg name="scenario" default="wedge3" doc="spec name in scenarios/ (or set spec:=PATH)"/>
  <arg name="spec" default="$(dirname)/../scenarios/$(arg scenario).yaml" doc="formation spec file"/>
  <arg name="design" default="" doc="design file; empty: design_formation designs the spec at launch"/>
  <arg name="mode" default="decentralized" doc="decentralized (observer controllers) | centralized (u = F S)"/>
  <arg name="pose_source" default="ground_truth" doc="ground_truth (external tracker) | tf (odometry)"/>
  <arg name="rviz" default="false"/>
  <arg name="record" default="false"/>
  <arg name="bag" default="/tmp/formation_$(arg scenario)_$(arg mode).bag" doc="bag path when record:=true"/>
  <arg name="sync" default="true" doc="sync mode (docs/simulator.md): the simulator steps one control period only
       when every node of the loop has answered the last, so a run is the same on any machine, as fast as it can
       go; false: the simulator runs on the wall clock x rate_factor and the nodes answer when they run"/>
  <arg name="rate_factor" default="$(eval 0.0 if sync and not rviz else 1.0)" doc="simulator speed: 1 real time,
       k times, 0 flat out (sync mode: an upper bound; default flat out, real time with rviz)"/>
  <arg name="sync_timeout" default="10.0" doc="[s] wall: sync mode gives up (naming the node it waits for) when a
       period's answers do not come within this"/>
  <arg name="sync_extra_nodes" default="" doc="sync mode: answer topics of further nodes in the loop, separated by
       spaces (a test's node that fails robots at given times)"/>
  <arg name="sync_relay" default="" doc="sync mode with broadcast_topic: the answer topic of the node that relays
       the broadcast to /platoon/state (the controllers wait for it instead of the broadcaster)"/>
  <arg name="odometry_noise" default="false"/>
  <arg name="command_model" default="protocol" doc="protocol: the simulator executes cmd_vel as an AmigoBot's driver
       and firmware would (docs/simulator.md, Command model: whole mm/s and deg/s with the driver's remainder
       carrying, one SIP cycle late, the firmware's accelerations), and the observers integrate what was sent
       (ROBOT/cmd_vel_applied); ideal: cmd_vel executed exactly, for comparison"/>
  <arg name="firmware_latency" default="0.1" doc="[s] with command_model protocol: from a command to the firmware
       acting on it (one AmigoBot SIP cycle)"/>
  <arg name="command_carry" default="true" doc="with command_model protocol: the driver's remainder carrying; false
       rounds each command alone (a stand-in for a driver without it: the rounding plateau)"/>
  <arg name="sonar_rate" default="10.0" doc="sonar firings per second per transducer; 0 disables sonar (not with
       safety:=true: the safety layer then holds every robot, its sonar being stale)"/>
  <arg name="safety" default="true" doc="a sonar safety layer between each robot's controller and its cmd_vel
       (docs/architecture.md, Sonar safety layer); false: the controllers drive cmd_vel directly"/>
  <arg name="world" default="" doc="world file overriding the spec's scenario.world; empty: the spec's world (none:
       an empty plane)"/>
  <arg name="seed" default="1"/>
  <arg name="rate" default="20.0" doc="broadcast and controller rate [Hz]"/>
  <arg name="timeout" default="0.3" doc="input age at which a robot stops [s]"/>
  <arg name="run_schedule" default="true" doc="false: only the service switches shape/heading"/>
  <arg name="spawn_controllers" default="true" doc="false: start the observer controllers yourself"/>
  <arg name="manager" default="formation_manager"/>
  <arg name="manager_threads" default="2" doc="worker threads of the nodelet manager"/>
  <arg name="broadcast_topic" default="/platoon/state" doc="where the broadcaster publishes (tests relay it)"/>
  <arg name="start_paused" default="true" doc="hold the clock at 0 until every node below listens"/>
  <arg name="start_timeout" default="0" doc="[s] wall to wait for them before giving up (the launch ends); 0: forever"/>
  <arg name="listeners" default="0" doc="other nodes to wait for that subscribe to every robot's ground_truth, cmd_vel,
       observer_state and to the broadcast (a test's checker, a recorder; with link:=true to /platoon/state_sent too)"/>
  <!-- A wireless link (docs/link_emulator.md): a link_emulator between the broadcaster (which then publishes
       /platoon/state_sent) and broadcast_topic, and, with link_cmd_vel, one per robot between its last layer (which
       then publishes <robot>/cmd_vel_sent) and <robot>/cmd_vel. -->
  <arg name="link" default="false" doc="put link emulators on the broadcast and (link_cmd_vel) on every cmd_vel"/>
  <arg name="link_cmd_vel" default="$(arg link)" doc="with link: also on every robot's cmd_vel"/>
  <arg name="link_delay" default="0.0" doc="[s] mean one-way delay of every link"/>
  <arg name="link_jitter" default="0.0" doc="[s] standard deviation of the normal jitter (truncated at 0 delay)"/>
  <arg name="link_loss" default="0.0" doc="probability that a message is lost"/>
  <arg name="link_reorder" default="0.0" doc="probability that a message is held back link_reorder_delay"/>
  <arg name="link_reorder_delay" default="0.0" doc="[s]"/>
  <arg name="link_seed" default="1" doc="the broadcast link's seed; robot i's cmd_vel link (i from 0) uses seed + 1 + i"/>
  <arg name="link_outages" default="[]" doc="the broadcast link's outages, [[start, duration], ...] in seconds
       after its first message"/>
  <arg name="link_cmd_vel_outages" default="[]" doc="every cmd_vel link's outages, as link_outages"/>
  <arg name="command_latency" default="$(eval (link_delay if link and link_cmd_vel else 0.0) + (firmware_latency if command_model == 'protocol' else 0.0))"
       doc="[s] the controllers take the track's feed-forward this far ahead: a cmd_vel link's mean delay and the
       firmware's (command_model protocol)"/>
  <arg name="link_on_broadcast" value="$(arg link)"/>
  <arg name="link_on_cmd_vel" value="$(eval link and link_cmd_vel)"/>
  <!-- The drop-out supervisor (docs/dropout.md): a robot lost (pose stale, controller silent, driver disconnected,
       or removed by hand) is designed out and the others re-form; it rejoins when it is back. -->
  <arg name="supervisor" default="false" doc="run formation_supervisor (online redesign when a robot is lost)"/>
  <arg name="loss_timeout" default="1.0" doc="[s] supervisor: pose or heartbeat age at which a robot is lost"/>
  <arg name="rejoin_after" default="2.0" doc="[s] supervisor: a lost robot rejoins after being seen this long"/>
  <arg name="on_loss" default="" doc="supervisor: keep_slots | close_ranks; empty: the spec's scenario.supervisor.on_loss
       (default keep_slots)"/>
  <!-- Fails at parse time with "... is not in list" for any other mode. -->
  <arg name="mode_is_valid" value="$(eval ['decentralized', 'centralized'].index(mode))"/>

  <param name="/use_sim_time" value="true"/>
  <param name="/formation/sync" value="$(arg sync)"/>
  <param if="$(eval design == '')" name="/formation/design_yaml"
         command="rosrun observer_design design_formation $(arg spec) -o -"/>
  <param unless="$(eval design == '')" name="/formation/design_yaml" textfile="$(arg design)"/>
  <!-- The robots launched (checked against the design by every component). -->
  <rosparam command="load" file="$(arg spec)" ns="/formation/spec"/>

  <!-- Start paused: the simulator holds /clock at 0 until these subscriptions are connected, so that every run
       starts at t = 0 with every node listening. Who subscribes (src/formation_control/src/ros): the broadcaster
       to each robot's ground_truth (pose_source ground_truth) or /tf (pose_source tf) and observer_state; each
       observer controller to its odom and to the broadcast, which it subscribes to last, and it publishes cmd_vel
       (subscribed by the simulator) and observer_state; the centralized controller only to the broadcast.
       Counting the broadcast's subscribers at its publisher also means the broadcaster is up. A publisher sees one
       connection per subscribing process (roscpp merges the subscriptions of one process), so the controllers,
       all in the nodelet manager, count once on the broadcast; each one's own odom tells that it is there.
       With safety:=true each robot's safety layer (same manager) publishes cmd_vel (the simulator and the
       listeners subscribe to it, as to the controller's without the layer) and safety_applied (its controller
       subscribes), and subscribes to its sonar (counted: `sonar` is every sonar/<k>; a CI run once started with
       one robot's sonar not yet connected, and its layer held it for 9 s) and to safety_demand. The
       supervisor (supervisor:=true) subscribes to every robot's ground_truth and observer_state: counted too, so that
       it hears every robot from t = 0 (a robot it never hears of is lost after loss_timeout). -->
  <arg name="decentralized" value="$(eval mode == 'decentralized')"/>
  <arg name="relayed" value="$(eval broadcast_topic != '/platoon/state')"/>
  <arg name="wait_ground_truth" value="$(eval int(pose_source == 'ground_truth') + int(listeners) + int(supervisor))"/>
  <arg name="wait_odom" value="$(eval int(mode == 'decentralized'))"/>
  <arg name="wait_cmd_vel_applied" value="$(eval int(mode == 'decentralized' and spawn_controllers and not link_on_cmd_vel))"/>
  <arg name="wait_cmd_vel" value="$(eval 1 + int(listeners))"/>
  <arg name="wait_observer_state" value="$(eval 1 + int(listeners) + int(supervisor))"/>
  <arg name="wait_state_per_robot" value="0"/>
  <arg name="wait_state_fixed" value="$(eval 1 + (0 if broadcast_topic != '/platoon/state' else int(listeners)))"/>
  <arg name="wait_relayed" value="$(eval int(listeners) if broadcast_topic != '/platoon/state' else 0)"/>
  <arg name="wait_tf" value="$(eval int(pose_source == 'tf'))"/>
  <arg name="wait_safety" value="$(eval int(safety))"/>
  <!-- With the broadcast link the broadcaster publishes /platoon/state_sent (the link listens) and the link node
       publishes broadcast_topic (advertised at its start, so it is counted as the broadcaster is without a link).
       The cmd_vel links advertise <robot>/cmd_vel at their start and are in the controllers' manager. -->
  <arg name="wait_link" value="$(eval int(link_on_broadcast) * (1 + int(listeners)))"/>
  <rosparam if="$(arg start_paused)" ns="/amigobot_sim" subst_value="true">
    start_paused: true
    start_timeout: $(arg start_timeout)
    wait_for_robot_subscribers:
      ground_truth: $(arg wait_ground_truth)
      odom: $(arg wait_odom)
      cmd_vel_applied: $(arg wait_cmd_vel_applied)
      cmd_vel: $(arg wait_cmd_vel)
      observer_state: $(arg wait_observer_state)
      safety_demand: $(arg wait_safety)
      safety_applied: $(arg wait_safety)
      sonar: $(arg wait_safety)
  </rosparam>
  <rosparam if="$(eval start_paused and not relayed)" ns="/amigobot_sim" subst_value="true">
    wait_for_subscribers:
      - {topic: /platoon/state, per_robot: $(arg wait_state_per_robot), fixed: $(arg wait_state_fixed)}
      - {topic: /platoon/state_sent, fixed: $(arg wait_link)}
      - {topic: /tf, fixed: $(arg wait_tf)}
  </rosparam>
  <!-- A test relays the broadcast (broadcast_topic -> /platoon/state): its listeners take the broadcaster's topic. -->
  <rosparam if="$(eval start_paused and relayed)" ns="/amigobot_sim" subst_value="true">
    wait_for_subscribers:
      - {topic: /platoon/state, per_robot: $(arg wait_state_per_robot), fixed: $(arg wait_state_fixed)}
      - {topic: $(arg broadcast_topic), fixed: $(arg wait_relayed)}
      - {topic: /platoon/state_sent, fixed: $(arg wait_link)}
      - {topic: /tf, fixed: $(arg wait_tf)}
  </rosparam>
  <!-- Sync mode: who answers every period (docs/simulator.md, Sync mode). -->
  <arg name="sync_controller_nodes" value="$(eval '&quot;/{robot}/observer_controller/sync&quot;' if decentralized else '&quot;/centralized_controller/sync&quot;')"/>
  <arg name="sync_layer_nodes" value="$(eval (', &quot;/{robot}/safety_layer/sync&quot;' if safety else '') + (', &quot;/platoon/link/sync&quot;' if link_on_broadcast else '') + (', &quot;/{robot}/cmd_vel_link/sync&quot;' if link_on_cmd_vel else '') + (', &quot;/formation_supervisor/sync&quot;' if supervisor else '') + ''.join(', &quot;%s&quot;' % n for n in sync_extra_nodes.split()))"/>
  <arg name="sync_supervisor" value="$(eval '/formation_supervisor/sync' if supervisor else '')"/>
  <arg name="sync_broadcaster" value="$(eval sync_relay if sync_relay else ('/platoon/link/sync' if link_on_broadcast else '/platoon_broadcaster/sync'))"/>
  <arg name="sync_period" value="$(eval 1.0 / float(rate))"/>
  <rosparam if="$(arg sync)" ns="/amigobot_sim" subst_value="true">
    sync: true
    sync_period: $(arg sync_period)
    sync_timeout: $(arg sync_timeout)
    sync_nodes: ["/platoon_broadcaster/sync", "/formation_sequencer/sync", $(arg sync_controller_nodes)$(arg sync_layer_nodes)]
  </rosparam>
  <!-- Sync mode: the simulator is a nodelet in the controllers' manager, so that the loop's messages pass as
       pointers (no serialisation, no TCP); on the wall clock it is a node of its own, as before. -->
  <node if="$(arg sync)" pkg="nodelet" type="nodelet" name="amigobot_sim" output="screen" required="true"
        args="load amigobot_sim/Simulator $(arg manager) --no-bond">
    <param name="scenario" value="$(arg spec)"/>
    <param name="rate_factor" value="$(arg rate_factor)"/>
    <param name="world" value="$(arg world)"/>
    <param name="odometry_noise" value="$(arg odometry_noise)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="sonar_rate" value="$(arg sonar_rate)"/>
    <param name="command_model" value="$(arg command_model)"/>
    <param name="command_carry" value="$(arg command_carry)"/>
    <param name="firmware_latency" value="$(arg firmware_latency)"/>
  </node>
  <group unless="$(arg sync)">
    <include file="$(find amigobot_sim)/launch/amigobot_sim.launch">
      <arg name="scenario" value="$(arg spec)"/>
      <arg name="rate_factor" value="$(arg rate_factor)"/>
      <arg name="odometry_noise" value="$(arg odometry_noise)"/>
      <arg name="sonar_rate" value="$(arg sonar_rate)"/>
      <arg name="seed" value="$(arg seed)"/>
      <arg name="world" value="$(arg world)"/>
      <arg name="command_model" value="$(arg command_model)"/>
      <arg name="command_carry" value="$(arg command_carry)"/>
      <arg name="firmware_latency" value="$(arg firmware_latency)"/>
    </include>
  </group>

  <node pkg="nodelet" type="nodelet" name="$(arg manager)" args="manager" output="screen" required="true">
    <param name="num_worker_threads" value="$(arg manager_threads)"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="platoon_broadcaster" output="screen" required="true"
        args="load formation_control/PlatoonBroadcaster $(arg manager) --no-bond">
    <param name="rate" value="$(arg rate)"/>
    <param name="timeout" value="$(arg timeout)"/>
    <param name="pose_source" value="$(arg pose_source)"/>
    <param name="state_topic" value="$(eval '/platoon/state_sent' if link_on_broadcast else broadcast_topic)"/>
    <param unless="$(arg decentralized)" name="sync_controllers" value="/centralized_controller/sync"/>
    <param name="sync_supervisor" value="$(arg sync_supervisor)"/>
  </node>
  <!-- The broadcast's link: its own process, as a radio between the central machine and the robots. -->
  <node if="$(arg link_on_broadcast)" pkg="formation_control" type="link_emulator" name="link" ns="/platoon"
        output="screen" required="true">
    <remap from="/platoon/in" to="/platoon/state_sent"/>
    <remap from="/platoon/out" to="$(arg broadcast_topic)"/>
    <param name="type" value="formation_control/PlatoonState"/>
    <param name="delay" value="$(arg link_delay)"/>
    <param name="jitter" value="$(arg link_jitter)"/>
    <param name="loss" value="$(arg link_loss)"/>
    <param name="reorder" value="$(arg link_reorder)"/>
    <param name="reorder_delay" value="$(arg link_reorder_delay)"/>
    <param name="seed" value="$(arg link_seed)"/>
    <rosparam param="outages" subst_value="true">$(arg link_outages)</rosparam>
    <param name="sync_upstream" value="/platoon_broadcaster/sync"/>
  </node>
  <node pkg="nodelet" type="nodelet" name="formation_sequencer" output="screen" required="true"
        args="load formation_control/FormationSequencer $(arg manager) --no-bond">
    <param name="run_schedule" value="$(arg run_schedule)"/>
  </node>
  <!-- One observer controller per robot (decentralized) and one safety layer per robot (safety), all in the
       manager: spawn_controllers loads them from the design's robots. -->
  <arg name="spawn_observers" value="$(eval mode == 'decentralized' and spawn_controllers)"/>
  <group if="$(eval spawn_observers or safety or link_on_cmd_vel)">
    <node pkg="formation_control" type="spawn_controllers" name="spawn_controllers" output="screen" required="true">
      <param name="manager" value="/$(arg manager)"/>
      <param name="rate" value="$(arg rate)"/>
      <param name="timeout" value="$(arg timeout)"/>
      <param name="controllers" value="$(arg spawn_observers)"/>
      <param name="safety" value="$(arg safety)"/>
      <param name="link" value="$(arg link_on_cmd_vel)"/>
      <param name="command_latency" value="$(arg command_latency)"/>
      <param name="sync_broadcaster" value="$(arg sync_broadcaster)"/>
      <param name="sync_supervisor" value="$(arg sync_supervisor)"/>
      <param unless="$(arg link_on_cmd_vel)" name="robot_applied_topic" value="cmd_vel_applied"/>
      <rosparam if="$(arg link_on_cmd_vel)" ns="link_params" subst_value="true">
        delay: $(arg link_delay)
        jitter: $(arg link_jitter)
        loss: $(arg link_loss)
        reorder: $(arg link_reorder)
        reorder_delay: $(arg link_reorder_delay)
        seed: $(arg link_seed)
        outages: $(arg link_cmd_vel_outages)
      </rosparam>
    </node>
  </group>
  <group if="$(eval mode == 'centralized')">
    <node pkg="nodelet" type="nodelet" name="centralized_controller" output="screen" required="true"
          args="load formation_control/CentralizedController $(arg manager) --no-bond">
      <param name="rate" value="$(arg rate)"/>
      <param name="timeout" value="$(arg timeout)"/>
      <param if="$(arg safety)" name="command_topic" value="safety_demand"/>
      <param if="$(arg safety)" name="applied_topic" value="safety_applied"/>
      <param if="$(eval link_on_cmd_vel and not safety)" name="command_topic" value="cmd_vel_sent"/>
      <param name="command_latency" value="$(arg command_latency)"/>
      <param name="compensate_broadcast_age" value="$(arg link_on_broadcast)"/>
      <param name="sync_broadcaster" value="$(arg sync_broadcaster)"/>
      <param name="sync_supervisor" value="$(arg sync_supervisor)"/>
    </node>
  </group>

  <node if="$(arg supervisor)" pkg="formation_supervisor" type="formation_supervisor" name="formation_supervisor"
        output="screen" required="true">
    <param name="spec_file" value="$(arg spec)"/>
    <param name="loss_timeout" value="$(arg loss_timeout)"/>
    <param name="heartbeat_timeout" value="$(arg loss_timeout)"/>
    <param name="rejoin_after" value="$(arg rejoin_after)"/>
    <param unless="$(eval on_loss == '')" name="on_loss" value="$(arg on_loss)"/>
    <param unless="$(arg decentralized)" name="sync_controllers" value="/centralized_controller/sync"/>
  </node>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(dirname)/../rviz/formation.rviz"/>
  <!-- What the figures need: the broadcast, every robot's ground truth, commands and observer state, the log.
       Not waited for: rosbag subscribes to regex matches only once the clock runs (it waits for a valid time);
       launch/main_job.launch records named topics and is waited for. -->
  <node if="$(arg record)" pkg="rosbag" type="record" name="record" output="screen"
        args="-O $(arg bag) -e '/platoon/state|/platoon/state_sent|/platoon/command|/rosout|/diagnostics|/[^/]+/(ground_truth|cmd_vel|cmd_vel_sent|cmd_vel_applied|observer_state|safety_demand|safety_intervention_time)'"/>
</launch>
