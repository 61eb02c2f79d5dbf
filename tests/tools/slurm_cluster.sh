#!/usr/bin/env bash
# A one-node SLURM cluster on this machine for the tests: a munge key made here, munged, slurmctld and slurmd
# with their state, sockets and logs under DIR, on ports of their own.
#   source tests/tools/slurm_cluster.sh; slurm_start DIR; ...; slurm_stop
# slurm_start returns 77 (skip) with a message when slurm-wlm or munge is absent or the caller is not root.
slurm_pids=()
slurm_start() {
  local dir=$1 host port
  for exe in munged mungekey slurmctld slurmd srun sinfo; do
    command -v "$exe" > /dev/null || [ -x "/usr/sbin/$exe" ] || { echo "SKIPPED: $exe is not installed (apt-get install slurm-wlm)"; return 77; }
  done
  [ "$(id -u)" -eq 0 ] || { echo "SKIPPED: a local slurmd must run as root"; return 77; }
  export PATH="/usr/sbin:$PATH"
  rm -rf "$dir"; mkdir -p "$dir/state" "$dir/spool" "$dir/munge"
  chmod 700 "$dir/munge"
  mungekey --create --keyfile="$dir/munge/munge.key" --force
  chmod 400 "$dir/munge/munge.key"
  munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" --pid-file="$dir/munge/munged.pid" \
    --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed" || { echo "slurm_cluster: munged did not start" >&2; return 1; }
  slurm_pids+=("$(cat "$dir/munge/munged.pid")")
  host=$(hostname -s)
  port=$((20000 + RANDOM % 20000))
  cat > "$dir/slurm.conf" <<CONF
ClusterName=umbra-test
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
MinJobAge=3600
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=umbra Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
  export SLURM_CONF=$dir/slurm.conf
  slurmctld -D -i > "$dir/slurmctld.out" 2>&1 & slurm_pids+=($!)
  slurmd -D > "$dir/slurmd.out" 2>&1 & slurm_pids+=($!)
  for _ in $(seq 60); do
    [ "$(sinfo -h -o %T 2> /dev/null)" = "idle" ] && return 0
    sleep 1
  done
  echo "slurm_cluster: the node did not become idle; logs:" >&2
  tail -5 "$dir/slurmctld.log" "$dir/slurmd.log" "$dir/slurmctld.out" "$dir/slurmd.out" >&2 2> /dev/null
  return 1
}
slurm_stop() {
  for pid in "${slurm_pids[@]}"; do kill "$pid" 2> /dev/null || true; done
  for pid in "${slurm_pids[@]}"; do
    for _ in $(seq 20); do kill -0 "$pid" 2> /dev/null || break; sleep 0.25; done
    kill -9 "$pid" 2> /dev/null || true
  done
  slurm_pids=()
}
