#!/usr/bin/env bash
# A throw-away one-node Slurm cluster in a folder, for tests and for trying `aerowatch sweep
# --slurm` on one machine (Debian's slurm-wlm and munge; root, no systemd needed).
#
#   scripts/slurm-cluster.sh start DIR   writes DIR/slurm.conf, starts munged (as the munge
#                                        user), slurmctld and slurmd, waits until the node is
#                                        idle; DIR/env holds `export SLURM_CONF=...` for clients
#   scripts/slurm-cluster.sh stop DIR    stops the three daemons by their pid files in DIR
#
# Everything (state, spool, logs, pid files, the munge socket) stays in DIR. The ports are
# derived from this shell's pid (override with AW_SLURM_PORT) so two clusters can run at once.
set -euo pipefail

usage() { echo "usage: $0 start|stop DIR" >&2; exit 2; }
[[ $# -eq 2 ]] || usage
cmd=$1
dir=$(realpath -m "$2")

stop_pidfile() {
  local f=$1 pid
  [[ -s $f ]] || return 0
  pid=$(cat "$f")
  if kill -0 "$pid" 2>/dev/null; then
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  fi
  rm -f "$f"
}

if [[ $cmd == stop ]]; then
  stop_pidfile "$dir/slurmd.pid"
  stop_pidfile "$dir/slurmctld.pid"
  stop_pidfile "$dir/munge/munged.pid"
  exit 0
fi
[[ $cmd == start ]] || usage

for b in munged slurmctld slurmd sbatch sinfo; do
  command -v "$b" >/dev/null 2>&1 || { echo "slurm-cluster: $b not found (install slurm-wlm and munge)" >&2; exit 3; }
done
[[ $(id -u) -eq 0 ]] || { echo "slurm-cluster: must run as root (slurmd starts jobs as their user)" >&2; exit 3; }

host=$(hostname -s)
port=${AW_SLURM_PORT:-$((20000 + ($$ % 20000) * 2))}
mkdir -p "$dir/state" "$dir/spool" "$dir/munge"
chmod 755 "$dir"

# munged refuses keys and folders others can write; the key is private to this cluster.
if [[ ! -s $dir/munge/munge.key ]]; then
  dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none
fi
chown -R munge:munge "$dir/munge"
chmod 700 "$dir/munge"
chmod 400 "$dir/munge/munge.key"
su -s /bin/sh munge -c "munged --force --socket=$dir/munge/munge.socket \
  --key-file=$dir/munge/munge.key --pid-file=$dir/munge/munged.pid \
  --log-file=$dir/munge/munged.log --seed-file=$dir/munge/munged.seed"

cat >"$dir/slurm.conf" <<EOF
ClusterName=aw
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
SlurmctldPort=$port
SlurmdPort=$((port + 1))
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
ReturnToService=2
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
NodeName=$host CPUs=2 State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
echo "export SLURM_CONF=$dir/slurm.conf" >"$dir/env"
export SLURM_CONF=$dir/slurm.conf

slurmctld -i -f "$dir/slurm.conf"
slurmd -f "$dir/slurm.conf"

for _ in $(seq 150); do
  state=$(sinfo -h -o %t 2>/dev/null | head -1 || true)
  if [[ $state == idle ]]; then echo "slurm-cluster: $host idle (SLURM_CONF=$dir/slurm.conf)"; exit 0; fi
  sleep 0.2
done
echo "slurm-cluster: the node did not come up idle (state '${state:-none}'); see $dir/*.log" >&2
exit 1
