# Three AmigoBots on a closed track in an 8 m x 6 m room (amigobot_sim's room_8x6 world): a rounded rectangle
# of 13.9 m, a column first, then a wedge from t = 70 s (on the second lap's first corner), for two and a half
# laps. The platoon functions live in the track's Frenet frame; the design has one observer set per
# (shape, curvature): the straights (curvature 0, every shape) and the corners (1/1.2 1/m) for each shape
# (docs/observer_design.md, "Curved tracks"). On the corners the wedge's inner robot drives at half the nominal
# speed and its outer robot at 1.5 times.
name: room_track3
robots: [robot1, robot2, robot3]
nominal_speed: 0.25
path_heading: 0.0
platoon_functions: {tree: chain, alpha: 0.0, beta: 0.12}
shapes:
  column: [[1.0, 0.0], [0.0, 0.0], [-1.0, 0.0]]
  wedge:  [[0.6, 0.0], [-0.3, 0.6], [-0.3, -0.6]]
controller: {method: lqr, q: 1.0, r: [20.0, 2.0]}
observer: {method: auto}
limits: {max_linear_speed: 0.75, max_angular_speed: 1.5}
scenario:
  world: room_8x6
  track: {waypoints: [[-2.5, -1.5], [2.5, -1.5], [2.5, 1.5], [-2.5, 1.5]], corner_radius: 1.2, closed: true}
  initial_poses: [[0.4, -1.35, 0.1], [-0.5, -1.65, -0.1], [-1.2, -1.4, 0.05]]
  schedule: [{t: 0.0, shape: column}, {t: 70.0, shape: wedge}]
  duration: 140.0
  settle_time: 30        # s after each event
