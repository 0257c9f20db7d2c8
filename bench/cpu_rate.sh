#!/usr/bin/env bash
# One-thread throughput from CPU time, for loaded shared machines where wall time measures the
# load: runs a program at two step counts and divides the extra sphere-steps by the extra user
# CPU seconds (so setup, reading and settling do not count).
#   bench/cpu_rate.sh spreadlab|liggghts|lammps SCENE DATAFILE SPHERES [S1 S2]
# LIGGGHTS_SETTLE: steps of the LIGGGHTS clump deck's 1000 g settle (default 40000; it inserts
# its own clumps), run at both step counts and so not counted.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
who=$1 scene=$2 data=$3 n=$4 s1=${5:-50} s2=${6:-450}
spreadlab=${SPREADLAB:-$here/../build/bin/spreadlab}
L=$(awk '/xlo xhi/ {print $2}' "$data")
case $scene in spheres-*) kind=spheres ;; *) kind=clumps ;; esac
run() {
  case $who in
    spreadlab) "$spreadlab" bench --scene "$scene" --threads 1 --steps "$1" --warmup 0 --json ;;
    liggghts) liggghts -in "$here/peers/liggghts_$kind.in" -var data "$data" -var L "$L" -var steps "$1" -var settle "${LIGGGHTS_SETTLE:-40000}" -log none ;;
    lammps) lmp -in "$here/peers/lammps_$kind.in" -var data "$data" -var L "$L" -var steps "$1" -log none ;;
  esac
}
u() { /usr/bin/time -f "%U" -o "$tmp" bash -c "$(declare -f run); who=$who scene=$scene data=$data L=$L kind=$kind here=$here spreadlab=$spreadlab; run $1" >/dev/null 2>&1; cat "$tmp"; }
tmp=$(mktemp)
a=$(u "$s1"); b=$(u "$s2")
rm -f "$tmp"
awk -v a="$a" -v b="$b" -v n="$n" -v s1="$s1" -v s2="$s2" -v w="$who" \
  'BEGIN { printf "%s %s: %.4g sphere-steps per CPU second (%.2f s for %d more steps)\n", w, "'"$scene"'", n*(s2-s1)/(b-a), b-a, s2-s1 }'
