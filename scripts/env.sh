# shellcheck shell=bash
# Sourced by every script: Debian's python first (a pyenv python3 must never reach catkin), repo root known.
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
REPO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
export REPO_ROOT
export ROS_HOME="${ROS_HOME:-$REPO_ROOT/build/ros_home}"
export ROSCONSOLE_STDOUT_LINE_BUFFERED=1

# Build the workspace (incremental); extra arguments go to catkin_make. compile_commands.json is for
# clang-tidy (scripts/lint.sh); ccache, with paths taken relative to the clone, makes a second clone's build
# mostly cache hits.
# shellcheck disable=SC2120  # callers may pass catkin_make arguments, or none
build_workspace()
{
  local launcher=()
  if command -v ccache > /dev/null; then
    export CCACHE_BASEDIR="$REPO_ROOT" CCACHE_NOHASHDIR=1
    launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
  fi
  (cd "$REPO_ROOT" && catkin_make -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXPORT_COMPILE_COMMANDS=ON "${launcher[@]}" "$@")
}

source_workspace()
{
  # shellcheck disable=SC1091
  set +u
  source "$REPO_ROOT/devel/setup.bash"
  set -u
}
