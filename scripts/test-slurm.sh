#!/usr/bin/env bash
# The Slurm path of `gairl sweep` for real: a single-node slurmctld + slurmd on loopback with a
# generated slurm.conf (non-default ports, everything under a temporary folder), a tiny CartPole
# sweep submitted with sbatch as a 3-task job array, waited for, and its results checked with
# `gairl report`. Needs root (munged and slurmd run as root) and Debian's slurm-wlm and munge
# (installed here when missing). Stops only the daemons it started, by pid.
#   scripts/test-slurm.sh [BUILD_DIR]     (default build/Release; needs BUILD_DIR/apps/gairl)
set -euo pipefail

BUILD_DIR="${1:-build/Release}"
GAIRL="$(cd "$BUILD_DIR/apps" && pwd)/gairl"
[ -x "$GAIRL" ] || { echo "test-slurm: $GAIRL not built" >&2; exit 1; }
[ "$(id -u)" -eq 0 ] || { echo "test-slurm: needs root (munged, slurmd)" >&2; exit 1; }
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
  echo "test-slurm: installing slurm-wlm and munge"
  DEBIAN_FRONTEND=noninteractive apt-get install -y slurm-wlm munge >/dev/null
fi

REPO="$(pwd)"
T="$(mktemp -d -t gairl-slurm.XXXXXX)"
HOST="$(hostname -s)"
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill "$p" 2>/dev/null || true; done
  sleep 1
  for p in "${PIDS[@]}"; do kill -9 "$p" 2>/dev/null || true; done
}
trap cleanup EXIT

# munge: its own key, socket, pid and log in $T.
mkdir -p "$T/munge" "$T/state" "$T/spool" "$T/work"
dd if=/dev/urandom bs=1 count=1024 of="$T/munge/munge.key" status=none
chmod 700 "$T/munge"; chmod 400 "$T/munge/munge.key"
munged --force --key-file="$T/munge/munge.key" --socket="$T/munge/socket" \
  --pid-file="$T/munge/munged.pid" --log-file="$T/munge/munged.log" --seed-file="$T/munge/seed"
for _ in $(seq 50); do [ -s "$T/munge/munged.pid" ] && break; sleep 0.1; done
PIDS+=("$(cat "$T/munge/munged.pid")")

CPUS="$(nproc)"
cat > "$T/slurm.conf" <<CONF
ClusterName=gairltest
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
AuthType=auth/munge
AuthInfo=socket=$T/munge/socket
CredType=cred/munge
SlurmUser=root
SlurmdUser=root
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS RealMemory=2000 State=UNKNOWN
PartitionName=debug Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$T/slurm.conf"
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF" -N "$HOST"
for _ in $(seq 100); do [ -s "$T/slurmctld.pid" ] && [ -s "$T/slurmd.pid" ] && break; sleep 0.1; done
PIDS+=("$(cat "$T/slurmd.pid")" "$(cat "$T/slurmctld.pid")")
for _ in $(seq 100); do sinfo -h -o %T 2>/dev/null | grep -qE '^idle' && break; sleep 0.2; done
sinfo

# A tiny sweep: CartPole-v1, 3 seeds, a few thousand steps per agent.
cat > "$T/work/tiny.toml" <<TOML
name = "slurm-tiny"
out = "$T/work/runs"
seeds = [0, 1, 2]
set = ["gail.total_steps=2000", "part2.total_steps=2000", "part2.learning_starts=500",
       "eval.final_episodes=5", "eval.test_runs=3", "eval.curve_freq=1000", "eval.curve_episodes=2"]
[[tasks]]
label = "CS"
config = "$REPO/configs/gairl/cartpole.toml"
qualities = ["suboptimal"]
[slurm]
mem = "500M"
time = "0:20:00"
TOML
"$GAIRL" sweep "$T/work/tiny.toml" --slurm "$T/work/job.sh"
JOB="$(sbatch --parsable "$T/work/job.sh")"
echo "test-slurm: submitted job $JOB"
for _ in $(seq 600); do
  [ -z "$(squeue -h -j "$JOB" 2>/dev/null)" ] && break
  sleep 1
done
squeue -h -j "$JOB" | grep -q . && { echo "test-slurm: job $JOB still queued after 10 min" >&2; exit 1; }

ok=0
for d in "$T"/work/runs/CS__*; do
  if grep -q '"agents"' "$d/summary.json" 2>/dev/null; then ok=$((ok + 1)); else
    echo "test-slurm: $d has no summary.json; its log:" >&2; tail -5 "$d/run.log" >&2 || true
  fi
done
[ "$ok" -eq 3 ] || { echo "test-slurm: $ok of 3 array tasks finished" >&2; tail -20 "$T/slurmctld.log" >&2; exit 1; }
"$GAIRL" report "$T/work/runs" --out "$T/work/report"
[ -s "$T/work/report/index.html" ] && [ -s "$T/work/report/curves-CS-alpha1.svg" ]
# Submitting again: every task finds its run finished and exits at once.
JOB2="$(sbatch --parsable "$T/work/job.sh")"
for _ in $(seq 120); do [ -z "$(squeue -h -j "$JOB2" 2>/dev/null)" ] && break; sleep 1; done
grep -q "finished already" "$T"/work/runs/slurm-"$JOB2"_0.out
echo "test-slurm: OK — 3 array tasks ran gairl run under Slurm ($T), report written, resubmission skipped"
rm -rf "$T"
