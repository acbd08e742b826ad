# A 6 m x 6 m walled arena (inner faces at +-3 m) with one box, 1 cm cells.
resolution: 0.01
margin: 0.5
walls:
  - [-3.05, -3.1, -3.05, 3.1, 0.1]
  - [3.05, -3.1, 3.05, 3.1, 0.1]
  - [-3.1, -3.05, 3.1, -3.05, 0.1]
  - [-3.1, 3.05, 3.1, 3.05, 0.1]
boxes:
  - [1.5, 1.5, 0.4, 0.6, 0.0]
