# room_8x6 (8 m x 6 m, inner wall faces at x = +-4 m and y = +-3 m, 10 cm walls) with a 0.4 m x 0.4 m pillar at
# the centre: inside a closed track such as [[-2.5, -1.5], [2.5, -1.5], [2.5, 1.5], [-2.5, 1.5]] with 1.2 m corner
# radius, so sonars looking inwards see it. Select it with `scenario.world: room_8x6_pillar`.
resolution: 0.01
margin: 0.5
walls:
  - [-4.05, -3.1, -4.05, 3.1, 0.1]
  - [4.05, -3.1, 4.05, 3.1, 0.1]
  - [-4.1, -3.05, 4.1, -3.05, 0.1]
  - [-4.1, 3.05, 4.1, 3.05, 0.1]
boxes:
  - [0.0, 0.0, 0.4, 0.4, 0.0]
