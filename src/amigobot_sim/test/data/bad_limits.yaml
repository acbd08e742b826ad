robots: [alpha]
limits: {max_linear_speed: 0.75, max_speed_typo: 1.5}
scenario:
  initial_poses: [[0.0, 0.0, 0.0]]
