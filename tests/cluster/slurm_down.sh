#!/usr/bin/env bash
# CTest fixture (FIXTURES_CLEANUP slurm): stops the test cluster of slurm_up.sh (slurmd,
# slurmctld, munged, by the pids in DIR) and removes DIR unless SPREADLAB_KEEP_SLURM=1.
#   tests/cluster/slurm_down.sh [DIR]
set -u
D=${1:-/tmp/spreadlab-slurm}
for d in slurmd slurmctld munged; do
  f="$D/$d.pid"
  [ -s "$f" ] || continue
  pid=$(cat "$f")
  kill "$pid" 2>/dev/null || continue
  for _ in $(seq 1 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
  kill -KILL "$pid" 2>/dev/null || true
done
[ "${SPREADLAB_KEEP_SLURM:-0}" = 1 ] || rm -rf "$D"
echo "slurm_down: stopped the test cluster in $D"
exit 0
