#!/usr/bin/env bash
# The environment loader on a robot's machine (the fleet file's env_loader): roslaunch runs every remote process
# through it over ssh. It sets up this workspace and, unless the machine already exports one, ROS_IP: the address
# the central machine reached us at (the server side of the ssh connection), so that the other nodes can reach
# ours without a name server. docs/deployment.md.
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
workspace="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck disable=SC1091
source "$workspace/devel/setup.bash"
if [ -z "${ROS_IP:-}" ] && [ -z "${ROS_HOSTNAME:-}" ] && [ -n "${SSH_CONNECTION:-}" ]; then
  read -r _ _ server_address _ <<< "$SSH_CONNECTION"
  export ROS_IP="$server_address"
fi
export ROS_HOME="${ROS_HOME:-$HOME/.ros}"
exec "$@"
