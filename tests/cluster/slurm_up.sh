#!/usr/bin/env bash
# CTest fixture (FIXTURES_SETUP slurm): a single-node Slurm cluster on localhost from Debian's
# packages (munge, slurmctld, slurmd), all state under DIR (default /tmp/spreadlab-slurm):
#   DIR/slurm.conf   one node = this machine with its real CPUs and memory (`slurmd -C`),
#                    one partition "ci"; no accounting, no cgroups
#   DIR/munge.*      a private munge key and socket (the system's munge is not touched)
#   DIR/*.log        the daemons' logs; DIR/*.pid their pids (slurm_down.sh stops them)
# Clients reach it with SLURM_CONF=DIR/slurm.conf. Waits until `sinfo` shows the node idle.
# Needs root and the packages (scripts/deps.sh). Without them: exit 1, or 77 (skip) when
# SPREADLAB_SKIP_SLURM=1.
#   tests/cluster/slurm_up.sh [DIR]
set -euo pipefail
D=${1:-/tmp/spreadlab-slurm}
skip_or_fail() {
  echo "slurm_up: $1" >&2
  if [ "${SPREADLAB_SKIP_SLURM:-0}" = 1 ]; then echo "slurm_up: skipped (SPREADLAB_SKIP_SLURM=1)" >&2; exit 77; fi
  exit 1
}
[ "$(id -u)" = 0 ] || skip_or_fail "must run as root (slurmd starts jobs as their users)"
for b in munged slurmctld slurmd sinfo sbatch squeue scontrol; do
  command -v "$b" >/dev/null || skip_or_fail "$b not found: install munge and slurm-wlm (bash scripts/deps.sh)"
done
# A cluster left from an interrupted run: stop it first.
bash "$(dirname "$0")/slurm_down.sh" "$D" >/dev/null 2>&1 || true
rm -rf "$D"
mkdir -p "$D/state" "$D/spool"
chmod 755 "$D"
dd if=/dev/urandom of="$D/munge.key" bs=1024 count=1 status=none
chmod 600 "$D/munge.key"
munged --force --key-file="$D/munge.key" --socket="$D/munge.sock" --pid-file="$D/munged.pid" \
  --log-file="$D/munged.log" --seed-file="$D/munge.seed"
HOST=$(hostname -s)
NODE=$(slurmd -C | head -1)   # NodeName=<host> CPUs=.. Boards=.. ... RealMemory=..
case "$NODE" in NodeName=*) ;; *) echo "slurm_up: slurmd -C printed: $NODE" >&2; exit 1 ;; esac
cat >"$D/slurm.conf" <<CONF
# written by tests/cluster/slurm_up.sh: a single-node test cluster
ClusterName=spreadlab-ci
SlurmctldHost=$HOST(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
AuthInfo=socket=$D/munge.sock
CredType=cred/munge
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/slurmctld.pid
SlurmdPidFile=$D/slurmd.pid
SlurmctldLogFile=$D/slurmctld.log
SlurmdLogFile=$D/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
MpiDefault=none
ReturnToService=2
SlurmdTimeout=300
InactiveLimit=0
MinJobAge=300
KillWait=30
$NODE NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=ci Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$D/slurm.conf"
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF" -N "$HOST"
for _ in $(seq 1 60); do
  state=$(sinfo -h -N -o '%T' 2>/dev/null | head -1 || true)
  if [ "$state" = idle ]; then
    echo "slurm_up: node $HOST idle ($NODE) in $D"
    exit 0
  fi
  sleep 1
done
echo "slurm_up: the node did not come up (state '${state:-?}')" >&2
tail -5 "$D/slurmctld.log" "$D/slurmd.log" >&2 || true
exit 1
