#!/usr/bin/env bash
# The closed-loop test of ariadne_node: a rosmaster of its own on
# the loopback address, the node, and ariadne_ros_replay feeding it dev maps'
# beliefs at 0.1 m a cell and driving the robot to every waypoint. Passes when
# the node says done on every map with a trajectory within 2 % of
# ariadne-explore's with the same planner on the same map (the training done
# rule: done when no node sees a frontier, as the node decides), and answers
# the replay's bad messages (first two runs) with error statuses without dying.
# The first run starts the node through roslaunch and the launch file and
# takes the pose from TF; the second takes it from odometry.
# Then a real floor of ../shared/maps/real larger than the paper's window, at
# its own resolution and origin (below), when it is there.
#   usage: ros_closed_loop_test.sh BIN_DIR ROS_PACKAGE_DIR SHARED_DIR [PLANNER:MAP ...]
# Exit 77 (skipped) without the dev maps.
set -euo pipefail
bin=$1
package=$2
shared=${ARIADNE_SHARED_DIR:-$3}  # The environment wins, as for the other tests (tests/test_paths.h).
shift 3
dev="$shared/maps/dungeon-dev"
if [ ! -d "$dev" ]; then
  echo "SKIP: $dev is missing (the closed-loop test replays dev maps)"
  exit 77
