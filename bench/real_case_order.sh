#!/bin/bash
# The real case's throughput in the settled and the Morton clump order (docs/performance.md,
# session 7): the same paper-lite 2.0 D run from the cached bed, stopped by SIGTERM after
# SECONDS_PER_RUN (it checkpoints and prints the step it reached), alternately, REPEATS times.
#   bench/real_case_order.sh      (env: SPREADLAB=build/bin/spreadlab, OUT, SECONDS_PER_RUN=150,
#                                  REPEATS=2, SPREADLAB_CACHE: the bed cache as for spreadlab run)
# Pour the bed first (one full `spreadlab run` of the scene), or the first run spends its time
# pouring.
set -u
cd "$(dirname "$0")/.."
EXE=${SPREADLAB:-build/bin/spreadlab}
OUT=${OUT:-/tmp/spreadlab-order-ab}
rm -rf "$OUT" && mkdir -p "$OUT"
for rep in $(seq "${REPEATS:-2}"); do
  for order in false true; do
    log="$OUT/spatial_order=$order-$rep.log"
    timeout -s TERM "${SECONDS_PER_RUN:-150}" "$EXE" run assets/scenes/paper-lite.toml --set blade.gap_over_D=2.0 \
      --set run.spatial_order=$order --threads 2 --out "$OUT/run-$order-$rep" >"$log" 2>&1
    echo "run.spatial_order=$order, turn $rep: $(grep -oE 'interrupted at step [0-9]+' "$log" || echo 'no step (see $log)')"
  done
done
