#!/usr/bin/env bash
# Installs every Debian 12 package semap builds, tests and benchmarks with.
# raptor2-utils and swi-prolog-nox are the real clients the map's OWL export is checked by;
# chromium renders the HTML report in a test, snakemake runs the exported workflow.
# ROS 1 bags (semap-import, semap-simulate --out bag=): Debian's rosbag_storage, tf2 and the
# message headers; pluginlib, class_loader, rcpputils, rcutils and ament_index_cpp only because
# rosbag/bag.h includes their headers. python3-rosbag and the Python messages are ROS's own
# reader and writer, used by the tests as an independent client.
# Idempotent: apt-get skips what is already there. Usage: scripts/install-deps.sh [--peers]
#   --peers  also the benchmark peers (Open3D C++ and Python, pcl-tools)
set -euo pipefail

build_packages=(
  build-essential cmake ninja-build ccache pkg-config git
  libeigen3-dev libpcl-dev libopencv-dev liboctomap-dev libceres-dev libtbb-dev
  libhdf5-dev hdf5-tools libtomlplusplus-dev libcli11-dev libspdlog-dev nlohmann-json3-dev
  libnanoflann-dev libssl-dev liblzf-dev libembree-dev liburdfdom-dev liburdfdom-tools libtinyxml2-dev libassimp-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  raptor2-utils swi-prolog-nox chromium snakemake
  librosbag-storage-dev libtf2-dev libsensor-msgs-dev libtf2-msgs-dev libnav-msgs-dev libgeometry-msgs-dev
  pluginlib-dev libclass-loader-dev librcpputils-dev librcutils-dev libament-index-cpp-dev libboost-filesystem-dev
  python3-rosbag python3-sensor-msgs python3-tf2-msgs python3-geometry-msgs python3-nav-msgs
)
peer_packages=(libopen3d-dev python3-open3d pcl-tools)

packages=("${build_packages[@]}")
if [[ "${1:-}" == "--peers" ]]; then packages+=("${peer_packages[@]}"); fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if (( ${#missing[@]} == 0 )); then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

sudo_cmd=()
if (( EUID != 0 )); then sudo_cmd=(sudo); fi
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
echo "install-deps: done"
