#!/usr/bin/env bash
# A one-node Slurm cluster for one test: starts munged (a fresh key), slurmctld and slurmd on
# localhost with a minimal slurm.conf, all state in a temporary directory; runs TASK_COMMAND as
# `sbatch --array=0-(N-1) --wait` and, when every task succeeded, FINAL_COMMAND (merge, compare);
# then stops the daemons and removes everything (trap EXIT), whatever happened.
#
# Usage: run_slurm_test.sh [--tasks N] [--timeout SECONDS] TASK_COMMAND FINAL_COMMAND
#   The commands are shell command lines; {dir} becomes a directory shared by the tasks and the
#   final command (also $BRICK_DIR), {n} the number of tasks (also $BRICK_COUNT). Each task sees
#   Slurm's SLURM_ARRAY_TASK_ID, SLURM_ARRAY_TASK_COUNT, ... (vdbnoise's --brick auto).
#
# Exit status: 0 passed; 1 failed (task or final command, or a timeout: the logs are printed);
# 77 skipped, with the reason on stderr: not root, Slurm or munge not installed, or a daemon
# that cannot start (no permission, e.g. in an unprivileged container). Bounded in time: every
# wait has a limit and the whole run stops after --timeout seconds (default 240).
set -uo pipefail

tasks=8
limit=240
while [[ $# -gt 2 ]]; do
  case "$1" in
    --tasks) tasks="$2"; shift 2 ;;
    --timeout) limit="$2"; shift 2 ;;
    *) break ;;
  esac
