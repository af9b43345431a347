#!/usr/bin/env bash
# A one-node Slurm cluster on loopback for the distributed test: munge, slurmctld and slurmd,
# started directly (no systemd), all state under STATE_DIR. Writes STATE_DIR/slurm.conf and
# STATE_DIR/started (one "name pid" line per daemon this script started; a munged that was
# already running is used and not listed, so the caller stops only what was started here).
# Usage: slurm_start.sh STATE_DIR
set -euo pipefail
state=${1:?usage: slurm_start.sh STATE_DIR}
mkdir -p "$state"/{spool,ctld,log}
: > "$state/started"
host=$(hostname -s)

# munge: a key (created once per machine), its directories, the daemon
if [ ! -f /etc/munge/munge.key ]; then
    dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null
fi
chown munge:munge /etc/munge/munge.key
chmod 400 /etc/munge/munge.key
mkdir -p /run/munge /var/log/munge /var/lib/munge
chown munge:munge /run/munge /var/log/munge /var/lib/munge
if ! pgrep -x munged >/dev/null; then
    su -s /bin/sh munge -c /usr/sbin/munged
    for _ in $(seq 1 50); do [ -s /run/munge/munged.pid ] && break; sleep 0.1; done
    echo "munged $(cat /run/munge/munged.pid)" >> "$state/started"
fi

cat > "$state/slurm.conf" <<CONF
ClusterName=polebench
SlurmctldHost=${host}(127.0.0.1)
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/spool
SlurmctldPidFile=$state/slurmctld.pid
SlurmdPidFile=$state/slurmd.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
MpiDefault=none
NodeName=${host} NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=debug Nodes=${host} Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$state/slurm.conf"
/usr/sbin/slurmctld -f "$SLURM_CONF"
for _ in $(seq 1 50); do [ -s "$state/slurmctld.pid" ] && break; sleep 0.1; done
echo "slurmctld $(cat "$state/slurmctld.pid")" >> "$state/started"
/usr/sbin/slurmd -f "$SLURM_CONF"
for _ in $(seq 1 50); do [ -s "$state/slurmd.pid" ] && break; sleep 0.1; done
echo "slurmd $(cat "$state/slurmd.pid")" >> "$state/started"
for _ in $(seq 1 60); do
    if sinfo -h -o %T 2>/dev/null | grep -q idle; then echo "slurm up: $SLURM_CONF"; exit 0; fi
    sleep 1
done
echo "slurm did not come up (logs in $state/log)" >&2
exit 1
