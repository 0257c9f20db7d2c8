#!/usr/bin/env bash
# Runs spreadlab and the peers (LIGGGHTS-PUBLIC 3.8.0, LAMMPS 2022; Debian packages) on the
# same bench systems, alternately, several repeats, at 1 and 2 threads/ranks, and prints the
# medians and the ratios (docs/performance.md).
#   bench/run_peers.sh [--spreadlab PATH] [--repeats N] [--steps S] [--scenes "spheres-20k clumps-3"]
# Installs the peers when missing (apt-get install -y liggghts lammps; needs root).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
spreadlab=${SPREADLAB:-$here/../build/bin/spreadlab}
repeats=3
steps=2000
scenes="spheres-20k clumps-3"
threads_list="1 2"
while [ $# -gt 0 ]; do
  case "$1" in
    --spreadlab) spreadlab=$2; shift 2 ;;
    --repeats) repeats=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --scenes) scenes=$2; shift 2 ;;
    --threads) threads_list=$2; shift 2 ;;
    *) echo "usage: $0 [--spreadlab PATH] [--repeats N] [--steps S] [--scenes LIST] [--threads LIST]" >&2; exit 2 ;;
  esac
done
if ! command -v liggghts >/dev/null || ! command -v lmp >/dev/null; then
  echo "installing the peers: apt-get install -y liggghts lammps" >&2
  DEBIAN_FRONTEND=noninteractive apt-get install -y liggghts lammps >&2
fi
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
mpi="mpirun --allow-run-as-root --oversubscribe --bind-to none"
export OMP_NUM_THREADS=1

median() { sort -g | awk '{a[NR]=$1} END {if (NR==0) print "nan"; else if (NR%2) print a[(NR+1)/2]; else print (a[NR/2]+a[NR/2+1])/2}'; }
# "Loop time of T on P procs for S steps with N atoms" -> N*S/T (the last run: the timed one)
loop_rate() { awk '/^Loop time of/ {t=$4; s=$9; n=$12} END {if (t>0) printf "%.6g\n", n*s/t; else print "nan"}' "$1"; }

printf "%-14s %-8s %-8s %14s %14s %14s %9s %9s\n" scene threads repeat spreadlab liggghts lammps "s/lig" "s/lmp"
for scene in $scenes; do
  data=$work/$scene.data
  "$spreadlab" bench --scene "$scene" --export-lammps "$data" >/dev/null
  L=$(awk '/xlo xhi/ {print $2}' "$data")
  case $scene in
    spheres-*) lig_in=$here/peers/liggghts_spheres.in; lmp_in=$here/peers/lammps_spheres.in ;;
    clumps-3) lig_in=$here/peers/liggghts_clumps.in; lmp_in=$here/peers/lammps_clumps.in ;;
    *) lig_in=""; lmp_in="" ;;
  esac
  for t in $threads_list; do
    : >"$work/s" ; : >"$work/g" ; : >"$work/m"
    for r in $(seq 1 "$repeats"); do
      s=$("$spreadlab" bench --scene "$scene" --threads "$t" --steps "$steps" --json |
          python3 -c 'import json,sys; print(json.load(sys.stdin)["sphere_steps_per_second"])')
      echo "$s" >>"$work/s"
      g=nan; m=nan
      if [ -n "$lig_in" ]; then
        (cd "$work" && $mpi -np "$t" liggghts -in "$lig_in" -var data "$data" -var L "$L" \
           -var steps "$steps" -var settle "${LIGGGHTS_SETTLE:-40000}" -log "$work/lig.log" >/dev/null 2>&1) || true
        g=$(loop_rate "$work/lig.log"); echo "$g" >>"$work/g"
      fi
      if [ -n "$lmp_in" ]; then
        (cd "$work" && $mpi -np "$t" lmp -in "$lmp_in" -var data "$data" -var L "$L" \
           -var steps "$steps" -log "$work/lmp.log" >/dev/null 2>&1) || true
        m=$(loop_rate "$work/lmp.log"); echo "$m" >>"$work/m"
      fi
      printf "%-14s %-8s %-8s %14.4g %14s %14s\n" "$scene" "$t" "$r" "$s" "$g" "$m"
    done
    ms=$(median <"$work/s"); mg=$(median <"$work/g"); mm=$(median <"$work/m")
    printf "%-14s %-8s %-8s %14.4g %14s %14s %9s %9s\n" "$scene" "$t" median "$ms" "$mg" "$mm" \
      "$(awk -v a="$ms" -v b="$mg" 'BEGIN{ if (b+0>0) printf "%.2f", a/b; else print "-" }')" \
      "$(awk -v a="$ms" -v b="$mm" 'BEGIN{ if (b+0>0) printf "%.2f", a/b; else print "-" }')"
  done
done
