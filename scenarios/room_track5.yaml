name: room_track5
robots: [robot1, robot2, robot3, robot4, robot5]
nominal_speed: 0.25
path_heading: 0.0
platoon_functions: {tree: chain, alpha: 0.0, beta: 0.12}
shapes:
  column: [[1.6, 0.0], [0.8, 0.0], [0.0, 0.0], [-0.8, 0.0], [-1.6, 0.0]]
  echelon: [[1.6, 1.0], [0.8, 0.5], [0.0, 0.0], [-0.8, -0.5], [-1.6, -1.0]]
  line:   [[0.0, 1.0], [0.0, 0.5], [0.0, 0.0], [0.0, -0.5], [0.0, -1.0]]
controller: {method: lqr, q: 1.0, r: [3.0, 3.0]}
observer: {method: auto}
limits: {max_linear_speed: 0.75, max_angular_speed: 1.5}
scenario:
  world: room_8x6_pillar
  track: {waypoints: [[-2.6, -1.6], [2.6, -1.6], [2.6, 1.6], [-2.6, 1.6]], corner_radius: 1.4, closed: true}
  initial_poses: [[1.6, -1.55, 0.05], [0.8, -1.65, 0.0], [0.0, -1.6, -0.05], [-0.8, -1.55, 0.0], [-1.6, -1.65, 0.05]]
  schedule: [{t: 0.0, shape: column}, {t: 24.0, shape: echelon}, {t: 53.0, shape: line}, {t: 111.0, shape: echelon}, {t: 140.0, shape: column}]
  duration: 200.0
  settle_time: 22
