# The drop-out system test's cases (test/formation_dropout.test, docs/dropout.md). Per case: what dropout_checker
# does when (sim time [s]; fail: stall | remove in amigobot_sim; revive: where it failed; kill: the robot's
# controller node; remove / add: by hand through the supervisor's services), the robots expected active from
# `settle` [s] after it (default the case's settle_time, default the scenario's), the run's duration [s] and,
# optionally, how many designs the supervisor must publish. A loss with keep_slots moves nobody: the robots that
# remain are judged 15 s after it (the halt, then the formation's own small transient); a rejoining robot drives to
# its slot first (the join ramp at 0.45 m/s along the path), so a revival gets the scenario's settle_time. formation_supervisor's CMakeLists registers each
# case with its scenario and mode.
stall_revive:        # turn5: robot3 stalls at 30 s (an obstacle where it stopped), revived there at 80 s
  duration: 130
  expected_designs: 2
  actions:
    - {t: 30, action: fail, robot: robot3, mode: stall, settle: 15, expect: [robot1, robot2, robot4, robot5]}
    - {t: 80, action: revive, robot: robot3, expect: [robot1, robot2, robot3, robot4, robot5]}
remove_revive:       # turn5: robot3 leaves the world at 30 s, comes back where it left at 80 s
  duration: 130
  expected_designs: 2
  actions:
    - {t: 30, action: fail, robot: robot3, mode: remove, settle: 15, expect: [robot1, robot2, robot4, robot5]}
    - {t: 80, action: revive, robot: robot3, expect: [robot1, robot2, robot3, robot4, robot5]}
kill_controller:     # turn5, controllers as separate nodes: robot2's is killed at 30 s (the robot stands, an obstacle)
  duration: 50
  expected_designs: 1
  actions:
    - {t: 30, action: kill, robot: robot2, settle: 15, expect: [robot1, robot3, robot4, robot5]}
two_losses:          # turn5: robot2 stalls at 30 s, robot4 at 40 s
  duration: 60
  expected_designs: 2
  actions:
    - {t: 30, action: fail, robot: robot2, mode: stall, settle: 15, expect: [robot1, robot3, robot4, robot5]}
    - {t: 40, action: fail, robot: robot4, mode: stall, settle: 15, expect: [robot1, robot3, robot5]}
down_to_one:         # wedge3: robot2 stalls at 30 s (the last two carry on), robot3 at 60 s (robot1 carries on alone)
  duration: 80
  expected_designs: 2
  actions:
    - {t: 30, action: fail, robot: robot2, mode: stall, settle: 15, expect: [robot1, robot3]}
    - {t: 60, action: fail, robot: robot3, mode: stall, settle: 15, expect: [robot1]}
during_switch:       # turn5: robot4 stalls 0.25 s after the heading event at 60 s (judged like the turn: 40 s)
  duration: 110
  expected_designs: 1
  actions:
    - {t: 60.25, action: fail, robot: robot4, mode: stall, settle: 40, expect: [robot1, robot2, robot3, robot5]}
short_failure:       # turn5: robot3 stalls for 0.8 s (< loss_timeout): never lost, no redesign
  duration: 50
  expected_designs: 0
  actions:
    - {t: 30, action: fail, robot: robot3, mode: stall}
    - {t: 30.8, action: revive, robot: robot3, settle: 10}  # the others held for half a second: back within 10 s
by_hand:             # turn5: robot5 removed through ~remove_robot at 30 s, added back through ~add_robot at 50 s
  duration: 115      # (the five judged after the turn at 60 s has settled, from 100 s)
  expected_designs: 2
  actions:
    - {t: 30, action: remove, robot: robot5, settle: 15, expect: [robot1, robot2, robot3, robot4]}
    - {t: 50, action: add, robot: robot5, expect: [robot1, robot2, robot3, robot4, robot5]}
column_blocked:      # room_track3: robot2, the middle of the column, stalls at 20 s in robot3's lane. NOT REGISTERED:
  duration: 70       # the safety layer gives way again and again but does not get robot3 round (docs/dropout.md)
  expected_designs: 1
  actions:
    - {t: 20, action: fail, robot: robot2, mode: stall, settle: 30, expect: [robot1, robot3]}
shape_switch:        # switch3: robot3 stalls 0.25 s after the column -> circle switch at 40 s (judged like the switch)
  duration: 80
  expected_designs: 1
  actions:
    - {t: 40.25, action: fail, robot: robot3, mode: stall, settle: 25, expect: [robot1, robot2]}
close_ranks:         # turn5 with on_loss close_ranks: robot3 (the centre) stalls; robot4 and robot5 close the gap
  duration: 60
  expected_designs: 1
  actions:
    - {t: 30, action: fail, robot: robot3, mode: stall, settle: 25, expect: [robot1, robot2, robot4, robot5]}