fi
runs=("$@")
models="$(cd "$(dirname "$0")/../../models" && pwd)"
[ ${#runs[@]} -gt 0 ] || runs=(utility10:img_10000 utility10:img_10001 ariadne:img_10002 ariadne:img_10003)

work=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT

port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI="http://127.0.0.1:$port" ROS_IP=127.0.0.1 ROS_HOME="$work/ros" ROS_LOG_DIR="$work/log"
export ROS_PACKAGE_PATH="$package${ROS_PACKAGE_PATH:+:$ROS_PACKAGE_PATH}"
rosmaster --core -p "$port" > "$work/master.log" 2>&1 &
pids+=($!)
python3 - "$ROS_MASTER_URI" <<'PY'
import sys, time, xmlrpc.client
for _ in range(200):
    try:
        xmlrpc.client.ServerProxy(sys.argv[1]).getSystemState("/test")
        sys.exit(0)
    except OSError:
        time.sleep(0.05)
sys.exit("rosmaster did not start")
PY

failed=0
index=0
for run in "${runs[@]}"; do
  planner=${run%%:*}
  map="$dev/${run#*:}.png"
  expected=$("$bin/ariadne-explore" --map "$map" --planner "$planner" --done-rule train \
    --max-steps 100000 --out "$work/explore.png" --quiet | sed -n 's/^trajectory length: //p')
  extra=()
  if [ $index -eq 0 ]; then
    roslaunch ariadne ariadne.launch planner:="$planner" sensor_range:=8.0 > "$work/node.log" 2>&1 &
    extra=(--bad-messages)
  elif [ $index -eq 1 ]; then
    "$bin/ariadne_node" __name:=ariadne_node _planner:="$planner" _sensor_range:=8.0 \
      _odom_topic:=odom > "$work/node.log" 2>&1 &
    extra=(--bad-messages --odom)
  else
    "$bin/ariadne_node" __name:=ariadne_node _planner:="$planner" _sensor_range:=8.0 \
      > "$work/node.log" 2>&1 &
  fi
  node=$!
  pids+=($node)
  index=$((index + 1))
  # The world's graph is the one the node plans on: the shipped model's for ariadne.
  [ "$planner" = ariadne ] && extra+=(--model "$models/default.ariadne")
  if ! "$bin/ariadne_ros_replay" --map "$map" --resolution 0.1 --timeout 300 "${extra[@]}" \
      > "$work/replay.log" 2>&1; then
    echo "FAIL $run: the replay failed"
    cat "$work/replay.log"
    tail -20 "$work/node.log"
    failed=1
  elif ! kill -0 "$node" 2>/dev/null; then
    echo "FAIL $run: ariadne_node died"
    tail -20 "$work/node.log"
    failed=1
  else
    cat "$work/replay.log"
    length=$(sed -n 's/^replay: steps [0-9]* length \([0-9.]*\).*/\1/p' "$work/replay.log")
    if python3 -c "import sys; a, b = float(sys.argv[1]), float(sys.argv[2]); sys.exit(abs(a - b) > 0.02 * b)" \
        "$length" "$expected"; then
      echo "ok   $run: trajectory $length through ariadne_node, $expected in ariadne-explore"
    else
      echo "FAIL $run: trajectory $length through ariadne_node, $expected in ariadne-explore (over 2 %)"
      failed=1
    fi
  fi
  kill "$node" 2>/dev/null || true
  wait "$node" 2>/dev/null || true
done

# A robot's own floor past the paper's window (692 x 836 cells at its 0.05 m,
# a 4 m lidar, origin (-20.8, -30.7)), twice: the shipped scale-free model
# plans the whole floor itself from the first map, and the published-setting
# model outgrows its window, says so, and its large-map planner takes over.
# Each ends done, every waypoint a free cell reached along a clear line,
# knowing no less of the floor than ariadne-explore with the planner that
# finished it (one point of slack: the node plans on its own graph, not the
# world's); the scale-free model's trajectory within 2 % of ariadne-explore's,
# as its whole-map window lies on the floor's lattice.
#   run_floor LABEL EXPLORE_PLANNER EXPECT_FALLBACK NODE_PARAM...
run_floor() {
  local label=$1 explore_planner=$2 expect_fallback=$3
  shift 3
  "$bin/ariadne-explore" --map "$floor" --cell-size 0.05 --planner "$explore_planner" \
    --done-rule train --max-steps 100000 --out "$work/explore.png" --quiet > "$work/explore.log"
  local expected share min_share length node
  expected=$(sed -n 's/^trajectory length: //p' "$work/explore.log")
  # The share ariadne-explore knows at its done, less one point (another graph).
  share=$(sed -n 's/^explored: \([0-9.]*\) %.*/\1/p' "$work/explore.log")
  min_share=$(python3 -c "import sys; print(float(sys.argv[1]) / 100 - 0.01)" "$share")
  "$bin/ariadne_node" __name:=ariadne_node _sensor_range:=4.0 "$@" > "$work/node.log" 2>&1 &
  node=$!
  pids+=($node)
  if ! "$bin/ariadne_ros_replay" --map "$floor" --timeout 300 --min-explored "$min_share" \
      > "$work/replay.log" 2>&1; then
    echo "FAIL $label: the replay failed"
    cat "$work/replay.log"
    tail -20 "$work/node.log"
    failed=1
  else
    cat "$work/replay.log"
    length=$(sed -n 's/^replay: steps [0-9]* length \([0-9.]*\).*/\1/p' "$work/replay.log")
    echo "ok   $label: trajectory $length through ariadne_node, $expected in ariadne-explore"
    # Without a fallback the node's graph is ariadne-explore's (the window on the lattice).
    if [ "$expect_fallback" = no ] && python3 -c "import sys; a, b = float(sys.argv[1]), float(sys.argv[2]); sys.exit(abs(a - b) <= 0.02 * b)" \
        "$length" "$expected"; then
      echo "FAIL $label: trajectory over 2 % from ariadne-explore's"
      failed=1
    fi
    if grep -q "outgrew" "$work/node.log"; then
      [ "$expect_fallback" = yes ] ||
        { echo "FAIL $label: the scale-free model fell back to large_map_planner"; failed=1; }
    else
      [ "$expect_fallback" = no ] ||
        { echo "FAIL $label: the node did not say the map outgrew the model's window"; failed=1; }
    fi
  fi
  kill "$node" 2>/dev/null || true
  wait "$node" 2>/dev/null || true
}
floor="$shared/maps/real/levine_lobby.yaml"
if [ -f "$floor" ]; then
  run_floor "levine_lobby, shipped model" ariadne no
  run_floor "levine_lobby, published-setting model" utility25 yes \
    _model:="$models/published-setting.ariadne"
else
  echo "skip the real floor: $floor is missing"
fi
exit $failed
