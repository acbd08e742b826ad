#!/usr/bin/env bash
# Lint checks, one JUnit file each in $1: clang-format (the repo's .clang-format), catkin_lint, clang-tidy
# (the repo's .clang-tidy) on the ROS-free cores, shellcheck on every shell script, flake8 (.flake8) on the
# Python. clang-tidy reads build/compile_commands.json, which the build writes.
set -uo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$REPO_ROOT"
out="${1:-build/lint_results}"
mkdir -p "$out"
rc=0

write_junit()  # name, status(0/1), message file
{
  local name=$1 status=$2 log=$3
  /usr/bin/python3 - "$out/$name.xml" "$name" "$status" "$log" <<'PY'
import sys, html
path, name, status, log = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
text = open(log, errors="replace").read()[-20000:]
body = "" if status == 0 else '<failure message="%s">%s</failure>' % (name, html.escape(text))
open(path, "w").write('<?xml version="1.0"?>\n<testsuite name="lint" tests="1" failures="%d">'
                      '<testcase classname="lint" name="%s">%s</testcase></testsuite>\n' % (status != 0, name, body))
PY
}

mapfile -t sources < <(git ls-files -co --exclude-standard 'src/*.cpp' 'src/*.h' 'src/*.hpp' 'test/*.cpp' 'test/*.h' | sort -u)
log=$(mktemp)
if [ ${#sources[@]} -gt 0 ]; then
  clang-format --dry-run --Werror "${sources[@]}" >"$log" 2>&1
  status=$?
else
  status=0
fi
[ $status -eq 0 ] && echo "lint: clang-format clean (${#sources[@]} files)" || { echo "lint: clang-format FAILED"; head -40 "$log"; rc=1; }
write_junit clang_format $status "$log"

catkin_lint --strict -W2 --ignore missing_rosdep_key src/ >"$log" 2>&1
status=$?
# catkin_lint warns once that it cannot load the rosdep database (no rosdep on Debian 12); that is not a finding.
[ $status -eq 0 ] && echo "lint: catkin_lint clean" || { echo "lint: catkin_lint FAILED"; cat "$log"; rc=1; }
write_junit catkin_lint $status "$log"
# clang-tidy on the ROS-free cores (the libraries that must build and test without ROS).
mapfile -t cores < <(git ls-files -co --exclude-standard 'src/formation_design/src/*.cpp' 'src/observer_design/src/*.cpp' \
  'src/formation_control/src/core/*.cpp' 'src/amigobot_sim/src/core/*.cpp' 'src/amigobot_driver/src/*.cpp' | sort -u)
if [ ! -f build/compile_commands.json ]; then
  echo "lint: clang-tidy needs build/compile_commands.json (build the workspace first)" >"$log"
  status=1
else
  run-clang-tidy -quiet -j "$(nproc)" -p build "${cores[@]/#/$REPO_ROOT/}" >"$log" 2>&1
  status=$?
  # run-clang-tidy exits 0 when clang-tidy only warned: every warning is a finding here.
  if [ $status -eq 0 ] && grep -q "warning:" "$log"; then status=1; fi
fi
[ $status -eq 0 ] && echo "lint: clang-tidy clean (${#cores[@]} core files)" ||
  { echo "lint: clang-tidy FAILED"; grep -A3 "warning:\|error:" "$log" | head -80; rc=1; }
write_junit clang_tidy $status "$log"

mapfile -t shells < <(git ls-files -co --exclude-standard '*.sh' '.ci/run' | sort -u)
shellcheck -x "${shells[@]}" >"$log" 2>&1
status=$?
[ $status -eq 0 ] && echo "lint: shellcheck clean (${#shells[@]} scripts)" || { echo "lint: shellcheck FAILED"; head -60 "$log"; rc=1; }
write_junit shellcheck $status "$log"

mapfile -t pythons < <(git ls-files -co --exclude-standard '*.py' | sort -u)
/usr/bin/python3 -m flake8 "${pythons[@]}" >"$log" 2>&1
status=$?
[ $status -eq 0 ] && echo "lint: flake8 clean (${#pythons[@]} files)" || { echo "lint: flake8 FAILED"; head -60 "$log"; rc=1; }
write_junit flake8 $status "$log"

rm -f "$log"
exit $rc
