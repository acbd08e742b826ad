#!/usr/bin/env bash
# The test command: install, build, run every unit test, rostest and lint check, then print
# "N passed, M failed" and exit non-zero on any failure (catkin_make run_tests would exit 0).
set -uo pipefail
# shellcheck source=scripts/env.sh
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$REPO_ROOT" || exit 1

bash scripts/install_deps.sh || { echo "install failed"; echo "0 passed, 1 failed"; exit 1; }

if ! build_workspace || ! build_workspace tests; then
  echo "build failed"
  echo "0 passed, 1 failed"
  exit 1
fi
source_workspace

rm -rf build/test_results build/lint_results
mkdir -p build/lint_results
# Two passes: what does not depend on the machine's load (the gtests of the cores, every simulated formation in
# sync mode) two at a time; what runs on the wall clock (drivers and emulators, the fleet, the link, drop-out and
# stale-broadcast tests, the simulator's own paced tests) one at a time, as real robots would.
# CTEST_ARGS: extra ctest arguments for both, split on spaces (e.g. CTEST_ARGS="-R wedge3").
PARALLEL_TESTS='^_ctest_(formation_design|observer_design|formation_control|formation_supervisor|amigobot_sim)_gtest_|formation__scenario_|formation_link__|formation_dropout__case_(stall|remove|two|during|short|by_hand|down|shape|close)|formation_stale|sync_determinism'
# shellcheck disable=SC2086
(cd build && ctest --output-on-failure -j 2 -R "$PARALLEL_TESTS" ${CTEST_ARGS:-})
ctest_parallel_rc=$?
cp build/Testing/Temporary/LastTest.log build/Testing/Temporary/LastTest_parallel.log 2> /dev/null
# shellcheck disable=SC2086
(cd build && ctest --output-on-failure -E "$PARALLEL_TESTS" ${CTEST_ARGS:-})
ctest_serial_rc=$?
ctest_rc=$((ctest_parallel_rc || ctest_serial_rc))

# The main job, shortened, end to end (figures, summary numbers against the rostests' bounds).
main_job_rc=0
if [ -f test/main_job/test_main_job.py ]; then
  mkdir -p build/test_results/main_job
  /usr/bin/python3 test/main_job/test_main_job.py --junit build/test_results/main_job/main_job.xml
  main_job_rc=$?
fi

bash scripts/lint.sh build/lint_results
lint_rc=$?

/usr/bin/python3 scripts/summarize_tests.py build/test_results build/lint_results --ctest-log build/Testing/Temporary/LastTest_parallel.log \
  --ctest-log build/Testing/Temporary/LastTest.log
summary_rc=$?

if [ $ctest_rc -ne 0 ] || [ $main_job_rc -ne 0 ] || [ $lint_rc -ne 0 ] || [ $summary_rc -ne 0 ]; then
  exit 1
fi
exit 0
