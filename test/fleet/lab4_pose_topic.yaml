# The stand-in fleet of test/fleet/fleet.test: four emulated AmigoBots over TCP on this machine, poses from a
# motion-capture stand-in (emulator_state_bridge publishes each emulator's true pose as <robot>/true_pose).
name: lab4_pose_topic
pose_source: pose_topic
pose_topic_pattern: "{robot}/true_pose"
robots:
  - {name: robot1, port: "127.0.0.1:18101", subtype: amigo-sh, machine: local}
  - {name: robot2, port: "127.0.0.1:18102", subtype: amigo-sh, machine: local}
  - {name: robot3, port: "127.0.0.1:18103", subtype: amigo-sh, machine: local}
  - {name: robot4, port: "127.0.0.1:18104", subtype: amigo-sh, machine: local}
