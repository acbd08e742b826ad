#!/usr/bin/env bash
# Installs every Debian 12 package the whole stack needs (build, test, lint, figures, rviz capture).
# Idempotent: apt-get skips what is already there. Run as root (or with sudo available).
set -euo pipefail
export PATH=/usr/bin:/bin:/usr/sbin:/sbin:$PATH
export DEBIAN_FRONTEND=noninteractive

PACKAGES=(
  # toolchain and tests
  build-essential cmake ccache libgtest-dev libgmock-dev clang libclang-rt-14-dev clang-format clang-tidy
  # lint of the scripts
  shellcheck flake8
  # the fleet test with one network namespace per robot machine: ssh for roslaunch's <machine> tags, tc, veth
  openssh-server openssh-client python3-paramiko iproute2
  # Debian's own ROS 1
  ros-base ros-base-dev rosbash catkin-lint
  python3-rostest python3-roslaunch python3-rosbag python3-rosnode python3-rostopic python3-rosservice
  python3-nav-msgs python3-geometry-msgs python3-sensor-msgs python3-std-msgs python3-diagnostic-msgs
  python3-std-srvs python3-tf2-msgs python3-tf2-ros python3-visualization-msgs
  libtf2-ros-dev libtf2-geometry-msgs-dev libnodelet-dev libnodeletlib-dev libnodeletlib-tools pluginlib-dev
  libnav-msgs-dev libsensor-msgs-dev libgeometry-msgs-dev libdiagnostic-msgs-dev libstd-srvs-dev
  libvisualization-msgs-dev librosbag-dev tf2-tools rviz
  # numerics (observer_design links OpenBLAS' single-threaded build by path: src/observer_design/cmake/numerics.cmake)
  libeigen3-dev libceres-dev libslicot-dev liblapack-dev libblas-dev gfortran libyaml-cpp-dev libopenblas0-serial
  # simulator
  libmrpt-maps-dev libmrpt-kinematics-dev libmrpt-obs-dev libmrpt-poses-dev libmrpt-ros1bridge-dev
  # figures and offscreen rviz captures
  python3-numpy python3-matplotlib python3-pil python3-yaml xvfb xauth x11-utils imagemagick
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install_deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo

# Installing OpenBLAS would move the system's libblas.so.3 / liblapack.so.3 alternatives to it for every
# program; observer_design does not need that (it links OpenBLAS by path), so the other packages keep the
# BLAS and LAPACK they had (on a machine that had none yet, apt's choice stands).
BLAS_ALTERNATIVES=(libblas.so.3-x86_64-linux-gnu liblapack.so.3-x86_64-linux-gnu)
declare -A previous_choice
for name in "${BLAS_ALTERNATIVES[@]}"; do
  previous_choice[$name]=$(update-alternatives --query "$name" 2>/dev/null | sed -n 's/^Value: //p' || true)
done

echo "install_deps: installing ${#missing[@]} packages: ${missing[*]}"
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"

for name in "${BLAS_ALTERNATIVES[@]}"; do
  before=${previous_choice[$name]}
  now=$(update-alternatives --query "$name" 2>/dev/null | sed -n 's/^Value: //p' || true)
  if [ -n "$before" ] && [ "$now" != "$before" ]; then
    echo "install_deps: keeping $name at $before"
    $SUDO update-alternatives --quiet --set "$name" "$before"
  fi
done
