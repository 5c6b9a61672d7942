#!/usr/bin/env bash
# Live Slurm test (`make test-slurm`, part of `make test`): starts a single-node cluster
# (tests/slurm/cluster.sh), then
#   (a) submits the smoke sweep as a job array with --submit, waits for it and its collect job,
#       and checks that every job's result exists and ran exactly once;
#   (b) checks the merged tables equal, byte for byte, those of the same sweep run locally, and
#       that a second submission leaves the done jobs out of the array;
#   (c) submits a longer training, stops it part-way with `scancel --signal=TERM`, checks that
#       it checkpointed, requeued itself, resumed from the checkpoint and ended with the result
#       of an uninterrupted local run.
# Stops the daemons it started. Skips (exit 0, with a clear message) where Slurm cannot be
# installed or started.
set -euo pipefail
cd "$(dirname "$0")/../.."
ROOT="$PWD"
BIN="$(realpath "${1:?usage: tests/slurm/test.sh PATH/TO/uav-isac}")"
WAIT_LIMIT_S="${SLURM_TEST_TIMEOUT:-900}"
export SLURM_TEST_DIR="${SLURM_TEST_DIR:-/var/tmp/uav-isac-slurm}"
export SLURM_CONF="$SLURM_TEST_DIR/slurm.conf"
WORK="$(mktemp -d /var/tmp/uav-isac-slurm-test.XXXXXX)"

fail() { echo "FAIL (slurm): $*" >&2; exit 1; }
ok() { echo "ok (slurm): $*"; }

set +e
tests/slurm/cluster.sh start
rc=$?
set -e
if [ "$rc" = 77 ]; then
  echo "SKIPPED: the live Slurm test could not run on this machine (message above)." >&2
  rm -rf "$WORK"
  exit 0
