#!/usr/bin/env bash
# Lint checks, one JUnit file each in $1: clang-format (the repo's .clang-format), catkin_lint, clang-tidy
# (the repo's .clang-tidy) on the ROS-free cores, shellcheck on every shell script, flake8 (.flake8) on the
# Python. clang-tidy reads build/compile_commands.json, which the build writes.
set -uo pipefail
# shellcheck source=scripts/env.sh
source "$(dirname "${BASH_SOURCE[0]}")/env.sh"
cd "$REPO_ROOT" || exit 1
out="${1:-build/lint_results}"
mkdir -p "$out"
rc=0

write_junit()  # name, status(0/1), message file
{
  local name=$1 status=$2 log=$3
  /usr/bin/python3 - "$out/$name.xml" "$name" "$status" "$log" <<'PY'
import html, re, sys
path, name, status, log = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4]
text = open(log, errors="replace").read()[-20000:]
# Colour codes and other control characters are not allowed in XML 1.0 (clang-tidy's output has them).
text = re.sub(r"\x1b\[[0-9;]*[A-Za-z]", "", text)
text = re.sub(r"[\x00-\x08\x0b\x0c\x0e-\x1f]", "", text)
body = "" if status == 0 else '<failure message="%s">%s</failure>' % (name, html.escape(text))
open(path, "w").write('<?xml version="1.0"?>\n<testsuite name="lint" tests="1" failures="%d">'
                      '<testcase classname="lint" name="%s">%s</testcase></testsuite>\n' % (status != 0, name, body))
PY
}

# One check's outcome: a line, the log's head when it failed, and its JUnit file. Uses $status and $log.
report()  # name, message when clean, command that shows the log's findings
{
  local name=$1 clean=$2
  shift 2
  if [ "$status" -eq 0 ]; then
    echo "lint: $clean"
  else
    echo "lint: $name FAILED"
    "$@" "$log"
    rc=1
  fi
  write_junit "$name" "$status" "$log"
}

mapfile -t sources < <(git ls-files -co --exclude-standard 'src/*.cpp' 'src/*.h' 'src/*.hpp' 'test/*.cpp' 'test/*.h' | sort -u)
log=$(mktemp)
if [ ${#sources[@]} -gt 0 ]; then
  clang-format --dry-run --Werror "${sources[@]}" >"$log" 2>&1
  status=$?
else
  status=0
fi
report clang_format "clang-format clean (${#sources[@]} files)" head -40

catkin_lint --strict -W2 --ignore missing_rosdep_key src/ >"$log" 2>&1
status=$?
# catkin_lint warns once that it cannot load the rosdep database (no rosdep on Debian 12); that is not a finding.
report catkin_lint "catkin_lint clean" cat
# clang-tidy on the ROS-free cores (the libraries that must build and test without ROS).
mapfile -t cores < <(git ls-files -co --exclude-standard 'src/formation_design/src/*.cpp' 'src/observer_design/src/*.cpp' \
  'src/formation_control/src/core/*.cpp' 'src/formation_supervisor/src/*.cpp' 'src/amigobot_sim/src/core/*.cpp' 'src/amigobot_driver/src/*.cpp' ':!:src/amigobot_driver/src/ros/*' | sort -u)
if [ ! -f build/compile_commands.json ]; then
  echo "lint: clang-tidy needs build/compile_commands.json (build the workspace first)" >"$log"
  status=1
else
  # The compile commands are GCC's: clang must not stop at GCC-only warning flags.
  run-clang-tidy -quiet -j "$(nproc)" -p build -extra-arg=-Wno-unknown-warning-option "${cores[@]/#/$REPO_ROOT/}" >"$log" 2>&1
  status=$?
  # run-clang-tidy exits 0 when clang-tidy only warned: every warning is a finding here.
  if [ $status -eq 0 ] && grep -q "warning:" "$log"; then status=1; fi
fi
report clang_tidy "clang-tidy clean (${#cores[@]} core files)" grep -A3 -m 40 "warning:\|error:"

mapfile -t shells < <(git ls-files -co --exclude-standard '*.sh' '.ci/run' | sort -u)
shellcheck -x "${shells[@]}" >"$log" 2>&1
status=$?
report shellcheck "shellcheck clean (${#shells[@]} scripts)" head -60

# Python files, and executables without the extension whose first line names python (rosrun's scripts).
mapfile -t pythons < <({
  git ls-files -co --exclude-standard '*.py'
  git ls-files -co --exclude-standard -- ':!:*.*' | while read -r file; do
    if [ -f "$file" ] && head -n 1 "$file" | grep -q '^#!.*python'; then echo "$file"; fi
  done
} | sort -u)
/usr/bin/python3 -m flake8 "${pythons[@]}" >"$log" 2>&1
status=$?
report flake8 "flake8 clean (${#pythons[@]} files)" head -60

rm -f "$log"
exit $rc
