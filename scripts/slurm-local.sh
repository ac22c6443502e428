#!/bin/bash
# A real one-node Slurm on this machine, for the cluster integration test (tests/cluster/) and
# for trying `grainlab study --slurm` by hand:
#
#   scripts/slurm-local.sh start    # munged, MariaDB, slurmdbd, slurmctld, slurmd; waits until idle
#   scripts/slurm-local.sh status
#   scripts/slurm-local.sh stop     # stops the daemons this script started
#
# Debian's slurm-wlm, slurmdbd, munge and mariadb-server (scripts/install-deps.sh installs them).
# The node is this machine as `slurmd -C` reports it; accounting goes to slurmdbd so that
# `sacct` lists every job, its dependency order and its states. Daemons run as root, started by
# hand (no systemd needed), with their files under /var/lib/grainlab-slurm.
set -euo pipefail

state=/var/lib/grainlab-slurm
conf=/etc/slurm
cluster=grainlab
node=$(hostname -s)

wait_for() {  # wait_for SECONDS DESCRIPTION COMMAND...
  local seconds=$1 what=$2; shift 2
  for _ in $(seq $((seconds * 5))); do
    if "$@" >/dev/null 2>&1; then return 0; fi
    sleep 0.2
  done
  echo "slurm-local: $what did not come up in $seconds s" >&2
  return 1
}

write_config() {
  mkdir -p "$state"/{slurmctld,slurmd,log,run} "$conf"
  local hardware
  hardware=$(slurmd -C | head -1 | sed 's/^NodeName=[^ ]* //')
  cat > "$conf/slurm.conf" <<EOF
# Written by grainlab scripts/slurm-local.sh: one node, this machine.
ClusterName=$cluster
SlurmctldHost=$node
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
# A requeued job waits cred_expire seconds before it starts again (default 120).
AuthInfo=cred_expire=10
StateSaveLocation=$state/slurmctld
SlurmdSpoolDir=$state/slurmd
SlurmctldPidFile=$state/run/slurmctld.pid
SlurmdPidFile=$state/run/slurmd.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
JobRequeue=1
KillWait=10
MinJobAge=600
ReturnToService=2
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=localhost
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MpiDefault=none
NodeName=$node $hardware State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
  cat > "$conf/slurmdbd.conf" <<EOF
# Written by grainlab scripts/slurm-local.sh.
AuthType=auth/munge
DbdHost=localhost
SlurmUser=root
PidFile=$state/run/slurmdbd.pid
LogFile=$state/log/slurmdbd.log
StorageType=accounting_storage/mysql
StorageHost=localhost
StorageUser=slurm
StoragePass=grainlab-local
StorageLoc=slurm_acct_db
EOF
  chmod 600 "$conf/slurmdbd.conf"
}

start() {
  write_config
  # munge: the key comes with the package; the daemon runs as its own user.
  mkdir -p /run/munge && chown munge:munge /run/munge
  if ! munge -n >/dev/null 2>&1; then
    runuser -u munge -- /usr/sbin/munged --force
    wait_for 10 munged munge -n
  fi
  # MariaDB and the accounting database.
  if ! mysqladmin ping >/dev/null 2>&1; then
    mkdir -p /run/mysqld && chown mysql:mysql /run/mysqld
    (mysqld_safe --skip-syslog > "$state/log/mysqld.out" 2>&1 &)
    wait_for 60 MariaDB mysqladmin ping
  fi
  mysql -e "CREATE DATABASE IF NOT EXISTS slurm_acct_db;
            CREATE USER IF NOT EXISTS 'slurm'@'localhost' IDENTIFIED BY 'grainlab-local';
            GRANT ALL ON slurm_acct_db.* TO 'slurm'@'localhost'; FLUSH PRIVILEGES;"
  if ! pgrep -x slurmdbd >/dev/null; then
    slurmdbd
    wait_for 30 slurmdbd sacctmgr -n list cluster
  fi
  if ! sacctmgr -n -P list cluster format=cluster | grep -qx "$cluster"; then
    sacctmgr -i add cluster "$cluster" >/dev/null
  fi
  pgrep -x slurmctld >/dev/null || slurmctld
  wait_for 30 slurmctld scontrol ping
  pgrep -x slurmd >/dev/null || slurmd
  # The node registers as idle (ReturnToService=2); a node left down by an earlier run is resumed.
  scontrol update nodename="$node" state=resume >/dev/null 2>&1 || true
  wait_for 60 "the node $node" bash -c "sinfo -h -n $node -o %t | grep -Eq '^(idle|mix|alloc)'"
  echo "slurm-local: cluster $cluster, node $node ($(sinfo -h -n "$node" -o '%c CPUs, %m MB')), partition local"
}

stop() {
  for daemon in slurmd slurmctld slurmdbd; do
    pkill -x "$daemon" 2>/dev/null || true
  done
  for daemon in slurmd slurmctld slurmdbd; do
    for _ in $(seq 50); do pgrep -x "$daemon" >/dev/null || break; sleep 0.2; done
  done
  mysqladmin shutdown 2>/dev/null || true
  pkill -x munged 2>/dev/null || true
  echo "slurm-local: stopped"
}

case "${1:-}" in
  start) start ;;
  stop) stop ;;
  status) scontrol ping && sinfo && squeue ;;
  *) echo "usage: $0 start|stop|status" >&2; exit 2 ;;
esac
