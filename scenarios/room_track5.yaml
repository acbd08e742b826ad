# Five AmigoBots on a closed track around a pillar (amigobot_sim's room_8x6_pillar world: a 0.4 m box at the
# room's centre): a stadium of two 2.3 m straights and two half circles of 1.45 m radius, switching line ->
# column -> line -> column. The line's lanes are 0.5 m apart: on the half circles its inner robot drives a
# 0.45 m circle (0.24 m clear of the pillar) at 0.31 times the nominal speed, its outer robot a 2.45 m one
# (0.2 m clear of the walls). One observer set per (shape, curvature) (docs/observer_design.md, "Curved tracks").
name: room_track5
robots: [robot1, robot2, robot3, robot4, robot5]
nominal_speed: 0.25
path_heading: 0.0
platoon_functions: {tree: chain, alpha: 0.0, beta: 0.12}
shapes:
  line:   [[0.0, 1.0], [0.0, 0.5], [0.0, 0.0], [0.0, -0.5], [0.0, -1.0]]
  column: [[1.6, 0.0], [0.8, 0.0], [0.0, 0.0], [-0.8, 0.0], [-1.6, 0.0]]
# v cheap, omega dear: along-track moves lead, so a merging robot is ahead of or behind its neighbour before it
# changes lane.
controller: {method: lqr, q: 1.0, r: [3.0, 20.0]}
observer: {method: auto}
limits: {max_linear_speed: 0.75, max_angular_speed: 1.5}
scenario:
  world: room_8x6_pillar
  track: {waypoints: [[-2.6, -1.5], [2.6, -1.5], [2.6, 1.5], [-2.6, 1.5]], corner_radius: 1.45, closed: true}
  initial_poses: [[-0.4, -0.55, 0.05], [-0.5, -1.0, 0.0], [-0.4, -1.5, -0.05], [-0.5, -2.0, 0.0], [-0.4, -2.45, 0.05]]
  schedule: [{t: 0.0, shape: line}, {t: 40.0, shape: column}, {t: 80.0, shape: line}, {t: 120.0, shape: column}]
  duration: 160.0
  settle_time: 30        # s after each event
