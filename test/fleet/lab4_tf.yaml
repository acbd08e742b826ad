# The stand-in fleet of test/fleet/fleet.test, second run: the same four emulated AmigoBots, poses from tf: each
# driver's odometry (<robot>/odom -> <robot>/base_link) under the static map -> <robot>/odom of its initial pose.
name: lab4_tf
pose_source: tf
robots:
  - {name: robot1, port: "127.0.0.1:18101", subtype: amigo-sh, machine: local}
  - {name: robot2, port: "127.0.0.1:18102", subtype: amigo-sh, machine: local}
  - {name: robot3, port: "127.0.0.1:18103", subtype: amigo-sh, machine: local}
  - {name: robot4, port: "127.0.0.1:18104", subtype: amigo-sh, machine: local}
