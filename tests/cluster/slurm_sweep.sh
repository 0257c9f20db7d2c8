#!/usr/bin/env bash
# `spreadlab sweep --scheduler slurm` against the test cluster of slurm_up.sh (SLURM_CONF set
# by CTest): a 4-run sweep of the CI scene (run.seed=1..4, shrunk as in tests/cli so that the
# 8 runs take about a minute on 2 cores) with the local scheduler, then the same sweep as a
# Slurm job array with --no-wait, one still-pending task cancelled (it must be resubmitted),
# and `sweep --collect`. Checks: every run done, the collected state hashes equal the local
# ones, the cross-run analyses written, the resubmission reported.
#   tests/cluster/slurm_sweep.sh SPREADLAB SOURCE_DIR
set -u
EXE=$(realpath "$1")
SRC=$(realpath "$2")
if ! sinfo -h >/dev/null 2>&1; then
  echo "slurm_sweep: no Slurm cluster (SLURM_CONF=${SLURM_CONF:-unset}); cluster_slurm_up starts it" >&2
  [ "${SPREADLAB_SKIP_SLURM:-0}" = 1 ] && exit 77
  exit 1
fi
WORK=$(mktemp -d "${TMPDIR:-/tmp}/spreadlab-slurm-sweep.XXXXXX")
chmod 755 "$WORK"
trap '[ "${CLUSTER_KEEP:-0}" = 1 ] && echo "kept $WORK" || rm -rf "$WORK"' EXIT
cd "$WORK" || exit 1
FAIL=0
ok() { echo "ok   $1"; }
bad() { FAIL=1; echo "FAIL $1"; [ -n "${2:-}" ] && echo "     $2"; }
CI="$SRC/assets/scenes/ci.toml"
ARGS=(--set-list run.seed=1,2,3,4 --set powder.clumps=80 --set run.layer_length_over_D=6
      --set run.analysis_length_over_D=4 --threads-per-run 1)
hashes() { python3 -c 'import json,sys; m=json.load(open(sys.argv[1])); print(" ".join(r["name"]+"="+r["state_hash"]+":"+r["status"] for r in m["runs"]))' "$1"; }

T0=$SECONDS
if "$EXE" sweep "$CI" "${ARGS[@]}" --jobs 2 --out local >local.log 2>&1; then
  ok "local sweep: 4 runs ($((SECONDS - T0)) s)"
else
  bad "local sweep" "$(tail -3 local.log | tr '\n' '|')"
fi

T0=$SECONDS
if "$EXE" sweep "$CI" "${ARGS[@]}" --scheduler slurm --partition ci --poll 1 --no-wait --out slurm >submit.log 2>&1 &&
   grep -q "submitted job array" submit.log && grep -q '"submitted"' slurm/sweep.json; then
  ok "slurm sweep --no-wait: submitted and returned ($((SECONDS - T0)) s): $(grep 'submitted job' submit.log)"
else
  bad "slurm sweep --no-wait" "$(tail -3 submit.log | tr '\n' '|')"
fi
JOB=$(python3 -c 'import json; print(next(iter(json.load(open("slurm/slurm/state.json")).values()))["job"])' 2>/dev/null)
T0=$SECONDS
"$EXE" sweep --collect slurm >collect.log 2>&1 &
PID=$!
# 2 CPUs, 1 per task: tasks 2 and 3 wait. Once --collect is waiting, cancel task 3 while it is
# still pending: it leaves the queue without a result and must be resubmitted.
for _ in $(seq 1 50); do grep -q "still queued from before" collect.log && break; sleep 0.1; done
CANCELLED=0
if [ -n "$JOB" ] && squeue -h -r -j "$JOB" -o '%K %t' | grep -q '^3 PD'; then
  scancel "${JOB}_3" && CANCELLED=1 && ok "cancelled the pending task ${JOB}_3"
else
  echo "note: task 3 of job $JOB was no longer pending; the resubmission is not exercised"
fi
if wait $PID; then
  ok "sweep --collect ($((SECONDS - T0)) s)"
else
  bad "sweep --collect" "$(tail -5 collect.log | tr '\n' '|')"
fi
if [ "$CANCELLED" = 1 ]; then
  if grep -q "run.seed=4 failed (ended without a result); resubmitting" collect.log &&
     grep -q "run.seed=4 finished.*after 2 submissions" collect.log; then
    ok "the cancelled task was resubmitted and finished"
  else
    bad "cancelled task resubmitted" "$(tr '\n' '|' <collect.log | tail -c 600)"
  fi
fi
L=$(hashes local/sweep.json); S=$(hashes slurm/sweep.json)
if [ -n "$L" ] && [ "$L" = "$S" ] && ! grep -q ':failed' <<<"$L" && [ "$(grep -o ':done' <<<"$S" | wc -l)" = 4 ]; then
  ok "slurm results equal the local scheduler's: $S"
else
  bad "same state hashes" "local: $L | slurm: $S"
fi
if [ -s slurm/sweep_summary.json ] && [ -s "slurm/run.seed=3/analysis/summary.json" ] && ls slurm/slurm/out/*.out >/dev/null 2>&1; then
  ok "cross-run analyses and per-task Slurm output written"
else
  bad "cross-run analyses" "$(ls slurm slurm/slurm 2>&1 | tr '\n' ' ')"
fi
exit $FAIL
