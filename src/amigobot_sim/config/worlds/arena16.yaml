# A 16 m x 16 m walled arena (inner faces at +-8 m, 10 cm walls) with four pillars and a long box, 1 cm cells.
# Used by the benchmark; any launch can use it with world:=$(find amigobot_sim)/config/worlds/arena16.yaml.
resolution: 0.01
margin: 0.5
walls:
  - [-8.05, -8.1, -8.05, 8.1, 0.1]
  - [8.05, -8.1, 8.05, 8.1, 0.1]
  - [-8.1, -8.05, 8.1, -8.05, 0.1]
  - [-8.1, 8.05, 8.1, 8.05, 0.1]
boxes:
  - [-6.0, -6.0, 0.4, 0.4, 0.0]
  - [6.0, -6.0, 0.4, 0.4, 0.0]
  - [-6.0, 6.0, 0.4, 0.4, 0.0]
  - [6.0, 6.0, 0.4, 0.4, 0.0]
  - [0.0, 7.0, 4.0, 0.3, 0.2]