fi
[ "$rc" = 0 ] || fail "could not start the test cluster (exit $rc)"
SUBMITTED=()
cleanup() {
  [ ${#SUBMITTED[@]} -eq 0 ] || scancel "${SUBMITTED[@]}" >/dev/null 2>&1 || true
  tests/slurm/cluster.sh stop || true
  rm -rf "$WORK"
}
trap cleanup EXIT

# Waits until none of the given job ids is queued or running.
wait_jobs() {
  local start=$SECONDS
  while squeue -h -j "$(IFS=,; echo "$*")" 2>/dev/null | grep -q .; do
    [ $((SECONDS - start)) -lt "$WAIT_LIMIT_S" ] || { squeue; fail "jobs $* still queued after ${WAIT_LIMIT_S} s"; }
    sleep 2
  done
}

field() { sed -n "s/^$1=//p" "$2"; }

# ---- (a) and (b): the smoke sweep as an array --------------------------------------------
SMOKE=sweeps/smoke.yaml
"$BIN" sweep "$SMOKE" --profile smoke --results "$WORK/local" --progress never >"$WORK/local.log" 2>&1 \
  || { cat "$WORK/local.log"; fail "local smoke sweep failed"; }
"$BIN" sweep "$SMOKE" --profile smoke --results "$WORK/slurm" --slurm --shards 6 --time 00:10:00 \
  --submit >"$WORK/submit.log" || fail "submission failed: $(cat "$WORK/submit.log")"
cat "$WORK/submit.log"
ARRAY="$(field array_job "$WORK/submit.log")"
COLLECT="$(field collect_job "$WORK/submit.log")"
[ -n "$ARRAY" ] && [ -n "$COLLECT" ] || fail "no job ids printed"
SUBMITTED+=("$ARRAY" "$COLLECT")
wait_jobs "$ARRAY" "$COLLECT"
LOGS="$WORK/slurm/slurm/smoke/logs"
grep -q "missing_jobs=0" "$LOGS"/collect_*.out || { cat "$LOGS"/*; fail "collect reports missing jobs"; }

n_jobs="$("$BIN" sweep "$SMOKE" --profile smoke --results "$WORK/slurm" --dry-run | sed -n 's/^jobs=\([0-9]*\).*/\1/p')"
n_results="$(find "$WORK/slurm/jobs" -maxdepth 1 -name '*.parquet' ! -name '.*' | wc -l)"
[ "$n_results" = "$n_jobs" ] || fail "$n_results results for $n_jobs jobs"
# Every job reported done exactly once over all task logs.
dupes="$(cat "$LOGS"/task_*.out | sed -n 's/.* done .* \([0-9a-f]\{16\}\) (.*/\1/p' | sort | uniq -d)"
n_done="$(cat "$LOGS"/task_*.out | sed -n 's/.* done .* \([0-9a-f]\{16\}\) (.*/\1/p' | sort -u | wc -l)"
[ -z "$dupes" ] || fail "jobs run more than once: $dupes"
[ "$n_done" = "$n_jobs" ] || fail "$n_done of $n_jobs jobs reported done in the task logs"
ok "(a) $n_jobs jobs in $(ls "$LOGS"/task_*.out | wc -l) array tasks, each result exactly once"

for t in "$WORK"/local/smoke*.parquet; do
  cmp "$t" "$WORK/slurm/$(basename "$t")" || fail "$(basename "$t") differs from the local run"
done
ok "(b) merged tables byte-identical to the local run: $(cd "$WORK/local" && ls smoke*.parquet | tr '\n' ' ')"

"$BIN" sweep "$SMOKE" --profile smoke --results "$WORK/slurm" --slurm --shards 6 >"$WORK/again.log"
grep -q "array_tasks=0 pending_jobs=0" "$WORK/again.log" || fail "done jobs not left out: $(cat "$WORK/again.log")"
ok "(b) a second submission leaves every done job out of the array"

# ---- (c): a training stopped by scancel --signal=TERM resumes to the same result ----------
cat >"$WORK/train.yaml" <<'EOF'
name: slurmresume
schemes: [sac]
profiles:
  test: {sac_episodes: 600, a2c_episodes: 10, eval_episodes: 5, seeds: 1, hidden: [64, 64]}
EOF
"$BIN" sweep "$WORK/train.yaml" --profile test --results "$WORK/train-local" --progress never \
  >"$WORK/train-local.log" 2>&1 || { cat "$WORK/train-local.log"; fail "local training sweep failed"; }
"$BIN" sweep "$WORK/train.yaml" --profile test --results "$WORK/train-slurm" --slurm --time 00:30:00 \
  --checkpoint-every 1 --submit >"$WORK/submit2.log" || fail "submission failed"
ARRAY="$(field array_job "$WORK/submit2.log")"
COLLECT="$(field collect_job "$WORK/submit2.log")"
SUBMITTED+=("$ARRAY" "$COLLECT")
start=$SECONDS
until ls "$WORK"/train-slurm/runs/*/checkpoint.safetensors >/dev/null 2>&1; do
  [ $((SECONDS - start)) -lt "$WAIT_LIMIT_S" ] || fail "the training never checkpointed"
  sleep 0.5
done
sleep 3
scancel --signal=TERM "${ARRAY}_0"
LOGS="$WORK/train-slurm/slurm/slurmresume/logs"
start=$SECONDS
until grep -q "sweep exited with 75" "$LOGS"/task_*.out 2>/dev/null; do
  [ $((SECONDS - start)) -lt 120 ] || { cat "$LOGS"/* || true; fail "the task did not stop with code 75 after SIGTERM"; }
  sleep 1
done
# Slurm holds a requeued job back for a while (BeginTime); let it start now.
for _ in $(seq 1 30); do
  if squeue -h -j "$ARRAY" -o '%r' | grep -q BeginTime; then
    scontrol update JobId="${ARRAY}_0" StartTime=now >/dev/null 2>&1 || true
    break
  fi
  sleep 1
done
wait_jobs "$ARRAY" "$COLLECT"
cat "$LOGS"/task_*.out
grep -q "interrupted after episode" "$LOGS"/task_*.out || fail "no checkpoint on SIGTERM"
grep -q "restart 1" "$LOGS"/task_*.out || fail "the task was not requeued"
grep -q "resuming train sac" "$LOGS"/task_*.out || fail "the requeued task did not resume from the checkpoint"
grep -q "missing_jobs=0" "$LOGS"/collect_*.out || fail "collect reports missing jobs after the resume"
if ls "$WORK"/train-slurm/runs/*/checkpoint.safetensors >/dev/null 2>&1; then
  fail "checkpoint left after the run finished"
fi
# Job files also record their run's cost in seconds (metadata `cost_s`, machine-dependent), so
# the comparison is of the merged tables, which hold every job's data: bit for bit, with every
# metadata entry but the commit they were merged at (`uav-isac verify --against`).
"$BIN" verify --results "$WORK/train-local" --against "$WORK/train-slurm" \
  || fail "the merged tables differ from the uninterrupted local run"
ok "(c) stopped at $(grep -o 'interrupted after episode [0-9]*' "$LOGS"/task_*.out | head -1 | grep -o '[0-9]*$') of 600 episodes, requeued, resumed, result bit-identical (verify --against)"
echo "slurm test passed"
