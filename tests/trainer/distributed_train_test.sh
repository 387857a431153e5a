#!/usr/bin/env bash
# ariadne-train under mpirun on this machine: the smoke configuration with a
# learner and two collector ranks, end to end (a valid model, episodes of
# both collectors in the log); then a run whose collector is killed with
# SIGKILL, which ends the job, resumed from its checkpoint under a new mpirun.
#   usage: distributed_train_test.sh BIN_DIR
set -euo pipefail
bin="$1"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$work"
# CI runs as root, where OpenMPI refuses to start unless told; one node, so
# shared memory and loopback only, and no single-copy mechanism a container may forbid.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_btl=self,vader OMPI_MCA_btl_vader_single_copy_mechanism=none
export OMPI_MCA_oob_tcp_if_include=lo OMPI_MCA_rmaps_base_oversubscribe=1
train=(mpirun -np 3 "$bin/ariadne-train" --config smoke --train-maps '' --eval-maps '')
fail() { echo "distributed_train_test: $*" >&2; exit 1; }
# Column 17 of the log is the rank that collected a row's episode.
ranks_in_log() { awk -F, '$1 == "train" { print $17 }' "$1" | sort -u | tr '\n' ' '; }

"${train[@]}" --max-episodes 8 --out m.ariadne > run.txt 2>&1 || { cat run.txt; fail "the run failed"; }
"$bin/ariadne-model" validate m.ariadne > /dev/null || fail "the model is not valid"
[ "$(ranks_in_log m.csv)" = "1 2 " ] || fail "the log's ranks are '$(ranks_in_log m.csv)', not '1 2 '"
grep -q "collected dec/s by rank 0: 0, 1: [0-9]*, 2: [0-9]* | .* | 0 messages dropped" run.txt &&
  grep -q "collector ranks: [0-9]* episodes (.*), .*, 0 messages dropped" run.txt ||
  { cat run.txt; fail "no per-rank progress line"; }
echo "distributed_train_test: 8 episodes from ranks $(ranks_in_log m.csv)"

"${train[@]}" --hours 1 --checkpoint-every 1 --out k.ariadne > kill.txt 2>&1 &
job=$!
for _ in $(seq 1800); do  # up to 3 minutes: the sanitizer build is slow
  pid=$(sed -n 's/.*rank 1 (pid \([0-9]*\)).*/\1/p' kill.txt)
  [ -n "$pid" ] && [ -f k.ariadne.ckpt ] && [ "$(grep -c '^train,' k.csv || true)" -ge 2 ] && break
  sleep 0.1
done
[ -n "${pid:-}" ] && [ -f k.ariadne.ckpt ] || { cat kill.txt; fail "the run never checkpointed"; }
kill -KILL "$pid"
if wait "$job"; then fail "mpirun went on after its collector was killed"; fi
grep -q "exited on signal 9" kill.txt || { cat kill.txt; fail "mpirun did not name the killed rank"; }
before=$(awk -F, '$1 == "train" { n = $2 } END { print n }' k.csv)
"${train[@]}" --resume k.ariadne.ckpt --max-episodes $((before + 3)) --checkpoint-every 1 \
  --out k.ariadne > resume.txt 2>&1 || { cat resume.txt; fail "the resumed run failed"; }
"$bin/ariadne-model" validate k.ariadne > /dev/null || fail "the resumed model is not valid"
after=$(awk -F, '$1 == "train" { n = $2 } END { print n }' k.csv)
[ "$after" -ge $((before + 3)) ] || fail "the resumed log ends at episode $after"
echo "distributed_train_test: killed at episode $before (checkpointed), resumed to $after"
