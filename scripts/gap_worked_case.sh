#!/usr/bin/env bash
# The worked case of shared/spec/gap-diagnosis.md, as a user with measurements would run it:
# "real" data made with the pull-off Eq. 4 takes away (cohesion_multiplier 6.3 = 1/0.158) at the
# fast tier, REPEATS seeds (201, 202, ...) at gaps 1.5, 2.5 and 2.0 D; the model is the scene as
# given (multiplier 1); the diagnosis calibrates on 1.5 and 2.5 D and predicts the withheld 2.0 D.
#   bash scripts/gap_worked_case.sh OUTDIR [SPREADLAB [REPEATS [DIAGNOSE OPTIONS...]]]
#   (docs/gap-diagnosis.md, "Worked case"). REPEATS default 4 since session 19: with 2 the
#   data's pair at 1.5 D happened to agree (one degree of freedom per gap) and lay low, and the
#   diagnosis blamed the wrong effect; 3 tie the cause with two others, 4 and 6 name it.
# The model's runs are cached in $SPREADLAB_CACHE/gap (shared with `gap selftest` on ci.toml).
set -euo pipefail
out=${1:?usage: gap_worked_case.sh OUTDIR [SPREADLAB [REPEATS [DIAGNOSE OPTIONS...]]]}
sl=${2:-spreadlab}
repeats=${3:-4}
shift $(( $# < 3 ? $# : 3 ))
seeds=$(seq 201 $((200 + repeats)))
here=$(cd "$(dirname "$0")/.." && pwd)
scene=$here/assets/scenes/ci.toml
# the fast tier (engine/gap/simulator.cpp apply_fidelity), spelled out for plain `spreadlab run`
fast=(--set powder.clumps=150 --set run.layer_length_over_D=10 --set run.analysis_length_over_D=8
      --set domain.length_over_D=40 --set domain.width_over_D=5 --set bed.heap_length_over_D=4
      --set output.checkpoint_minutes=1000 --set output.snapshot_interval_over_t0=1000)
mkdir -p "$out/real"
runs=()
for gap in 1.5 2.5 2.0; do
  for seed in $seeds; do
    d=$out/real/g${gap}_s$seed
    runs+=("$d")
    [ -f "$d/summary.json" ] && continue
    "$sl" run "$scene" "${fast[@]}" --set material.cohesion_multiplier=6.3 --set blade.gap_over_D=$gap \
      --set run.seed=$seed --out "$d" > "$out/real/g${gap}_s$seed.log" 2>&1 &
    # two at a time (2 cores)
    while [ "$(jobs -rp | wc -l)" -ge 2 ]; do wait -n; done
  done
done
wait
for d in "${runs[@]}"; do
  [ -f "$d/summary.json" ] || { echo "gap_worked_case: $d did not finish (see $d.log)" >&2; exit 1; }
done
"$sl" gap observe "${runs[@]}" --pool-spread --out "$out/obs.json"
"$sl" gap diagnose --real "$out/obs.json" --scene "$scene" --fidelity fast --jobs 2 \
  --withhold gap_over_D=2.0 "$@" --out "$out/diag"
