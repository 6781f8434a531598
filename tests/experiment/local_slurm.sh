#!/usr/bin/env bash
# local_slurm.sh DIR: starts a single-node Slurm cluster on localhost (munged, slurmctld, slurmd)
# whose every file lives in DIR, and waits until its node is idle. Prints the SLURM_CONF to
# export. Stop it with `local_slurm.sh DIR stop`. Needs root (slurmd runs jobs as their user)
# and Debian's slurmctld, slurmd, slurm-client and munge (tools/setup installs them).
set -euo pipefail
dir=$(cd "$1" && pwd)
if [ "${2:-}" = stop ]; then
  pids=()
  for f in slurmd slurmctld munged; do
    [ -f "$dir/$f.pid" ] && pids+=("$(cat "$dir/$f.pid")")
  done
  [ ${#pids[@]} -gt 0 ] && kill "${pids[@]}" 2>/dev/null
  for _ in $(seq 1 50); do   # until they have exited and stopped writing into $dir
    alive=0
    for p in "${pids[@]}"; do kill -0 "$p" 2>/dev/null && alive=1; done
    [ "$alive" -eq 0 ] && exit 0
    sleep 0.1
  done
  kill -9 "${pids[@]}" 2>/dev/null || true
  exit 0
fi
for tool in munged mungekey slurmctld slurmd sbatch sinfo; do
  command -v "$tool" > /dev/null || [ -x "/usr/sbin/$tool" ] || {
    echo "local_slurm.sh: $tool is missing; install slurmctld slurmd slurm-client munge (tools/setup does)" >&2; exit 1; }
done
[ "$(id -u)" -eq 0 ] || { echo "local_slurm.sh: slurmd must run as root to start jobs" >&2; exit 1; }
PATH=$PATH:/usr/sbin
mkdir -p "$dir/state" "$dir/spool" "$dir/munge"
chmod 700 "$dir/munge"
mungekey --create --keyfile="$dir/munge/munge.key" --force 2>/dev/null || \
  { dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none; }
chmod 400 "$dir/munge/munge.key"
munged --force --socket="$dir/munge/munge.socket" --key-file="$dir/munge/munge.key" \
  --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munge/munge.seed"
# free ports for the controller and the node daemon
read -r ctl_port node_port < <(/usr/bin/python3 -c '
import socket
ports = []
socks = [socket.socket() for _ in range(2)]
for s in socks: s.bind(("127.0.0.1", 0)); ports.append(s.getsockname()[1])
print(*ports)')
cpus=$(nproc)
cat > "$dir/slurm.conf" <<CONF
ClusterName=demogen-test
SlurmctldHost=localhost
SlurmctldPort=$ctl_port
SlurmdPort=$node_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket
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
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
SwitchType=switch/none
NodeName=localhost NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=localhost Default=YES MaxTime=INFINITE State=UP OverSubscribe=YES
CONF
export SLURM_CONF=$dir/slurm.conf
slurmctld -c -f "$SLURM_CONF"
slurmd -N localhost -f "$SLURM_CONF"
for _ in $(seq 1 100); do
  state=$(sinfo -h -N -o '%t' 2>/dev/null | head -n 1 || true)
  case "$state" in idle|mix|alloc) echo "$SLURM_CONF"; exit 0 ;; esac
  sleep 0.2
done
echo "local_slurm.sh: the node did not come up (state '${state:-none}'); logs in $dir" >&2
tail -n 5 "$dir/slurmctld.log" "$dir/slurmd.log" >&2 || true
exit 1
