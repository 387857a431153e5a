#!/usr/bin/env bash
# Builds everything with AddressSanitizer and UndefinedBehaviorSanitizer into
# build-sanitize/ and runs the test suite there (slow tests excluded). Run
# scripts/setup.sh (or scripts/test.sh) first for the packages.
set -euo pipefail
cd "$(dirname "$0")/.."
# -O1, the level the sanitizers' authors advise: it compiles the Eigen-heavy
# trainer in under half the time of -O3 (117 s against 52 s for
# trainer/trainable_network.cc), which keeps CI within its time. The ROS node
# is left out: its core and map adapter are in the sanitized unit tests, and
# roscpp's own allocations at exit would be leak reports of code not ours.
cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE="-O1 -DNDEBUG" \
  -DCMAKE_C_FLAGS_RELEASE="-O1 -DNDEBUG" -DARIADNE_SANITIZE=address,undefined \
  -DARIADNE_BUILD_BENCH=OFF -DARIADNE_BUILD_ROS=OFF > /dev/null
cmake --build build-sanitize -j"${ARIADNE_JOBS:-2}"
# Leaks are errors too; a failed check stops the process (no recovery).
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
ctest --test-dir build-sanitize --output-on-failure -LE slow -j2
