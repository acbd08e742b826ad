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
# CTEST_ARGS: extra ctest arguments, split on spaces (e.g. CTEST_ARGS="-R formation -j 2").
# shellcheck disable=SC2086
(cd build && ctest --output-on-failure ${CTEST_ARGS:-})
ctest_rc=$?

# The main job, shortened, end to end (figures, summary numbers against the rostests' bounds).
main_job_rc=0
if [ -f test/main_job/test_main_job.py ]; then
  mkdir -p build/test_results/main_job
  /usr/bin/python3 test/main_job/test_main_job.py --junit build/test_results/main_job/main_job.xml
  main_job_rc=$?
fi

bash scripts/lint.sh build/lint_results
lint_rc=$?

/usr/bin/python3 scripts/summarize_tests.py build/test_results build/lint_results --ctest-log build/Testing/Temporary/LastTest.log
summary_rc=$?

if [ $ctest_rc -ne 0 ] || [ $main_job_rc -ne 0 ] || [ $lint_rc -ne 0 ] || [ $summary_rc -ne 0 ]; then
  exit 1
fi
exit 0
