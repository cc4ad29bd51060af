#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# Runs a command against a single-node Slurm brought up for it, then takes the cluster down:
#   with_slurm.sh COMMAND [ARGS...]
# Installs Debian's slurm-wlm and munge when they are missing (as root; without root and
# without the packages it exits 77, which ctest reports as skipped). munged, slurmctld and
# slurmd run with every file in one temporary folder, on free ports, as root (no systemd,
# no cgroups, no accounting). COMMAND sees SLURM_CONF. Every wait is bounded, so a daemon
# that dies fails the run instead of hanging it; at the end the jobs are cancelled and the
# daemons stopped by their pid files, and only the temporary folder is removed.
set -uo pipefail

log() { echo "with_slurm: $*" >&2; }
t0=$(date +%s.%N)
elapsed() { awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }

need=()
command -v slurmctld >/dev/null 2>&1 && command -v slurmd >/dev/null 2>&1 && command -v sbatch >/dev/null 2>&1 ||
  need+=(slurm-wlm)
command -v munged >/dev/null 2>&1 || need+=(munge)
if [ "${#need[@]}" -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ] || ! command -v apt-get >/dev/null 2>&1; then
    log "Slurm is not installed (${need[*]}) and this is not root with apt-get: skipping"
    exit 77
  fi
  log "installing ${need[*]} (Debian packages)"
  export DEBIAN_FRONTEND=noninteractive
  if ! apt-get -o DPkg::Lock::Timeout=300 install -y -q --no-install-recommends slurm-wlm munge >&2; then
    apt-get -o DPkg::Lock::Timeout=300 update -q >&2 &&
      apt-get -o DPkg::Lock::Timeout=300 install -y -q --no-install-recommends slurm-wlm munge >&2 ||
      { log "cannot install slurm-wlm munge"; exit 1; }
  fi
  log "installed in $(elapsed) s"
fi
if [ "$(id -u)" -ne 0 ]; then
  log "the test cluster runs its daemons as root: skipping (not root)"
  exit 77
fi

dir=$(mktemp -d /tmp/hairsr-slurm.XXXXXX) || exit 1
chmod 0755 "$dir"
mkdir -p "$dir/etc" "$dir/munge" "$dir/munge-key" "$dir/ctld" "$dir/spool" "$dir/log" "$dir/run"
chmod 0755 "$dir/munge"
chmod 0700 "$dir/munge-key"
export SLURM_CONF="$dir/etc/slurm.conf"

stop_pidfile() {  # stop_pidfile FILE: TERM, then KILL after 5 s, the process named in FILE
  local f=$1 pid i
  [ -s "$f" ] || return 0
  pid=$(cat "$f" 2>/dev/null) || return 0
  [ -n "$pid" ] && kill -0 "$pid" 2>/dev/null || return 0
  kill -TERM "$pid" 2>/dev/null
  for i in $(seq 50); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
  kill -KILL "$pid" 2>/dev/null
}

cleanup() {
  local rc=$?
  trap - EXIT INT TERM
  if [ -s "$dir/run/slurmctld.pid" ]; then
    timeout -s KILL 10 scancel --full --quiet --user=root >/dev/null 2>&1
    timeout -s KILL 10 scontrol shutdown >/dev/null 2>&1
    for i in $(seq 50); do
      [ -s "$dir/run/slurmctld.pid" ] && kill -0 "$(cat "$dir/run/slurmctld.pid")" 2>/dev/null || break
      sleep 0.1
    done
  fi
  stop_pidfile "$dir/run/slurmd.pid"
  stop_pidfile "$dir/run/slurmctld.pid"
  stop_pidfile "$dir/munge/munged.pid"
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 77 ]; then
    for f in "$dir"/log/*.log; do
      [ -f "$f" ] && { log "--- tail of $f"; tail -n 20 "$f" >&2; }
    done
  fi
  rm -rf "$dir"
  log "cluster down; total $(elapsed) s"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# A port nobody listens on (IPv4 or IPv6), from /proc/net/tcp*.
listening() {
  local f sl local_addr rem st
  for f in /proc/net/tcp /proc/net/tcp6; do
    [ -r "$f" ] || continue
    while read -r sl local_addr rem st _; do
      [ "$st" = "0A" ] && echo "$((16#${local_addr##*:}))"
    done < <(tail -n +2 "$f")
  done
}
free_port() {
  local used p
  used=$(listening)
  for _ in $(seq 200); do
    p=$(( 20000 + RANDOM % 30000 ))
    if ! grep -qx "$p" <<<"$used" && ! grep -qx "$p" <<<"${taken:-}"; then taken="${taken:-} $p"; echo "$p"; return 0; fi
  done
  return 1
}
ctld_port=$(free_port) && slurmd_port=$(free_port) || { log "no free port"; exit 1; }

# munge: a fresh key for this cluster only.
head -c 1024 /dev/urandom >"$dir/munge-key/munge.key"
chmod 0600 "$dir/munge-key/munge.key"
munged --force --socket="$dir/munge/munge.socket.2" --key-file="$dir/munge-key/munge.key" \
  --pid-file="$dir/munge/munged.pid" --log-file="$dir/log/munged.log" --seed-file="$dir/munge/munged.seed" ||
  { log "munged did not start"; exit 1; }

cat >"$SLURM_CONF" <<EOF
ClusterName=hairsrtest
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$dir/munge/munge.socket.2
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$dir/log/jobcomp.txt
MpiDefault=none
MailProg=/bin/true
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MinJobAge=600
KillWait=5
SchedulerParameters=batch_sched_delay=0,sched_interval=5
DependencyParameters=kill_invalid_depend
StateSaveLocation=$dir/ctld
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmdParameters=config_overrides
NodeName=localhost NodeAddr=127.0.0.1 CPUs=8 RealMemory=4096 State=UNKNOWN
PartitionName=debug Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF

slurmctld -f "$SLURM_CONF" >/dev/null 2>&1 || { log "slurmctld did not start"; exit 1; }
slurmd -f "$SLURM_CONF" -N localhost >/dev/null 2>&1 || { log "slurmd did not start"; exit 1; }

# Up when the node is idle (bounded: 30 s).
up=0
for i in $(seq 120); do
  state=$(timeout -s KILL 5 sinfo -h -N -o '%T' 2>/dev/null | head -n 1)
  case "$state" in idle*|mixed*|allocated*) up=1; break ;; esac
  sleep 0.25
done
[ "$up" -eq 1 ] || { log "the node did not come up (state '${state:-none}')"; exit 1; }
log "cluster up in $(elapsed) s (ports $ctld_port, $slurmd_port; state in $dir)"

# The command gets a bounded time of its own (below ctest's timeout), so this script always
# lives to take the cluster down.
t1=$(date +%s.%N)
timeout -s KILL "${HAIRSR_SLURM_TEST_LIMIT:-480}" "$@" &
wait $!
rc=$?
log "command finished (exit $rc) in $(awk -v a="$t1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }') s"
exit "$rc"
