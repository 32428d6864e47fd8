#!/usr/bin/env bash
# Stops the daemons tests/slurm/start_slurm.sh started for STATE_DIR (munged is left running:
# other users of munge may share it).
set -euo pipefail
state=${1:?usage: stop_slurm.sh STATE_DIR}
for daemon in slurmd slurmctld; do
    pid_file="$state/$daemon.pid"
    if [ -f "$pid_file" ] && kill -0 "$(cat "$pid_file")" 2>/dev/null; then
        kill "$(cat "$pid_file")"
    fi
done
