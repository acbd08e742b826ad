# map_server format: a black column (wall face at x = 1.5 m) and an unknown patch at the top left.
image: small_map.pgm
resolution: 0.05
origin: [-2.5, -1.5, 0.0]
negate: 0
occupied_thresh: 0.65
free_thresh: 0.196
