#!/usr/bin/env bash
# A single-node Slurm on this machine (Debian's slurm-wlm + munge; root, no systemd):
# munged, slurmctld and slurmd started by hand with a generated slurm.conf, one partition
# `debug` holding this node with all its cores. For testing scripts/slurm/region.sbatch.
#
#   scripts/slurm/local-cluster.sh install   # apt-get install slurm-wlm munge (if missing)
#   scripts/slurm/local-cluster.sh start     # prints `export SLURM_CONF=...`; waits for `idle`
#   scripts/slurm/local-cluster.sh stop      # stops the daemons it started
#   scripts/slurm/local-cluster.sh status
#
# Everything lives in $STRIDER_SLURM_DIR (default /tmp/strider-slurm): slurm.conf, state,
# spool, pid and log files. Ports $STRIDER_SLURM_PORT and the next (default 16817, 16818).
set -euo pipefail
DIR=${STRIDER_SLURM_DIR:-/tmp/strider-slurm}
PORT=${STRIDER_SLURM_PORT:-16817}
CONF=$DIR/slurm.conf
export SLURM_CONF=$CONF

install() {
    if command -v slurmctld >/dev/null && command -v munged >/dev/null; then
        return
    fi
    local sudo=""
    [ "$(id -u)" -ne 0 ] && sudo=sudo
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq slurm-wlm munge >/dev/null
}

write_conf() {
    local host cpus mem
    host=$(hostname -s)
    cpus=$(nproc --all)
    mem=$(awk '/MemTotal/ {print int($2 / 1024 * 0.9)}' /proc/meminfo)
    mkdir -p "$DIR"/{state,spool,run,log}
    cat >"$CONF" <<CONF
ClusterName=strider-local
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/run/slurmctld.pid
SlurmdPidFile=$DIR/run/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
}

start_munge() {
    if munge -n 2>/dev/null | unmunge >/dev/null 2>&1; then
        return # a munged is already serving
    fi
    if [ ! -f /etc/munge/munge.key ]; then
        mungekey --create 2>/dev/null || /usr/sbin/create-munge-key -f
    fi
    mkdir -p /run/munge /var/log/munge /var/lib/munge
    chown munge:munge /etc/munge/munge.key /run/munge /var/log/munge /var/lib/munge
    chmod 400 /etc/munge/munge.key
    su -s /bin/sh munge -c 'munged --force'
    touch "$DIR/run/munged.ours"
    for _ in $(seq 50); do
        munge -n | unmunge >/dev/null 2>&1 && return
        sleep 0.1
    done
    echo "munged did not come up" >&2
    exit 1
}

alive() { [ -f "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null; }

start() {
    install
    write_conf
    start_munge
    alive "$DIR/run/slurmctld.pid" || slurmctld -f "$CONF"
    alive "$DIR/run/slurmd.pid" || slurmd -f "$CONF"
    for _ in $(seq 120); do
        if sinfo -h -o %t 2>/dev/null | grep -q idle; then
            echo "export SLURM_CONF=$CONF"
            return
        fi
        sleep 0.5
    done
    echo "the node did not become idle; logs in $DIR/log" >&2
    sinfo >&2 || true
    exit 1
}

stop() {
    for d in slurmd slurmctld; do
        if alive "$DIR/run/$d.pid"; then
            kill "$(cat "$DIR/run/$d.pid")"
        fi
    done
    if [ -f "$DIR/run/munged.ours" ] && [ -f /run/munge/munged.pid ]; then
        kill "$(cat /run/munge/munged.pid)" 2>/dev/null || true
        rm -f "$DIR/run/munged.ours"
    fi
}

case "${1:-}" in
install) install ;;
start) start ;;
stop) stop ;;
status) sinfo && squeue ;;
*)
    echo "usage: $0 install|start|stop|status" >&2
    exit 2
    ;;
esac
