# A cut-down formation spec naming a world that amigobot_sim does not ship: the simulator must refuse to start.
name: test_unknown_world
robots: [alpha]
nominal_speed: 0.25
scenario:
  initial_poses: [[0.0, 0.0, 0.0]]
  world: room_9x9
