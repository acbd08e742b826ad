# Four AmigoBots in a diamond: the stand-in fleet's formation (test/fleet/fleet.test). Real time, so short:
# 55 s on a straight path at 0.2 m/s (11 m; the emulators have no walls), one shape switch at 25 s.
name: diamond4
robots: [robot1, robot2, robot3, robot4]
nominal_speed: 0.2
path_heading: 0.0
platoon_functions: {tree: star, alpha: 0.0, beta: 0.12}
shapes:
  diamond: [[0.0, 0.0], [-0.8, 0.7], [-0.8, -0.7], [-1.6, 0.0]]
  line: [[0.0, 0.4], [0.0, 1.2], [0.0, -1.2], [0.0, -0.4]]   # the rear robot comes up between robot1 and robot3
controller: {method: lqr, q: 1.0, r: [20.0, 2.0]}   # v dear, omega cheap: lateral moves first (the rear robot comes up beside robot1, not into it)
observer: {method: auto}
limits: {max_linear_speed: 0.75, max_angular_speed: 1.5}
scenario:
  initial_poses: [[0.3, 0.2, 0.1], [-0.7, 0.9, -0.2], [-1.0, -0.5, 0.3], [-1.9, 0.2, 0.0]]
  schedule: [{t: 0.0, shape: diamond}, {t: 25.0, shape: line}]
  duration: 55.0
  settle_time: 20        # s after each event
