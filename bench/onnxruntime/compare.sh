#!/bin/sh
# Our policy forward pass against ONNX Runtime's on the published network, one
# thread each, in one run (bench/RESULTS.md records the figures). Not part of
# CI, which must not depend on npm.
#
# usage: bench/onnxruntime/compare.sh [BUILD_DIR]   (default: build)
#
# Needs Debian's PyTorch (apt-get install python3-torch: the export) and npm
# (onnxruntime-node goes into $WORK, default /tmp/ariadne-onnxruntime; its
# CPU binaries ship in the package, so --ignore-scripts).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=${1:-$root/build}
fixtures=$root/../shared/fixtures/reference
work=${WORK:-/tmp/ariadne-onnxruntime}
mkdir -p "$work"

# Debian's interpreter, which has python3-torch, whatever python3 the PATH finds first.
/usr/bin/python3 "$here/export_published_policy.py" "$fixtures" "$work/policy.onnx"
if [ ! -d "$work/node_modules/onnxruntime-node" ]; then
  (cd "$work" && npm install --silent --ignore-scripts onnxruntime-node)
fi
lscpu | grep 'Model name'
NODE_PATH="$work/node_modules" node "$here/time_onnxruntime.js" "$work/policy.onnx" 100 360
"$build/bin/ariadne-bench" --benchmark_filter='BM_PolicyForward/(100|360)$|BM_PolicyForwardOfType' \
  --benchmark_repetitions=5 --benchmark_report_aggregates_only=true 2>&1 | grep -E '_median'
