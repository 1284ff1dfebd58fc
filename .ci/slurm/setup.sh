#!/usr/bin/env bash
# A one-node Slurm cluster on localhost for the Slurm test (.ci/slurm/test.sh), as root:
# installs slurm-wlm and munge, creates a munge key if there is none, starts munged, writes a
# minimal slurm.conf (NodeName=localhost with this machine's CPU count and memory, one
# partition "ci"), starts slurmctld and slurmd as daemons and waits until sinfo shows the
# node idle. Running it again on a machine where the cluster is up changes nothing.
#
#   bash .ci/slurm/setup.sh
set -euo pipefail
export DEBIAN_FRONTEND=noninteractive
sudo=()
[[ $(id -u) -eq 0 ]] || sudo=(sudo)

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    "${sudo[@]}" apt-get update
    "${sudo[@]}" apt-get install -y slurm-wlm munge
fi

# munge: the key (the package may have made one), its directories, the daemon
if [[ ! -s /etc/munge/munge.key ]]; then
    "${sudo[@]}" mkdir -p /etc/munge
    "${sudo[@]}" dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
fi
"${sudo[@]}" mkdir -p /run/munge /var/lib/munge /var/log/munge
"${sudo[@]}" chown -R munge:munge /etc/munge /run/munge /var/lib/munge /var/log/munge
"${sudo[@]}" chmod 0700 /etc/munge /var/lib/munge /var/log/munge
"${sudo[@]}" chmod 0755 /run/munge
"${sudo[@]}" chmod 0400 /etc/munge/munge.key
if ! munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1; then
    "${sudo[@]}" -u munge /usr/sbin/munged 2>/dev/null || "${sudo[@]}" runuser -u munge -- /usr/sbin/munged
    for _ in $(seq 1 20); do
        munge -n </dev/null 2>/dev/null | unmunge >/dev/null 2>&1 && break
        sleep 0.5
    done
fi
munge -n </dev/null | unmunge >/dev/null

# slurm.conf: one node, this machine's CPUs and memory (less 512 MiB for the system)
cpus=$(nproc)
mem=$(awk '/MemTotal/ { print int($2 / 1024) - 512 }' /proc/meminfo)
conf=/etc/slurm/slurm.conf
"${sudo[@]}" mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm
"${sudo[@]}" tee "$conf" >/dev/null <<CONF
# one-node cluster on localhost for CI (.ci/slurm/setup.sh)
ClusterName=ci
SlurmctldHost=localhost
SlurmUser=root
SlurmctldPort=6817
SlurmdPort=6818
AuthType=auth/munge
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
# finished jobs stay known to scontrol for 10 minutes (no accounting database: no sacct)
MinJobAge=600
SlurmctldTimeout=30
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
NodeName=localhost CPUs=$cpus RealMemory=$mem State=UNKNOWN
# the slices of a study whose cells depend on other slices' cells wait for them, so they must
# run at the same time: every core may hold up to 4 jobs (OverSubscribe), so the 3 slices of
# the test run together on a 2-core machine
PartitionName=ci Nodes=localhost Default=YES MaxTime=INFINITE State=UP OverSubscribe=FORCE:4
CONF

if ! pgrep -x slurmctld >/dev/null; then
    "${sudo[@]}" /usr/sbin/slurmctld
fi
if ! pgrep -x slurmd >/dev/null; then
    "${sudo[@]}" /usr/sbin/slurmd
fi
for _ in $(seq 1 60); do
    state=$(sinfo -h -N -o '%T' 2>/dev/null | head -n 1 || true)
    if [[ $state == idle* || $state == mixed* || $state == allocated* ]]; then
        echo "slurm: node localhost $state ($cpus CPUs, $mem MiB)"
        exit 0
    fi
    if [[ $state == down* || $state == drain* ]]; then
        "${sudo[@]}" scontrol update nodename=localhost state=resume 2>/dev/null || true
    fi
    sleep 1
done
echo "slurm: the node did not become idle within 60 s (sinfo: ${state:-nothing})" >&2
tail -n 20 /var/log/slurm/slurmctld.log /var/log/slurm/slurmd.log >&2 || true
exit 1
