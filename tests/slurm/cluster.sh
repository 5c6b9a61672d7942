#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, for tests: `cluster.sh start` installs Debian's
# slurm-wlm and munge when absent (needs root and apt), writes a private configuration under
# $SLURM_TEST_DIR, starts munged, slurmctld and slurmd, and waits for the node to be idle;
# `cluster.sh stop` stops exactly the daemons `start` started (`stop --force`: the test
# cluster's daemons, whoever started them). Exit code 77 means "cannot run
# here" (no root, no apt, install failed): callers skip with the message printed.
set -euo pipefail
SLURM_TEST_DIR="${SLURM_TEST_DIR:-/var/tmp/uav-isac-slurm}"
CONF="$SLURM_TEST_DIR/slurm.conf"
export SLURM_CONF="$CONF"

skip() { echo "SKIP (slurm): $*" >&2; exit 77; }

install() {
  if command -v slurmctld >/dev/null && command -v slurmd >/dev/null \
     && command -v munged >/dev/null && command -v sbatch >/dev/null; then
    return
  fi
  [ "$(id -u)" = 0 ] || skip "slurm-wlm is not installed and installing it needs root"
  command -v apt-get >/dev/null || skip "slurm-wlm is not installed and there is no apt-get"
  echo "installing slurm-wlm and munge from Debian's packages" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y -q slurm-wlm munge >"$SLURM_TEST_DIR/apt.log" 2>&1 \
    || { apt-get update -q >>"$SLURM_TEST_DIR/apt.log" 2>&1 \
         && apt-get install -y -q slurm-wlm munge >>"$SLURM_TEST_DIR/apt.log" 2>&1; } \
    || skip "apt-get install slurm-wlm munge failed (see $SLURM_TEST_DIR/apt.log)"
}

start_munge() {
  if pgrep -x munged >/dev/null; then return; fi
  mkdir -p /etc/munge /var/lib/munge /var/log/munge /run/munge
  if [ ! -s /etc/munge/munge.key ]; then
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1024 count=1 status=none
  fi
  chown -R munge:munge /etc/munge /var/lib/munge /var/log/munge /run/munge
  chmod 400 /etc/munge/munge.key
  chmod 700 /etc/munge
  su -s /bin/sh munge -c "/usr/sbin/munged" || skip "munged did not start"
  touch "$SLURM_TEST_DIR/started-munged"
}

write_conf() {
  local host node
  host="$(hostname -s)"
  node="$(slurmd -C | head -n1)"
  mkdir -p "$SLURM_TEST_DIR"/{state,spool,log}
  cat >"$CONF" <<EOF
ClusterName=uavisactest
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
ProctrackType=proctrack/pgid
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
ReturnToService=2
JobRequeue=1
KillWait=30
MinJobAge=600
SlurmctldPidFile=$SLURM_TEST_DIR/slurmctld.pid
SlurmdPidFile=$SLURM_TEST_DIR/slurmd.pid
StateSaveLocation=$SLURM_TEST_DIR/state
SlurmdSpoolDir=$SLURM_TEST_DIR/spool
SlurmctldLogFile=$SLURM_TEST_DIR/log/slurmctld.log
SlurmdLogFile=$SLURM_TEST_DIR/log/slurmd.log
$node
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}

start() {
  mkdir -p "$SLURM_TEST_DIR" 2>/dev/null || skip "cannot create $SLURM_TEST_DIR"
  install
  [ "$(id -u)" = 0 ] || skip "starting munged, slurmctld and slurmd needs root"
  start_munge
  write_conf
  if [ -f "$SLURM_TEST_DIR/slurmctld.pid" ] && kill -0 "$(cat "$SLURM_TEST_DIR/slurmctld.pid")" 2>/dev/null; then
    echo "slurm test cluster already running" >&2
  else
    rm -rf "$SLURM_TEST_DIR/state"/* "$SLURM_TEST_DIR/spool"/*
    slurmctld -f "$CONF" || skip "slurmctld did not start (see $SLURM_TEST_DIR/log)"
    slurmd -f "$CONF" || skip "slurmd did not start (see $SLURM_TEST_DIR/log)"
    touch "$SLURM_TEST_DIR/started-slurm"
  fi
  for _ in $(seq 1 60); do
    if sinfo -h -o '%t' 2>/dev/null | grep -qx idle; then
      echo "slurm test cluster up: $(sinfo -h -o '%N %c CPUs %t')" >&2
      return
    fi
    sleep 1
  done
  skip "the node did not become idle within 60 s (see $SLURM_TEST_DIR/log)"
}

# Stops only what `start` started (a cluster that was already up is left running).
stop() {
  [ -f "$SLURM_TEST_DIR/started-slurm" ] || [ "${1:-}" = --force ] || return 0
  rm -f "$SLURM_TEST_DIR/started-slurm"
  for d in slurmd slurmctld; do
    local pidf="$SLURM_TEST_DIR/$d.pid"
    if [ -f "$pidf" ]; then
      kill "$(cat "$pidf")" 2>/dev/null || true
      rm -f "$pidf"
    fi
  done
  if [ -f "$SLURM_TEST_DIR/started-munged" ]; then
    pkill -x munged 2>/dev/null || true
    rm -f "$SLURM_TEST_DIR/started-munged"
  fi
}

case "${1:-}" in
  start) start ;;
  stop) stop "${2:-}" ;;
  *) echo "usage: $0 start | stop [--force]" >&2; exit 2 ;;
esac
