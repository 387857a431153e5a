#!/usr/bin/env bash
# Sets up (ROS 1 included, for ariadne_node's closed-loop test), builds and
# runs the test suite (slow tests excluded; run them with
# `ctest --test-dir build -L slow`).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup-ros.sh
ctest --test-dir build --output-on-failure -LE slow -j2
