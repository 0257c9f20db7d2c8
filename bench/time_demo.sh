#!/bin/bash
# The spreading case timed in alternated turns: the README's demo (assets/scenes/demo.toml) with
# a 10 D layer (80,802 steps; its bed cached after a first run), each labelled binary in turn on
# each thread count, REPS turns; prints "label threads wall-seconds state-hash" per run and the
# cores' ping-pong time before each turn (core_pingpong: the machine's 2-thread state,
# docs/performance.md, session 21). Compare within a turn; quote medians.
#   THREADS="2 1" REPS=3 PINGPONG=<build>/bin/core_pingpong bench/time_demo.sh \
#     LABEL='BINARY [EXTRA RUN ARGS]' ...
# e.g.  old=/tmp/old/spreadlab new=build/bin/spreadlab 'nobal=build/bin/spreadlab --set run.balance_threads=false'
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
if [ $# -eq 0 ]; then
  echo "$0: no LABEL='BINARY [ARGS]' given" >&2
  exit 2
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
for rep in $(seq "${REPS:-3}"); do
  if [ -n "${PINGPONG:-}" ]; then "$PINGPONG"; fi
  for t in ${THREADS:-2 1}; do
    for spec in "$@"; do
      label=${spec%%=*} cmd=${spec#*=}
      read -r -a argv <<<"$cmd"
      rm -rf "$out/run"
      if ! "${argv[0]}" run "$root/assets/scenes/demo.toml" --set run.layer_length_over_D=10 "${argv[@]:1}" \
          --threads "$t" --quiet --out "$out/run" >"$out/log" 2>&1; then
        echo "$label $t failed: $(tail -1 "$out/log")"
        continue
      fi
      python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(sys.argv[2], sys.argv[3], round(d['wall_seconds'], 2), d['state_hash'])" \
        "$out/run/summary.json" "$label" "$t"
    done
  done
done
