#!/bin/bash
# Side-by-side figures on a machine whose speed drifts: runs each labelled `spreadlab bench`
# command in turn, REPEATS turns, on each scene, and prints one line per run (label, scene,
# threads, sphere-steps per CPU second, per wall second, ns per sphere-step, state hash, bytes
# per sphere). Compare within a turn; quote medians over the turns.
#   bench/alternate.sh [-r REPEATS] [-s "SCENES"] [-t THREADS] LABEL='BINARY [ARGS...]' ...
# e.g. (docs/performance.md, session 7):
#   bench/alternate.sh -r 3 -s "spheres-5k spheres-50k" before='/tmp/old/spreadlab' \
#     split='build/bin/spreadlab --order settled' split+morton='build/bin/spreadlab --order morton'
set -euo pipefail
repeats=3 scenes="spheres-5k spheres-50k" threads=1
while getopts "r:s:t:" o; do
  case $o in
    r) repeats=$OPTARG ;;
    s) scenes=$OPTARG ;;
    t) threads=$OPTARG ;;
    *) echo "usage: $0 [-r REPEATS] [-s SCENES] [-t THREADS] LABEL='BINARY [ARGS]'..." >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
if [ $# -eq 0 ]; then
  echo "$0: no LABEL='BINARY [ARGS]' given" >&2
  exit 2
fi
for rep in $(seq "$repeats"); do
  for scene in $scenes; do
    for spec in "$@"; do
      label=${spec%%=*} cmd=${spec#*=}
      read -r -a argv <<<"$cmd"
      "${argv[0]}" bench "${argv[@]:1}" --scene "$scene" --threads "$threads" --json |
        python3 -c 'import json,sys
j=json.load(sys.stdin)
print(sys.argv[1], j["scene"], j["threads"], "%.3e" % j["sphere_steps_per_cpu_second"], "%.3e" % j["sphere_steps_per_second"],
      "%.1f" % j["ns_per_sphere_step"], j["state_hash"], "%.0f" % j["bytes_per_sphere"])' "$label"
    done
  done
done