done
if [[ $# -ne 2 ]]; then
  echo "usage: run_slurm_test.sh [--tasks N] [--timeout SECONDS] TASK_COMMAND FINAL_COMMAND" >&2
  exit 2
fi
task_command="$1"
final_command="$2"

skip() { echo "SKIP: slurm test: $*" >&2; exit 77; }

[[ $(id -u) -eq 0 ]] || skip "needs root to start slurmctld and slurmd (running as uid $(id -u))"
for tool in munged slurmctld slurmd sbatch sinfo scontrol; do
  command -v "$tool" >/dev/null 2>&1 ||
    skip "$tool not found (scripts/setup.sh installs slurm-wlm and munge)"
done

start=$SECONDS
remaining() { echo $((limit - (SECONDS - start))); }

work=$(mktemp -d /tmp/vdbnoise-slurm.XXXXXX) || skip "cannot create a temporary directory"
chmod 755 "$work"
pids=()
cleanup() {
  local status=$?
  # Cancel what is left of the job and give Slurm a moment to end its steps, then stop the
  # daemons this script started, by their pids.
  if [[ -n "${job:-}" ]]; then
    timeout 10 scancel "$job" >/dev/null 2>&1
    local until=$((SECONDS + 10))
    while [[ $SECONDS -lt $until && -n $(timeout 2 squeue -h 2>/dev/null) ]]; do sleep 0.5; done
  fi
  echo "slurm test: stopping the cluster" >&2
  for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null; done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
  done
  # Job steps (slurmstepd and the tasks) outlive slurmd: end those with a file open in our
  # temporary directory, and only those.
  for pid in $(find /proc/[0-9]*/fd -maxdepth 1 -lname "$work/*" 2>/dev/null | cut -d/ -f3 |
               sort -u); do
    [[ $pid != "$$" ]] && kill -9 "$pid" 2>/dev/null
  done
  rm -rf "$work"
  exit $status
}
trap cleanup EXIT
trap 'exit 1' INT TERM HUP

show_logs() {
  for log in "$work"/munged.log "$work"/slurmctld.log "$work"/slurmd.log "$work"/out/task-*.txt; do
    [[ -f "$log" ]] || continue
    echo "---- $(basename "$log") (last lines)" >&2
    tail -n 20 "$log" >&2
  done
}
fail() { echo "FAIL: slurm test: $*" >&2; show_logs; exit 1; }

# Waits up to $1 seconds for the command "${@:2}" to succeed.
wait_for() {
  local seconds=$1; shift
  for _ in $(seq $((seconds * 5))); do
    "$@" >/dev/null 2>&1 && return 0
    sleep 0.2
  done
  return 1
}

# munge: a fresh key, its own socket.
mkdir -p "$work/munge" "$work/ctld" "$work/spool" "$work/out"
chmod 700 "$work/munge"
dd if=/dev/urandom of="$work/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$work/munge/munge.key"
socket="$work/munge/munge.socket"
munged --foreground --force --key-file="$work/munge/munge.key" --socket="$socket" \
  --pid-file="$work/munge/munged.pid" --log-file="$work/munged.log" \
  --seed-file="$work/munge/munged.seed" >"$work/munged.out" 2>&1 &
pids+=($!)
if ! wait_for 15 test -S "$socket"; then
  show_logs
  cat "$work/munged.out" >&2
  skip "munged did not start"
fi

# Ports from the pid, so two runs at once do not collide.
port=$((20000 + ($$ % 20000)))
conf="$work/slurm.conf"
cat >"$conf" <<EOF
ClusterName=vdbnoise-ci
SlurmctldHost=localhost
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$work/ctld
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=localhost NodeAddr=127.0.0.1 CPUs=2 State=UNKNOWN
PartitionName=ci Nodes=localhost Default=YES MaxTime=30 State=UP
EOF
export SLURM_CONF="$conf"

slurmctld -D -i -f "$conf" >"$work/slurmctld.out" 2>&1 &
pids+=($!)
if ! wait_for 30 scontrol ping; then
  cat "$work/slurmctld.out" >&2
  show_logs
  skip "slurmctld did not start"
fi
slurmd -D -N localhost -f "$conf" >"$work/slurmd.out" 2>&1 &
pids+=($!)
node_idle() { [[ $(sinfo -h -n localhost -o %t 2>/dev/null) == idle* ]]; }
if ! wait_for 30 node_idle; then
  cat "$work/slurmd.out" >&2
  show_logs
  skip "slurmd did not start or its node is not idle ($(sinfo -h -o %t 2>&1))"
fi
echo "slurm test: cluster up in $((SECONDS - start)) s (slurm.conf: $conf)"

substitute() { local s="${1//\{dir\}/$work/out}"; echo "${s//\{n\}/$tasks}"; }
export BRICK_DIR="$work/out" BRICK_COUNT="$tasks"
# The job: the task command, then a marker saying this task got through.
printf '%s\n' "$(substitute "$task_command")" >"$work/task.sh"
cat >"$work/job.sh" <<EOF
#!/bin/sh
sh "$work/task.sh" || exit \$?
touch "$work/done-\$SLURM_ARRAY_TASK_ID"
EOF
chmod 755 "$work/job.sh"

left=$(remaining)
[[ $left -gt 15 ]] || fail "no time left to run the job"
timeout "$((left - 5))" sbatch --wait --array=0-$((tasks - 1)) --chdir="$work/out" \
  --output="$work/out/task-%a.txt" --time=$(((left + 59) / 60)) "$work/job.sh" \
  >"$work/sbatch.out" 2>&1 &
sbatch_pid=$!
pids=("$sbatch_pid" "${pids[@]}")
wait_for 15 grep -q 'Submitted batch job' "$work/sbatch.out" ||
  fail "sbatch did not submit: $(cat "$work/sbatch.out")"
job=$(sed -n 's/.*Submitted batch job \([0-9]*\).*/\1/p' "$work/sbatch.out")
echo "slurm test: job $job, array 0-$((tasks - 1))"
wait "$sbatch_pid"
status=$?
pids=("${pids[@]:1}")
job_finished=$job
cat "$work"/out/task-*.txt 2>/dev/null
[[ $status -ne 124 ]] || fail "job $job did not finish within $limit s"
job=""
# Every task must have succeeded: sbatch --wait gives the largest exit status of the tasks, and
# the marker files say which tasks got through.
missing=""
for k in $(seq 0 $((tasks - 1))); do [[ -f "$work/done-$k" ]] || missing+=" $k"; done
if [[ $status -ne 0 || -n $missing ]]; then
  fail "job $job_finished: sbatch --wait exit status $status, tasks not done:${missing:- none}"
fi

echo "slurm test: final command"
if ! timeout "$(remaining)" sh -c "$(substitute "$final_command")"; then
  fail "the final command failed"
fi
echo "slurm test: passed in $((SECONDS - start)) s"
