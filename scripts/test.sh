#!/usr/bin/env bash
# Sets up, builds and runs the test suite (slow tests excluded; run them with
# `ctest --test-dir build -L slow`).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
ctest --test-dir build --output-on-failure -LE slow -j2
