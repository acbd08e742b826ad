# An example fleet file (docs/fleet_file.md) for scenarios/turn5.yaml: five AmigoBots, each with a small computer
# on board (10.0.0.11-15) that runs its driver over the robot's serial port, one robot on a WiBox driven from the
# central machine (10.0.0.1), poses from a motion-capture bridge. Check it against the spec without robots:
#   rosrun formation_control fleet_launch launch/fleets/lab5.yaml scenarios/turn5.yaml --check
name: lab5
pose_source: pose_topic
pose_topic_pattern: "/mocap/{robot}/pose"
master: {address: 10.0.0.1, port: 11311}
env_loader: /home/lab/formation_ws/scripts/robot_env.sh
ssh_user: lab
robots:
  - {name: robot1, port: /dev/ttyUSB0, machine: 10.0.0.11}
  - {name: robot2, port: /dev/ttyUSB0, machine: 10.0.0.12, subtype: amigo}
  - {name: robot3, port: "10.0.0.53:8101", machine: local}
  - {name: robot4, port: /dev/ttyUSB0, machine: 10.0.0.14, initial_pose: [-0.1, -1.0, 0.1]}
  - {name: robot5, port: /dev/ttyUSB0, machine: 10.0.0.15}
