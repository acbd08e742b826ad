# Three AmigoBots in a line on a straight path whose outer robots swap sides at t = 70 s: both cross the
# centre robot's lane and each other's path. Without avoidance they collide (formation.test with safety:=false
# expect_collision:=true shows it). With the sonar safety layer (the default) each robot, from its own sonar
# only, slows for what lies on the arc it drives, so the three meet near the centre lane and hold each other up
# (robot2's path runs into robot3, robot3's into robot1, and robot1, free, waits for the formation). A robot held
# for 1.5 s gives way by turning right: robot2 first, which passes behind robot3, then robot3, which passes behind
# robot1; the formation's feedback then brings them into the swapped line (29-36 s after the swap, measured;
# docs/architecture.md, "Sonar safety layer").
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
  settle_time: 50        # s after each event (the swap re-forms in 29-36 s with the layer's detours)
