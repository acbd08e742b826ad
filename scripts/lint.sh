#!/usr/bin/env bash
# Lint checks, one JUnit file each in $1: clang-format (the repo's .clang-format) and catkin_lint.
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
rm -f "$log"
exit $rc
