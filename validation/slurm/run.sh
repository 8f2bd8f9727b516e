#!/usr/bin/env bash
# A real Slurm run of `camsim dataset build`, on a fresh Debian machine (as root):
#   1. installs Debian's slurm-wlm and munge (apt), brings up a one-node cluster on localhost;
#   2. submits a 4-shard job array (`sbatch --array=0-3`, shard from SLURM_ARRAY_TASK_ID) and a
#      merge job with an `afterok` dependency on the whole array;
#   3. builds the same spec unsharded, and checks that the merged dataset equals it bitwise
#      (every file, manifests included), then runs `camsim dataset verify --rerender 2` on it.
# It stops only the daemons it started. CI does not run it.
#
# Usage: validation/slurm/run.sh [SPEC]   (default data/datasets/tiny.json)
# Environment: WORK (scratch folder, default /tmp/camsim-slurm), SHARDS (default 4).
set -euo pipefail

REPO=$(cd "$(dirname "$0")/../.." && pwd)
SPEC=$(realpath "${1:-$REPO/data/datasets/tiny.json}")
WORK=${WORK:-/tmp/camsim-slurm}
SHARDS=${SHARDS:-4}
NODE=$(hostname -s)
CPUS=$(nproc)
MEM_MB=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))
log() { printf '[slurm-check %(%H:%M:%S)T] %s\n' -1 "$*"; }

if [ "$(id -u)" -ne 0 ]; then
    echo "run as root (it installs packages and starts slurmctld, slurmd and munged)" >&2
    exit 2
fi

# --- 1. packages -------------------------------------------------------------------------------
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    log "installing slurm-wlm and munge"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi
log "$(slurmctld -V), munge $(munged -V 2>&1 | head -1 | awk '{print $2}')"

rm -rf "$WORK"
mkdir -p "$WORK"/{state/ctld,state/d,logs,shards,run}
STARTED_PIDS=()
cleanup() {
    # Stop only what this script started, by pid.
    for pid in "${STARTED_PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
}
trap cleanup EXIT

# --- munge -------------------------------------------------------------------------------------
if [ ! -s /etc/munge/munge.key ]; then
    log "creating /etc/munge/munge.key"
    if command -v mungekey >/dev/null; then
        mungekey --create --keyfile=/etc/munge/munge.key
    else
        dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none
    fi
fi
chown munge:munge /etc/munge/munge.key
chmod 400 /etc/munge/munge.key
mkdir -p /run/munge /var/log/munge /var/lib/munge
chown munge:munge /run/munge /var/log/munge /var/lib/munge
if ! munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
    log "starting munged"
    # munged runs as the munge user: its pid file must live in a folder it owns.
    runuser -u munge -- /usr/sbin/munged --pid-file=/run/munge/munged.pid
    for _ in $(seq 50); do [ -s /run/munge/munged.pid ] && break; sleep 0.1; done
    STARTED_PIDS+=("$(cat /run/munge/munged.pid)")
fi
munge -n | unmunge >/dev/null

# --- slurm.conf: one node on localhost, no cgroups, no accounting --------------------------------
mkdir -p /etc/slurm
cat >/etc/slurm/slurm.conf <<EOF
ClusterName=camsim-check
SlurmctldHost=${NODE}(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
StateSaveLocation=$WORK/state/ctld
SlurmdSpoolDir=$WORK/state/d
SlurmctldPidFile=$WORK/run/slurmctld.pid
SlurmdPidFile=$WORK/run/slurmd.pid
SlurmctldLogFile=$WORK/logs/slurmctld.log
SlurmdLogFile=$WORK/logs/slurmd.log
SlurmctldPort=6817
SlurmdPort=6818
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
MinJobAge=3600
NodeName=${NODE} NodeAddr=127.0.0.1 CPUs=${CPUS} RealMemory=${MEM_MB} State=UNKNOWN
PartitionName=check Nodes=${NODE} Default=YES MaxTime=INFINITE State=UP
EOF

log "starting slurmctld and slurmd"
slurmctld -i
slurmd -N "$NODE"
for _ in $(seq 50); do
    [ -s "$WORK/run/slurmctld.pid" ] && [ -s "$WORK/run/slurmd.pid" ] && break
    sleep 0.2
done
STARTED_PIDS+=("$(cat "$WORK/run/slurmd.pid")" "$(cat "$WORK/run/slurmctld.pid")")
for _ in $(seq 60); do
    state=$(sinfo -h -N -o '%T' 2>/dev/null | head -1 || true)
    case "$state" in idle*|mixed*|allocated*) break ;; esac
    sleep 1
