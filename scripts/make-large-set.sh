#!/usr/bin/env bash
# Writes the fixed large evaluation set beside the dev maps: generated complex
# floors at 4, 9 and 16 times the paper's 640 x 480 area, COUNT per size
# (default 20), seeds 1 .. COUNT, into OUT/x4, OUT/x9 and OUT/x16. The same
# COUNT gives the same maps on every machine (sim/map_generator.h).
#   usage: scripts/make-large-set.sh OUT [COUNT]
#   then:  build/bin/ariadne-eval --maps OUT/x4 --planner nearest,utility10,...
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:?usage: scripts/make-large-set.sh OUT [COUNT]}"
count="${2:-20}"
for size in x4:1280:960 x9:1920:1440 x16:2560:1920; do
  IFS=: read -r name width height <<< "$size"
  build/bin/ariadne-mapgen --level complex --seed 1 --count "$count" --width "$width" \
    --height "$height" --out "$out/$name" > /dev/null
done
echo "large set: $count maps each in $out/x4, $out/x9, $out/x16"
