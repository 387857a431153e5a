#!/usr/bin/env bash
# Sets up, then explores one map with the shipped model (models/default.ariadne)
# and writes a picture of the run (run.png). With the shared DungeonMaps present
# it uses a real validation map; else a generated one. Extra arguments go to
# ariadne-explore: `--planner utility10` (or any classical planner) in place of
# the model, `--model M.ariadne` for another model file.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
map="../shared/maps/dungeon-dev/img_10007.png"
if [ -f "$map" ]; then
  source_args=(--map "$map")
else
  source_args=(--generate medium --seed 7)
fi
planner_args=(--planner ariadne)
for arg in "$@"; do
  case "$arg" in
    --planner|--planner=*|--actions|--actions=*) planner_args=() ;;
  esac
done
build/bin/ariadne-explore "${source_args[@]}" "${planner_args[@]}" --out run.png --quiet "$@"
echo "demo: wrote run.png"
