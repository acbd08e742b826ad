# The stand-in fleet of test/fleet/fleet.test over an emulated wireless link (docs/link_emulator.md): 50 ms mean
# delay, 20 ms jitter, 10 % loss on the broadcast and, under centralised control, on every robot's command.
name: lab4_link
pose_source: pose_topic
pose_topic_pattern: "{robot}/true_pose"
timeout: 0.4             # s: three lost broadcasts in a row (20 Hz) plus the delay stay under it
link: {delay: 0.05, jitter: 0.02, loss: 0.1, seed: 7}
robots:
  - {name: robot1, port: "127.0.0.1:18101", subtype: amigo-sh, machine: local}
  - {name: robot2, port: "127.0.0.1:18102", subtype: amigo-sh, machine: local}
  - {name: robot3, port: "127.0.0.1:18103", subtype: amigo-sh, machine: local}
  - {name: robot4, port: "127.0.0.1:18104", subtype: amigo-sh, machine: local}
