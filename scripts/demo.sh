#!/usr/bin/env bash
# Sets up, then explores one map and writes a picture of the run (run.png).
# With the shared DungeonMaps present it uses a real validation map; else a
# generated one. Extra arguments go to ariadne-explore.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
map="../shared/maps/dungeon-dev/img_10007.png"
if [ -f "$map" ]; then
  source_args=(--map "$map")
else
  source_args=(--generate medium --seed 7)
fi
build/bin/ariadne-explore "${source_args[@]}" --out run.png --quiet "$@"
echo "demo: wrote run.png"
