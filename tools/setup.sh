#!/usr/bin/env bash
# Installs the Debian 12 packages legipulate needs (idempotent; run as root or with sudo available)
# and builds the project into build/. Usage: tools/setup.sh [--no-install] [--debug]
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
install=1 build_type=Release
for a in "$@"; do
  case "$a" in
    --no-install) install=0 ;;
    --debug) build_type=Debug ;;
    *) echo "setup.sh: unknown option $a" >&2; exit 2 ;;
  esac
done

packages=(
  build-essential cmake pkg-config git
  libmujoco-dev libmujoco-samples libosmesa6-dev libtinyxml2-dev
  libpcl-dev libeigen3-dev liburdfdom-dev libyaml-cpp-dev libssl-dev
  libgtest-dev libgmock-dev libbenchmark-dev libcli11-dev nlohmann-json3-dev libspdlog-dev
  ffmpeg python3-matplotlib
  universal-ctags   # tools/function_lengths.sh (the source-size test)
  slurm-wlm munge   # the Slurm test (tests/slurm) starts a single-node cluster of its own
  # run --bag: ROS 1 bags with Debian's rosbag (ROS 2's pluginlib and class_loader headers
  # come with it); python3-rosbag reads them back in the tests and tools/plot_bag.py
  librosbag-dev libroscpp-dev libsensor-msgs-dev libvisualization-msgs-dev libtf2-ros-dev
  libtf2-msgs-dev python3-rosbag
  libpagmo-dev      # `optimize`: pagmo2's CMA-ES and xNES (pulls Boost and TBB)
)
if [[ $install == 1 ]]; then
  missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if (( ${#missing[@]} )); then
    sudo=""
    [[ $(id -u) == 0 ]] || sudo=sudo
    echo "setup.sh: installing ${missing[*]}"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "${missing[@]}"
  fi
fi

cmake -S "$root" -B "$root/build" -DCMAKE_BUILD_TYPE="$build_type"
cmake --build "$root/build" -j"$(nproc)"
