#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ with clang, AddressSanitizer and
# UndefinedBehaviorSanitizer into build-fuzz/, writes their seed corpora and
# runs each for SECONDS (default 60), all at once. A crash, a leak, a
# sanitizer report or a timeout fails the script and leaves the input in
# build-fuzz/findings/. docs/fuzzing.md says how to run them longer.
#   usage: scripts/fuzz.sh [SECONDS]
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"

packages=(clang libclang-rt-14-dev libomp-dev)
scripts/install-missing.sh fuzz "${packages[@]}"

targets=(model_loader pth_reader map_png map_server observation weights_manifest)
CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=Release -DARIADNE_FUZZ=ON \
  -DARIADNE_SANITIZE=address,undefined,fuzzer-no-link -DARIADNE_NATIVE=OFF \
  -DARIADNE_BUILD_TESTS=OFF -DARIADNE_BUILD_BENCH=OFF > /dev/null
cmake --build build-fuzz -j"${ARIADNE_JOBS:-2}" --target ariadne_fuzz_seeds \
  "${targets[@]/#/ariadne_fuzz_}"

rm -rf build-fuzz/seeds
build-fuzz/bin/ariadne_fuzz_seeds build-fuzz/seeds
mkdir -p build-fuzz/findings build-fuzz/corpus
run() {
  local name=$1
  mkdir -p "build-fuzz/corpus/$name"
  # New inputs go to corpus/NAME (kept between runs); crashes to findings/.
  build-fuzz/bin/ariadne_fuzz_"$name" "build-fuzz/corpus/$name" "build-fuzz/seeds/$name" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=8192 \
    -artifact_prefix="build-fuzz/findings/$name-" -print_final_stats=1 \
    > "build-fuzz/$name.log" 2>&1
}
# All at once: on 2 cores each gets half of one for SECONDS of wall time.
status=0
pids=()
for name in "${targets[@]}"; do
  run "$name" & pids+=($!)
done
for pid in "${pids[@]}"; do wait "$pid" || status=1; done
for name in "${targets[@]}"; do
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "build-fuzz/$name.log" | grep -o '[0-9]*$' || echo "?")
  cov=$(grep -o 'cov: [0-9]*' "build-fuzz/$name.log" | tail -1 || true)
  echo "fuzz: $name: $runs runs, $cov"
done
if [ $status -ne 0 ]; then
  echo "fuzz: a target failed; its log is build-fuzz/NAME.log, the input in build-fuzz/findings/" >&2
  # The report itself, so a CI log shows the cause without the build folder.
  for log in $(grep -l -E "ERROR|SUMMARY|crash|deadly" build-fuzz/*.log || true); do
    echo "--- $log" >&2
    grep -E -A3 "ERROR|runtime error|SUMMARY|Base64|deadly" "$log" | head -40 >&2
  done
fi
exit $status
