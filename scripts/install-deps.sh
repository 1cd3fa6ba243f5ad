#!/usr/bin/env bash
# Installs every Debian 12 package vsep needs to build, test and benchmark.
# This is the one list of package names; CI and the README call this script.
# Usage: scripts/install-deps.sh [--slurm] [--ros] [--fuzz]
#   --slurm  also Slurm and munge (slurm-wlm), for `vsep compare --backend slurm`'s test on a
#            one-node cluster (scripts/test.sh uses it; vsep itself does not need Slurm)
#   --ros    also Debian's ROS 1 packages, for `vsep replay`, `vsep run --record-bag` and the
#            vsep_ros node (cmake builds them when these are installed), with roscore and
#            python3-rosbag for their tests (scripts/test.sh uses it; the library never
#            needs ROS). RViz (`rviz`, large) is left to the user who wants to look.
#   --fuzz   also clang 14 and its runtime with libFuzzer, for the fuzz targets (tests/fuzz;
#            scripts/test.sh uses it)
set -euo pipefail

slurm=0
ros=0
fuzz=0
for a in "$@"; do
  case "$a" in
    --slurm) slurm=1 ;;
    --ros) ros=1 ;;
    --fuzz) fuzz=1 ;;
    *) echo "usage: $0 [--slurm] [--ros] [--fuzz]" >&2; exit 2 ;;
  esac
done

packages=(
  build-essential cmake git pkg-config
  libeigen3-dev
  libembree-dev
  libtbb-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev
  robin-map-dev
  liboctomap-dev
  libyaml-cpp-dev
  nlohmann-json3-dev
  libcli11-dev
  libtinyobjloader-dev
  libgtest-dev libgmock-dev
  libbenchmark-dev
  pybind11-dev python3-dev python3-numpy python3-pytest
)
[ "$slurm" -eq 1 ] && packages+=(slurm-wlm munge)
[ "$fuzz" -eq 1 ] && packages+=(clang-14 libclang-rt-14-dev)
if [ "$ros" -eq 1 ]; then
  packages+=(
    librosbag-storage-dev libroscpp-dev libtf2-ros-dev libtf2-msgs-dev libstd-msgs-dev
    libsensor-msgs-dev libnav-msgs-dev libgeometry-msgs-dev libtrajectory-msgs-dev
    libvisualization-msgs-dev
    ros-core python3-rosbag python3-rospy python3-sensor-msgs python3-tf2-msgs
    python3-geometry-msgs python3-nav-msgs python3-std-msgs python3-trajectory-msgs
    python3-visualization-msgs python3-yaml python3-pil
  )
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
