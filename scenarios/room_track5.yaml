# Five AmigoBots on a closed track around the pillar of amigobot_sim's room_8x6_pillar world: a rounded rectangle
# of 14.4 m (straights of 2.4 m and 0.4 m, corners of 1.4 m radius), a column, then a line, then a column again,
# for about 3.6 laps. On the arcs every lane drives v = a (1 - kappa d): the line's inner robot 0.04 m/s, its outer
# one 0.26 m/s (kappa d = 0.71 at most). The room decides the rest:
# - The line's neighbours are 0.5 m apart: between the pillar and the wall the long straights leave 2.44 m for a
#   line of 5, so its inner robot passes the pillar and its outer robot the wall 0.22 m from their surfaces.
# - The nominal speed is 0.15 m/s. A robot that comes abreast of its neighbour from behind (0.5 m to the side)
#   sees it in its 41 deg sonar's cone, and the safety layer, which cannot tell where in the cone the echo lies,
#   counts it on its path: about 0.2 m/s is all it allows until the two are abreast. At 0.25 m/s the rear robots
#   never caught up (the line stayed 0.45 m short, measured).
# - Column and line switch through an echelon (each robot keeps its place along the track and takes its line lane,
#   or the reverse): column -> echelon and echelon -> column move the robots across only, echelon -> line and back
#   along the track only, in lanes 0.5 m apart. A direct column -> line switch made the front robots drop back into
#   the path of the robots behind them (measured: the column jammed, 1.1 m of formation error).
# Every event is on or next to a straight; settle_time: the 1 m lateral moves at 0.15 m/s take 30-45 s, more when a
# corner comes in between (the inner lane hardly moves there).
name: room_track5
robots: [robot1, robot2, robot3, robot4, robot5]
nominal_speed: 0.15
path_heading: 0.0
platoon_functions: {tree: chain, alpha: 0.0, beta: 0.12}
shapes:
  column: [[1.2, 0.0], [0.6, 0.0], [0.0, 0.0], [-0.6, 0.0], [-1.2, 0.0]]
  echelon: [[1.2, 1.0], [0.6, 0.5], [0.0, 0.0], [-0.6, -0.5], [-1.2, -1.0]]
  line:   [[0.0, 1.0], [0.0, 0.5], [0.0, 0.0], [0.0, -0.5], [0.0, -1.0]]
controller: {method: lqr, q: 1.0, r: [20.0, 2.0]}
observer: {method: auto}
limits: {max_linear_speed: 0.75, max_angular_speed: 1.5}
scenario:
  world: room_8x6_pillar
  track: {waypoints: [[-2.6, -1.6], [2.6, -1.6], [2.6, 1.6], [-2.6, 1.6]], corner_radius: 1.4, closed: true}
  initial_poses: [[1.2, -1.55, 0.05], [0.6, -1.65, 0.0], [0.0, -1.6, -0.05], [-0.6, -1.55, 0.0], [-1.2, -1.65, 0.05]]
  schedule: [{t: 0.0, shape: column}, {t: 60.0, shape: echelon}, {t: 136.0, shape: line}, {t: 220.0, shape: echelon}, {t: 280.0, shape: column}]
  duration: 345.0
  settle_time: 55
