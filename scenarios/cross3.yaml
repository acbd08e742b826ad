# Three AmigoBots in a line on a straight path whose outer robots swap sides at t = 70 s: both cross the
# centre robot's lane and each other's path. Without avoidance they collide (formation.test with
# safety:=false expect_collision:=true shows it); with the sonar safety layer (the default) each robot,
# from its own sonar only, slows and turns away until the way is clear, and the line re-forms.
name: cross3
robots: [robot1, robot2, robot3]
nominal_speed: 0.25
path_heading: 0.0
platoon_functions: {tree: chain, alpha: 0.0, beta: 0.12}
shapes:
  line:    [[0.0, 0.0], [0.0, 1.0], [0.0, -1.0]]
  swapped: [[0.0, 0.0], [0.0, -1.0], [0.0, 1.0]]
controller: {method: lqr, q: 1.0, r: [3.0, 20.0]}
observer: {method: auto}
limits: {max_linear_speed: 0.75, max_angular_speed: 1.5}
scenario:
  initial_poses: [[0.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0]]
  schedule: [{t: 0.0, shape: line}, {t: 70.0, shape: swapped}]
  duration: 150.0
  settle_time: 65        # s after each event (the swap takes about 55 s with the layer's detours)
