robots: [alpha, beta]
scenario:
  initial_poses: [[0.0, 0.0, 0.0], [1.0, 2.0]]
