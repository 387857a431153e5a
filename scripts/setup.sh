#!/usr/bin/env bash
# Installs the Debian packages ariadne builds with (only those missing), then
# configures and builds into ./build. Safe to run again.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake pkg-config
  libeigen3-dev libflatbuffers-dev flatbuffers-compiler
  libopencv-dev nlohmann-json3-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev
  libopenmpi-dev openmpi-bin
)
scripts/install-missing.sh setup "${packages[@]}"

build_type="${ARIADNE_BUILD_TYPE:-Release}"
cmake -S . -B build -DCMAKE_BUILD_TYPE="$build_type" > /dev/null
cmake --build build -j"${ARIADNE_JOBS:-2}"
