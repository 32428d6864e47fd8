#!/usr/bin/env bash
# Starts a single-node Slurm cluster on this machine for the tests: installs Slurm and munge
# from the distribution's packages when they are missing (Debian: apt-get, as root), writes a
# slurm.conf for localhost into STATE_DIR, starts munged, slurmctld and slurmd, and waits
# until the node accepts jobs. Idempotent: a cluster already answering is left running.
#
# Usage: tests/slurm/start_slurm.sh STATE_DIR
# Then:  SLURM_CONF=STATE_DIR/slurm.conf sbatch ...   (and squeue, scontrol, ...)
# Stop:  tests/slurm/stop_slurm.sh STATE_DIR
set -euo pipefail

state=${1:?usage: start_slurm.sh STATE_DIR}
mkdir -p "$state"
state=$(cd "$state" && pwd)
conf="$state/slurm.conf"
export SLURM_CONF="$conf"

fail() { echo "start_slurm.sh: $*" >&2; exit 1; }

if ! command -v slurmctld >/dev/null || ! command -v slurmd >/dev/null \
    || ! command -v sbatch >/dev/null || ! command -v munged >/dev/null; then
    command -v apt-get >/dev/null || fail "Slurm is not installed and there is no apt-get to install it"
    [ "$(id -u)" = 0 ] || fail "Slurm is not installed; installing it needs root (apt-get install slurm-wlm munge)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq || fail "apt-get update failed"
    apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null \
        || fail "apt-get install slurm-wlm munge failed"
fi

if [ -f "$conf" ] && scontrol ping 2>/dev/null | grep -q UP \
    && sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
    exit 0
fi

# munge: a key, its run folder, the daemon.
if ! pgrep -x munged >/dev/null; then
    mkdir -p /etc/munge /run/munge /var/lib/munge /var/log/munge
    if [ ! -s /etc/munge/munge.key ]; then
        dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
    fi
    chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge
    chmod 0400 /etc/munge/munge.key
    chmod 0755 /run/munge
    runuser -u munge -- munged || fail "munged did not start"
fi
munge -n | unmunge >/dev/null || fail "munge does not authenticate (munged not answering)"

cpus=$(nproc)
memory_mb=$(awk '/MemTotal/ { print int($2 / 1024 * 0.8) }' /proc/meminfo)
mkdir -p "$state/spool/ctld" "$state/spool/d" "$state/log"
cat > "$conf" <<CONF
# Single-node test cluster written by tests/slurm/start_slurm.sh.
ClusterName=aerosens-test
SlurmctldHost=localhost(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU_Memory
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
StateSaveLocation=$state/spool/ctld
SlurmdSpoolDir=$state/spool/d
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$memory_mb State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF

if [ -f "$state/slurmctld.pid" ] && kill -0 "$(cat "$state/slurmctld.pid")" 2>/dev/null; then
    kill "$(cat "$state/slurmctld.pid")" || true
    sleep 1
fi
if [ -f "$state/slurmd.pid" ] && kill -0 "$(cat "$state/slurmd.pid")" 2>/dev/null; then
    kill "$(cat "$state/slurmd.pid")" || true
    sleep 1
fi
slurmctld -c -f "$conf" || fail "slurmctld did not start (see $state/log/slurmctld.log)"
slurmd -f "$conf" -N localhost || fail "slurmd did not start (see $state/log/slurmd.log)"

for _ in $(seq 1 60); do
    if sinfo -h -o %T 2>/dev/null | grep -qE '^(idle|mixed|allocated)'; then
        exit 0
    fi
    sleep 1
done
fail "the node did not become idle in 60 s: $(sinfo -h -o '%T %E' 2>&1); see $state/log"
