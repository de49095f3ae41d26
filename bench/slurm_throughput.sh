#!/usr/bin/env bash
# Jobs per minute through mesoshock-server --executor slurm against the local pool, on this
# machine: N small powder jobs (3 x 2 particles, fast preset, distinct seeds) submitted at once
# to each server, timed from the first submission to the last job's end.
#
#   bench/slurm_throughput.sh [BUILD_DIR] [N]        (default: build, 40)
#
# With SLURM_CONF set, the cluster it names is used (partition from SLURM_PARTITION, default
# debug). Without it, a private one-host cluster is started in a temporary directory (as root:
# munged with its own key and socket, slurmctld, slurmd on ports 51230-51231) and exactly
# those processes are stopped at exit. Servers listen on 127.0.0.1:51240 and :51241.
set -euo pipefail
build=${1:-build}
n=${2:-40}
mesoshock=$(realpath "$build/client/mesoshock")
server=$(realpath "$build/server/mesoshock-server")
tmp=$(mktemp -d /tmp/mesoshock-bench-XXXXXX)
chmod 755 "$tmp"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  rm -rf "$tmp"
}
trap cleanup EXIT

partition=${SLURM_PARTITION:-debug}
if [ -z "${SLURM_CONF:-}" ]; then
  mkdir -p "$tmp/state" "$tmp/spool" "$tmp/log" "$tmp/munge"
  chmod 755 "$tmp/munge"
  head -c 1024 /dev/urandom > "$tmp/munge.key"
  chmod 600 "$tmp/munge.key"
  cpus=$(nproc)
  cat > "$tmp/slurm.conf" <<CONF
ClusterName=mesoshock-bench
SlurmctldHost=localhost(127.0.0.1)
SlurmUser=root
SlurmctldPort=51230
SlurmdPort=51231
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$tmp/munge/munge.socket
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/log/slurmctld.log
SlurmdLogFile=$tmp/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=4000 State=UNKNOWN
PartitionName=$partition Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF=$tmp/slurm.conf
  munged --foreground --socket="$tmp/munge/munge.socket" --pid-file="$tmp/munge/munged.pid" \
    --key-file="$tmp/munge.key" --log-file="$tmp/log/munged.log" \
    --seed-file="$tmp/munge/seed" & pids+=($!)
  for _ in $(seq 50); do [ -S "$tmp/munge/munge.socket" ] && break; sleep 0.1; done
  slurmctld -D -i -f "$SLURM_CONF" > "$tmp/log/slurmctld.out" 2>&1 & pids+=($!)
  slurmd -D -N localhost -f "$SLURM_CONF" > "$tmp/log/slurmd.out" 2>&1 & pids+=($!)
  for _ in $(seq 100); do
    [ "$(sinfo -h -n localhost -o %T 2>/dev/null)" = idle ] && break
    sleep 0.2
  done
fi

# Starts a server, submits the jobs, prints jobs per minute.
run() {
  local name=$1 port=$2
  shift 2
  "$server" --listen 127.0.0.1:$port --data-dir "$tmp/$name" --stats-interval 0 "$@" \
    > "$tmp/$name.out" 2> "$tmp/$name.log" & pids+=($!)
  for _ in $(seq 100); do grep -q listening "$tmp/$name.out" 2>/dev/null && break; sleep 0.1; done
  local t0 t1 done
  t0=$(date +%s.%N)
  for i in $(seq 1 "$n"); do
    "$mesoshock" submit --server 127.0.0.1:$port --material ni-alloy-1 --porosity 0.4 \
      --d-min 0.74 --d-max 0.88 --velocity 0.75 --particles-across 3 --particles-along 2 \
      --fidelity fast --seed "$i" > /dev/null
  done
  for _ in $(seq 6000); do
    done=$(sqlite3 "$tmp/$name/mesoshock.db" \
      "SELECT COUNT(*) FROM jobs WHERE state IN ('succeeded', 'failed', 'cancelled')")
    [ "$done" -ge "$n" ] && break
    sleep 0.1
  done
  t1=$(date +%s.%N)
  local failed
  failed=$(sqlite3 "$tmp/$name/mesoshock.db" "SELECT COUNT(*) FROM jobs WHERE state != 'succeeded'")
  awk -v n="$n" -v a="$t0" -v b="$t1" -v name="$name" -v f="$failed" \
    'BEGIN { printf "%-6s %4d jobs in %6.1f s: %6.1f jobs/min (%d not succeeded)\n", name, n, b - a, 60 * n / (b - a), f }'
}

run local 51241 --workers "$(nproc)"
run slurm 51240 --executor slurm --slurm-partition "$partition"
