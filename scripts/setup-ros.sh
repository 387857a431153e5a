#!/usr/bin/env bash
# scripts/setup.sh plus Debian's ROS 1 (roscpp, rosmaster, the message and TF
# packages), so that the build has ariadne_node and its closed-loop test.
# Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-missing.sh setup-ros \
  libroscpp-dev libnav-msgs-dev libgeometry-msgs-dev libstd-msgs-dev libtf2-ros-dev \
  libvisualization-msgs-dev python3-rosmaster ros-core-dev
scripts/setup.sh
