#!/usr/bin/env bash
# The LAMMPS round trip of issue 11, against Debian's `lmp` (GRANULAR + RIGID) and Open MPI:
#   tests/lammps/lammps_roundtrip.sh [SPREADLAB] [SOURCE_DIR]
# For each seed of a small CI variant: `spreadlab run` (the reference), `spreadlab export lammps`
# (the same poured bed, from the bed cache), `mpirun -np 2 lmp -in in.spreadlab`, `spreadlab
# import lammps`, `spreadlab analyze` on both run directories. Checks: LAMMPS finishes, the import
# covers the whole run (engine "lammps", the blade reaches the end), and the mean deposited volume
# (analysis/deposit.csv) of the LAMMPS runs agrees with spreadlab's within the seed-to-seed spread
# (docs/lammps.md says how close, and why they differ).
# Without lmp or mpirun this test FAILS, unless SPREADLAB_SKIP_LAMMPS=1 (then exit 77: skipped).
# Environment: SPREADLAB_CACHE (bed cache; default a folder under the work dir), LAMMPS_SEEDS
# (default "1 2 3"), LAMMPS_KEEP=1 keeps the work dir.
set -u
EXE=$(realpath "${1:-build/bin/spreadlab}")
SRC=$(realpath "${2:-$(dirname "$0")/../..}")
missing=""
for t in lmp mpirun; do command -v "$t" >/dev/null 2>&1 || missing="$missing $t"; done
if [ -n "$missing" ]; then
  if [ "${SPREADLAB_SKIP_LAMMPS:-0}" = 1 ]; then
    echo "SKIP: not on PATH:$missing (SPREADLAB_SKIP_LAMMPS=1)"
    exit 77
  fi
  echo "FAIL: not on PATH:$missing (Debian: apt-get install lammps openmpi-bin; or SPREADLAB_SKIP_LAMMPS=1 to skip)" >&2
  exit 1
fi
WORK=$(mktemp -d "${TMPDIR:-/tmp}/spreadlab-lammps.XXXXXX")
export SPREADLAB_CACHE=${SPREADLAB_CACHE:-$WORK/cache}
cleanup() { [ "${LAMMPS_KEEP:-0}" = 1 ] && echo "work dir kept: $WORK" || rm -rf "$WORK"; }
trap cleanup EXIT
cd "$WORK" || exit 1

CI="$SRC/assets/scenes/ci.toml"
# The CI variant: 80 clumps in an 8 D heap, a 6 D layer (4 D analysed), a 24 D domain.
SMALL=(--set powder.clumps=80 --set bed.heap_length_over_D=8 --set domain.length_over_D=24
       --set run.layer_length_over_D=6 --set run.analysis_length_over_D=4)
FAIL=0
bad() { FAIL=$((FAIL + 1)); echo "FAIL $1"; }
deposit() {  # deposited volume (m^3) from RUNDIR/analysis/deposit.csv
  awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "deposited_volume_m3") c = i; next }
           c && NR == 2 { print $c }' "$1/analysis/deposit.csv" 2>/dev/null
}
S_VOLS=()
L_VOLS=()
for seed in ${LAMMPS_SEEDS:-1 2 3}; do
  SET=("${SMALL[@]}" --set run.seed="$seed")
  t0=$SECONDS
  if ! "$EXE" run "$CI" "${SET[@]}" --threads 2 --quiet --out "s$seed" >"s$seed.log" 2>&1; then
    bad "seed $seed: spreadlab run: $(tail -1 "s$seed.log")"; continue
  fi
  t1=$SECONDS
  if ! "$EXE" export lammps "$CI" "${SET[@]}" --out "deck$seed" >"export$seed.log" 2>&1; then
    bad "seed $seed: export: $(tail -1 "export$seed.log")"; continue
  fi
  # yield instead of busy-polling while waiting: the CI cores are shared with the other tests
  if ! (cd "deck$seed" && OMPI_MCA_mpi_yield_when_idle=1 mpirun --allow-run-as-root --oversubscribe -np 2 lmp -in in.spreadlab -screen none \
        >"$WORK/lmp$seed.log" 2>&1); then
    bad "seed $seed: LAMMPS: $(grep -m1 -E 'ERROR' "deck$seed/log.lammps" "lmp$seed.log" 2>/dev/null | head -1)"; continue
  fi
  t2=$SECONDS
  if ! "$EXE" import lammps "deck$seed" --scene "$CI" "${SET[@]}" --out "l$seed" >"import$seed.log" 2>&1; then
    bad "seed $seed: import: $(tail -1 "import$seed.log")"; continue
  fi
  for d in "s$seed" "l$seed"; do
    "$EXE" analyze "$d" >"$d-analyze.log" 2>&1 || bad "seed $seed: analyze $d: $(tail -1 "$d-analyze.log")"
  done
  grep -q '"engine": "lammps"' "l$seed/summary.json" || bad "seed $seed: imported summary.json lacks engine lammps"
  sv=$(deposit "s$seed")
  lv=$(deposit "l$seed")
  if [ -z "$sv" ] || [ -z "$lv" ]; then bad "seed $seed: no deposited volume (spreadlab '$sv', lammps '$lv')"; continue; fi
  S_VOLS+=("$sv")
  L_VOLS+=("$lv")
  echo "seed $seed: deposited volume spreadlab $sv m^3, lammps $lv m^3 (spreadlab $((t1 - t0)) s, export + LAMMPS $((t2 - t1)) s)"
done
n=${#S_VOLS[@]}
if [ "$n" -ge 2 ]; then
  # mean and sample standard deviation of each engine's volumes; agreement: the difference of
  # the means within 2 x the seed-to-seed standard deviation of spreadlab's runs (at least 5 %
  # of its mean: with 3 seeds the sd itself is uncertain).
  if ! awk -v s="${S_VOLS[*]}" -v l="${L_VOLS[*]}" 'BEGIN {
      n = split(s, a, " "); split(l, b, " ")
      for (i = 1; i <= n; i++) { ms += a[i]; ml += b[i] }
      ms /= n; ml /= n
      for (i = 1; i <= n; i++) { vs += (a[i] - ms)^2; vl += (b[i] - ml)^2 }
      sd = sqrt(vs / (n - 1)); sdl = sqrt(vl / (n - 1))
      tol = 2 * sd; if (tol < 0.05 * ms) tol = 0.05 * ms
      d = ml - ms
      printf "mean deposited volume: spreadlab %.4g m^3 (sd %.2g, %.1f %%), lammps %.4g m^3 (sd %.2g); difference %+.1f %% (tolerance %.1f %%)\n",
             ms, sd, 100 * sd / ms, ml, sdl, 100 * d / ms, 100 * tol / ms
      exit (ml > 0 && (d < 0 ? -d : d) <= tol) ? 0 : 1 }'; then
    bad "the LAMMPS runs' mean deposited volume is outside spreadlab's seed-to-seed spread"
  fi
else
  bad "fewer than 2 seeds finished"
fi
[ "$FAIL" = 0 ] && echo "lammps round trip: ok" || echo "lammps round trip: $FAIL failure(s)"
[ "$FAIL" = 0 ]
