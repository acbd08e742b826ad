# A cut-down formation spec in a named world (config/worlds/room_8x6.yaml).
name: test_room
robots: [alpha, beta]
nominal_speed: 0.25
scenario:
  initial_poses: [[0.0, 0.5, 0.0], [-1.0, -0.5, 1.5707963267948966]]
  world: room_8x6
