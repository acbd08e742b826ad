# A cut-down formation spec: only the keys the simulator reads, plus one it must ignore.
name: test_pair
robots: [alpha, beta]
nominal_speed: 0.25
limits: {max_linear_speed: 0.75, max_angular_speed: 1.5}
scenario:
  initial_poses: [[0.0, 0.5, 0.0], [-1.0, -0.5, 1.5707963267948966]]
  duration: 10.0