done
log "node ${NODE}: $(sinfo -h -N -o '%T %c CPUs')"

# --- the camsim binary ----------------------------------------------------------------------------
log "building camsim (release)"
(cd "$REPO" && cargo build --release --locked --quiet)
BIN=$REPO/target/release/camsim
"$BIN" dataset plan "$SPEC" --show 0

# --- 2. the job array and its merge ----------------------------------------------------------------
cat >"$WORK/shard.sbatch" <<EOF
#!/bin/bash
#SBATCH --job-name=camsim-shard
#SBATCH --cpus-per-task=1
#SBATCH --output=$WORK/logs/shard-%a.out
set -euo pipefail
exec "$BIN" dataset build "$SPEC" --out "$WORK/shards/shard-\$SLURM_ARRAY_TASK_ID" \\
    --shard "\$SLURM_ARRAY_TASK_ID/$SHARDS" --threads "\${SLURM_CPUS_PER_TASK:-1}"
EOF
cat >"$WORK/merge.sbatch" <<EOF
#!/bin/bash
#SBATCH --job-name=camsim-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=$WORK/logs/merge.out
set -euo pipefail
"$BIN" dataset merge "$WORK"/shards/shard-* --out "$WORK/merged"
"$BIN" dataset verify "$WORK/merged"
touch "$WORK/merge.ok"
EOF

t0=$(date +%s.%N)
ARRAY_ID=$(sbatch --parsable --array=0-$((SHARDS - 1)) "$WORK/shard.sbatch")
MERGE_ID=$(sbatch --parsable --dependency=afterok:"$ARRAY_ID" "$WORK/merge.sbatch")
log "submitted array job $ARRAY_ID (shards 0-$((SHARDS - 1))) and merge job $MERGE_ID (afterok:$ARRAY_ID)"
for _ in $(seq 1800); do
    [ -z "$(squeue -h -j "$ARRAY_ID,$MERGE_ID" 2>/dev/null)" ] && break
    sleep 1
done
t1=$(date +%s.%N)
for j in "$ARRAY_ID" "$MERGE_ID"; do
    scontrol show job "$j" 2>/dev/null | grep -oE '^ *JobId=[0-9]+ ArrayJobId=[0-9]+ ArrayTaskId=[0-9]+|JobState=[A-Z]+|ExitCode=[0-9:]+' | paste -sd' ' || true
done
for f in "$WORK"/logs/shard-*.out "$WORK"/logs/merge.out; do
    echo "--- $f"
    cat "$f"
done
if [ ! -e "$WORK/merge.ok" ]; then
    log "FAIL: the merge job did not finish cleanly"
    exit 1
fi
log "array + merge: $(echo "$t1 - $t0" | bc) s wall"

# --- 3. the unsharded build, and the bitwise comparison ----------------------------------------------
t0=$(date +%s.%N)
"$BIN" dataset build "$SPEC" --out "$WORK/unsharded" --threads "$CPUS" --quiet
t1=$(date +%s.%N)
log "unsharded build: $(echo "$t1 - $t0" | bc) s wall"
(cd "$WORK/unsharded" && find . -type f | sort | xargs sha256sum) >"$WORK/unsharded.sha256"
(cd "$WORK/merged" && find . -type f | sort | xargs sha256sum) >"$WORK/merged.sha256"
if diff -u "$WORK/unsharded.sha256" "$WORK/merged.sha256" && diff -r "$WORK/unsharded" "$WORK/merged"; then
    log "PASS: merged dataset ($(wc -l <"$WORK/merged.sha256") files) equals the unsharded build bitwise"
else
    log "FAIL: merged and unsharded datasets differ"
    exit 1
fi
"$BIN" dataset verify "$WORK/merged" --rerender 2
log "load: $(cat /proc/loadavg)"
