#!/usr/bin/env bash
# A single-node Slurm cluster on this machine for the sweep test, with its own munge socket,
# ports, state and spool under DIR: `slurm_cluster.sh start DIR` starts munged, slurmctld and
# slurmd (their PIDs in DIR/*.pid) and waits until the node takes jobs; `slurm_cluster.sh stop
# DIR` ends each daemon by its PID. Exit 77 from start: the daemons cannot run here (reason on
# stderr).
set -euo pipefail
cmd=$1 dir=$2
stop() {
  for d in slurmd slurmctld munged; do
    if [ -f "$dir/$d.pid" ]; then
      pid=$(cat "$dir/$d.pid")
      kill "$pid" 2>/dev/null || true
      for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      kill -9 "$pid" 2>/dev/null || true
      rm -f "$dir/$d.pid"
    fi
  done
}
if [ "$cmd" = stop ]; then stop; exit 0; fi
for exe in munged slurmctld slurmd sbatch sinfo; do
  command -v "$exe" >/dev/null || { echo "slurm test: $exe not installed (slurm-wlm, munge)" >&2; exit 77; }
done
[ "$(id -u)" -eq 0 ] || { echo "slurm test: needs root to run slurmd" >&2; exit 77; }
mkdir -p "$dir"/{state,spool,log}
host=$(hostname -s)
port=$((17000 + ($$ % 500) * 2))
cpus=$(nproc)
# munge with a key of its own (root may run it with --force).
dd if=/dev/urandom of="$dir/munge.key" bs=1 count=128 status=none
chmod 600 "$dir/munge.key"
munged --force --key-file="$dir/munge.key" --socket="$dir/munge.socket" \
  --pid-file="$dir/munged.pid" --log-file="$dir/log/munged.log" --seed-file="$dir/munge.seed" \
  || { echo "slurm test: munged does not start here" >&2; exit 77; }
cat >"$dir/slurm.conf" <<CONF
ClusterName=scoletest
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$port
SlurmdPort=$((port + 1))
AuthType=auth/munge
AuthInfo=socket=$dir/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/builtin
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
SlurmdTimeout=30
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=scoletest Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$dir/slurm.conf
slurmctld -f "$dir/slurm.conf" || { echo "slurm test: slurmctld does not start here" >&2; stop; exit 77; }
slurmd -f "$dir/slurm.conf" || { echo "slurm test: slurmd does not start here" >&2; stop; exit 77; }
# The node takes jobs once sinfo shows it idle (bounded).
for _ in $(seq 100); do
  state=$(sinfo -h -n "$host" -o %t 2>/dev/null || true)
  [ "$state" = idle ] && { echo "$dir/slurm.conf"; exit 0; }
  sleep 0.2
done
echo "slurm test: node never became idle (state '$state'); logs in $dir/log" >&2
stop
exit 77
