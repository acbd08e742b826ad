# An 8 m x 6 m lab room centred at the origin: inner wall faces at x = +-4 m and y = +-3 m, 10 cm walls (their
# centre lines 5 cm further out, each long enough to close the corners), 1 cm cells. A spec selects it with
# `scenario.world: room_8x6` (docs/spec_format.md); the benchmark (scripts/run_bench.sh) uses it too.
resolution: 0.01
margin: 0.5
walls:
  - [-4.05, -3.1, -4.05, 3.1, 0.1]
  - [4.05, -3.1, 4.05, 3.1, 0.1]
  - [-4.1, -3.05, 4.1, -3.05, 0.1]
  - [-4.1, 3.05, 4.1, 3.05, 0.1]
