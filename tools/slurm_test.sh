#!/bin/sh
# A real one-node Slurm cluster test of fitbench's sharding.
#
#   tools/slurm_test.sh FITBENCH DATASETS WORKDIR
#
# Starts a private munged, slurmctld and slurmd on this machine (as root, config and state in
# a fresh /tmp/fitbench-slurm.XXXXXX), submits examples/slurm/fitbench_array.sbatch as a job
# array of SHARDS tasks (`sbatch --wait --array=0-2`), merges the shards with `fitbench merge`
# into WORKDIR/merged, runs `fitbench run DATASETS -o WORKDIR/single` once and compares the two
# with `diff -r`. Prints PASS or FAIL; exits 0 only on PASS. The cluster is stopped as soon as
# the array is done, and in any case on exit (trap): its jobs are cancelled, slurmctld, slurmd
# and munged are stopped, and any process carrying FITBENCH_SLURM_TEST=<its folder> in its
# environment (slurmstepd, a job's processes) is ended. Nothing of it is left running.
#
# Installs slurm-wlm and munge with apt-get if slurmctld is missing (needs root; the daemons
# need root anyway). No cgroups, no accounting database, no systemd: proctrack/linuxproc,
# task/none, SlurmUser=root.
#
# WORKDIR gets: shards/shard-I (each task's output), merged/, single/, logs/ (the tasks'
# fitbench-<jobid>_<I>.out, and cluster/ with slurm.conf and the daemons' logs), diff.txt.
# Its shards/, merged/, single/ and logs/ are emptied first.
#
# Environment (all optional):
#   FITBENCH_SLURM_SHARDS   number of array tasks (default 3)
#   FITBENCH_SLURM_TIMEOUT  seconds the array may take (default 3600)
#   FITBENCH_SLURM_PORT     slurmctld's port; slurmd uses the next one (default 16817)
#   FITBENCH_SLURM_KEEP=1   keep the /tmp/fitbench-slurm.* folder
set -eu

PATH=$PATH:/usr/sbin:/sbin
export PATH

say() { echo "slurm_test: $*"; }
now() { date +%s; }

usage() {
  echo "usage: tools/slurm_test.sh FITBENCH DATASETS WORKDIR" >&2
  echo "  FITBENCH  the fitbench binary (with run --shard I/N, --jobs and merge)" >&2
  echo "  DATASETS  the folder of dataset cards (e.g. datasets)" >&2
  echo "  WORKDIR   a folder for the outputs and logs (created)" >&2
  exit 2
}

[ $# -eq 3 ] || usage
if [ ! -x "$1" ] || [ -d "$1" ]; then echo "slurm_test: FAIL: FITBENCH=$1 is not an executable file" >&2; exit 2; fi
[ -d "$2" ] || { echo "slurm_test: FAIL: DATASETS=$2 is not a folder" >&2; exit 2; }
mkdir -p "$3"
FITBENCH=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
DATASETS=$(cd "$2" && pwd)
WORKDIR=$(cd "$3" && pwd)
REPO=$(cd "$(dirname "$0")/.." && pwd)
SBATCH_SCRIPT=$REPO/examples/slurm/fitbench_array.sbatch
SHARDS=${FITBENCH_SLURM_SHARDS:-3}
TIMEOUT=${FITBENCH_SLURM_TIMEOUT:-3600}
CTLD_PORT=${FITBENCH_SLURM_PORT:-16817}
case $SHARDS in ''|*[!0-9]*|0) echo "slurm_test: FAIL: FITBENCH_SLURM_SHARDS=$SHARDS is not a positive number" >&2; exit 2;; esac
case $TIMEOUT$CTLD_PORT in *[!0-9]*) echo "slurm_test: FAIL: FITBENCH_SLURM_TIMEOUT and FITBENCH_SLURM_PORT must be numbers" >&2; exit 2;; esac
SLURMD_PORT=$((CTLD_PORT + 1))
[ -f "$SBATCH_SCRIPT" ] || { echo "slurm_test: FAIL: $SBATCH_SCRIPT is missing" >&2; exit 2; }
case $FITBENCH$DATASETS$WORKDIR in
  *,*) echo "slurm_test: FAIL: the paths may not contain a comma (sbatch --export splits on commas)" >&2; exit 2;;
esac

T=                 # the cluster's folder, once made
MUNGED_PID='' CTLD_PID='' SLURMD_PID='' SBATCH_PID='' JOBID=''

dump_logs() {
  [ -n "$T" ] || return 0
  for f in munged.log slurmctld.log slurmd.log; do
    # slurmctld/slurmd -D also log to stderr; what failed before the log file opened is only there
    [ -s "$T/$f" ] && f=$T/$f || f=$T/${f%.log}.stderr
    [ -s "$f" ] || continue
    echo "----- $f (last 40 lines) -----" >&2
    tail -n 40 "$f" >&2
  done
  echo "----- end of logs -----" >&2
}

die() {
  echo "slurm_test: FAIL: $*" >&2
  dump_logs
  exit 1
}

# alive PID: the process runs (a zombie, i.e. exited but not yet reaped, does not count)
alive() {
  [ -n "$1" ] && kill -0 "$1" 2>/dev/null || return 1
  [ "$(sed 's/.*) //' "/proc/$1/stat" 2>/dev/null | cut -c1)" != Z ]
}

# wait_gone SECONDS PID...: wait until every PID has exited; 1 if some still run then.
wait_gone() {
  w_left=$(($1 * 5)); shift
  while [ "$w_left" -gt 0 ]; do
    w_any=
    for w_p in "$@"; do alive "$w_p" && w_any=yes; done
    [ -n "$w_any" ] || return 0
    sleep 0.2
    w_left=$((w_left - 1))
  done
  return 1
}

# stop_pids SECONDS PID...: SIGTERM, wait up to SECONDS, then SIGKILL what is left.
stop_pids() {
  s_wait=$1; shift
  for s_p in "$@"; do alive "$s_p" && kill "$s_p" 2>/dev/null; done
  wait_gone "$s_wait" "$@" && return 0
  for s_p in "$@"; do
    if alive "$s_p"; then say "pid $s_p did not stop on SIGTERM: SIGKILL"; kill -9 "$s_p" 2>/dev/null; fi
  done
  wait_gone 5 "$@" || say "pids $* still there after SIGKILL"
}

# stop_cluster: stop every job, daemon and process of this cluster; keep its logs; once.
stop_cluster() {
  [ -n "$T" ] || return 0
  set +e
  say "stopping the cluster"
  if alive "$SBATCH_PID"; then kill "$SBATCH_PID" 2>/dev/null; fi
  if alive "$CTLD_PID"; then
    if [ -n "$(squeue -h -o %i 2>/dev/null)" ]; then
      say "cancelling the jobs still queued or running"
      scancel --partition=fitbench 2>/dev/null
      c_left=30
      while [ "$c_left" -gt 0 ] && [ -n "$(squeue -h -o %i 2>/dev/null)" ]; do sleep 0.5; c_left=$((c_left - 1)); done
    fi
    scontrol shutdown >/dev/null 2>&1  # stops slurmctld and every slurmd
    wait_gone 20 $CTLD_PID $SLURMD_PID || say "slurmctld/slurmd still up 20 s after scontrol shutdown"
  fi
  stop_pids 10 $CTLD_PID $SLURMD_PID
  # Anything else that came from this cluster (slurmscriptd, slurmstepd, a job's processes)
  # carries FITBENCH_SLURM_TEST=$T in its environment.
  c_stray=
  for c_d in /proc/[0-9]*; do
    c_p=${c_d#/proc/}
    [ "$c_p" = $$ ] || [ "$c_p" = "$MUNGED_PID" ] && continue
    if tr '\0' '\n' 2>/dev/null <"$c_d/environ" | grep -qxF "FITBENCH_SLURM_TEST=$T"; then c_stray="$c_stray $c_p"; fi
  done
  if [ -n "$c_stray" ]; then
    say "stopping leftover processes:$c_stray"
    # shellcheck disable=SC2086  # a list of pids
    stop_pids 5 $c_stray
  fi
  if alive "$MUNGED_PID"; then
    munged --stop --socket="$T/munge.socket" >/dev/null 2>&1
    wait_gone 10 "$MUNGED_PID" || stop_pids 5 "$MUNGED_PID"
  fi
  for c_p in $SBATCH_PID $CTLD_PID $SLURMD_PID $MUNGED_PID; do  # reap this shell's children
    alive "$c_p" || wait "$c_p" 2>/dev/null
  done
  mkdir -p "$WORKDIR/logs/cluster"
  cp "$T"/slurm.conf "$T"/*.log "$T"/*.stderr "$WORKDIR/logs/cluster/" 2>/dev/null
  if [ "${FITBENCH_SLURM_KEEP:-}" = 1 ]; then
    say "kept $T"
  else
    rm -rf "$T"
  fi
  say "cluster stopped (daemons' logs in $WORKDIR/logs/cluster)"
  T='' MUNGED_PID='' CTLD_PID='' SLURMD_PID=''
  set -e
}

cleanup() {
  status=$?
  trap - EXIT INT TERM HUP
  stop_cluster
  exit "$status"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM
trap 'exit 129' HUP

# --- 1. Slurm and munge -----------------------------------------------------------------
missing=
for c in slurmctld slurmd sbatch sinfo squeue scontrol scancel munged munge unmunge; do
  command -v "$c" >/dev/null 2>&1 || missing="$missing $c"
done
if [ -n "$missing" ]; then
  if [ "$(id -u)" -ne 0 ]; then
    die "missing:$missing. Install them as root (apt-get install slurm-wlm munge) or run this script as root"
  fi
  say "missing:$missing; installing slurm-wlm munge with apt-get"
  t0=$(now)
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q >/dev/null || die "apt-get update failed"
  apt-get install -y -q --no-install-recommends slurm-wlm munge >/dev/null || die "apt-get install slurm-wlm munge failed"
  say "installed in $(($(now) - t0)) s: $(slurmctld -V)"
  for c in $missing; do command -v "$c" >/dev/null 2>&1 || die "$c is still missing after installing slurm-wlm munge"; done
fi
[ "$(id -u)" -eq 0 ] || die "must run as root: slurmd, slurmctld and munged are started as root (SlurmUser=root)"
say "$(slurmctld -V), $(munged -V 2>&1 | head -n 1)"

rm -rf "$WORKDIR/shards" "$WORKDIR/merged" "$WORKDIR/single" "$WORKDIR/logs" "$WORKDIR/diff.txt"
mkdir -p "$WORKDIR/shards" "$WORKDIR/logs"

# --- 2. munged, private: its own key and socket -----------------------------------------
t_start=$(now)
T=$(mktemp -d /tmp/fitbench-slurm.XXXXXX)
chmod 755 "$T"   # munged refuses a socket in a folder that others cannot traverse
mkdir -p "$T/state" "$T/spool"
HOST=$(hostname -s)
[ -n "$HOST" ] || die "hostname -s is empty"
getent hosts "$HOST" >/dev/null 2>&1 || say "note: $HOST does not resolve; the cluster uses 127.0.0.1 and does not need it"
CPUS=$(nproc)
say "cluster folder $T, node $HOST with $CPUS CPUs, ports $CTLD_PORT/$SLURMD_PORT"
mungekey --create --keyfile="$T/munge.key" >/dev/null 2>&1 ||
  { dd if=/dev/urandom of="$T/munge.key" bs=1024 count=1 2>/dev/null && chmod 600 "$T/munge.key"; } ||
  die "cannot create a munge key in $T"
FITBENCH_SLURM_TEST=$T munged --foreground --socket="$T/munge.socket" --key-file="$T/munge.key" \
  --pid-file="$T/munged.pid" --seed-file="$T/munged.seed" >"$T/munged.log" 2>&1 &
MUNGED_PID=$!
i=0
until [ -S "$T/munge.socket" ] && munge -n --socket="$T/munge.socket" 2>/dev/null | unmunge --socket="$T/munge.socket" >/dev/null 2>&1; do
  alive "$MUNGED_PID" || die "munged exited at start"
  i=$((i + 1)); [ "$i" -lt 50 ] || die "munged did not answer within 10 s"
  sleep 0.2
done
say "munged up (pid $MUNGED_PID, socket $T/munge.socket)"

# --- 3. slurm.conf, slurmctld, slurmd ---------------------------------------------------
cat > "$T/slurm.conf" <<EOF
# One-node cluster of tools/slurm_test.sh: no cgroups, no accounting, everything as root.
ClusterName=fitbench
SlurmctldHost=$HOST(127.0.0.1)
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$T/munge.socket
CredType=cred/munge
MpiDefault=none
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MinJobAge=$((TIMEOUT + 600))
MailProg=/bin/true
StateSaveLocation=$T/state
SlurmdSpoolDir=$T/spool
SlurmctldPidFile=$T/slurmctld.pid
SlurmdPidFile=$T/slurmd.pid
SlurmctldLogFile=$T/slurmctld.log
SlurmdLogFile=$T/slurmd.log
NodeName=$HOST NodeAddr=127.0.0.1 CPUs=$CPUS State=UNKNOWN
PartitionName=fitbench Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
SLURM_CONF=$T/slurm.conf
export SLURM_CONF
FITBENCH_SLURM_TEST=$T slurmctld -D -f "$SLURM_CONF" >"$T/slurmctld.stderr" 2>&1 &
CTLD_PID=$!
FITBENCH_SLURM_TEST=$T slurmd -D -f "$SLURM_CONF" -N "$HOST" >"$T/slurmd.stderr" 2>&1 &
SLURMD_PID=$!
say "slurmctld (pid $CTLD_PID) and slurmd (pid $SLURMD_PID) started; waiting for $HOST to be idle"
state=
while :; do
  alive "$CTLD_PID" || die "slurmctld exited at start"
  alive "$SLURMD_PID" || die "slurmd exited at start"
  state=$(sinfo -h -N -n "$HOST" -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  if [ $(($(now) - t_start)) -ge 60 ]; then
    sinfo -N -l >&2 || true
    scontrol show node "$HOST" >&2 || true
    die "node $HOST not idle after 60 s (state '${state:-no answer from slurmctld}')"
  fi
  sleep 0.5
done
t_up=$(now)
say "cluster up in $((t_up - t_start)) s:"
sinfo

# --- 4. the job array ---------------------------------------------------------------------
say "sbatch --wait --array=0-$((SHARDS - 1)) --chdir=$WORKDIR/logs --export=ALL,FITBENCH=$FITBENCH,DATASETS=$DATASETS,OUT=$WORKDIR/shards $SBATCH_SCRIPT"
FITBENCH_SLURM_TEST=$T sbatch --parsable --wait --array="0-$((SHARDS - 1))" --chdir="$WORKDIR/logs" \
  --export="ALL,FITBENCH=$FITBENCH,DATASETS=$DATASETS,OUT=$WORKDIR/shards" \
  "$SBATCH_SCRIPT" >"$T/sbatch.out" 2>"$T/sbatch.err" &
SBATCH_PID=$!
last=0
while alive "$SBATCH_PID"; do
  if [ -z "$JOBID" ] && [ -s "$T/sbatch.out" ]; then
    JOBID=$(cut -d';' -f1 < "$T/sbatch.out")
    say "submitted job array $JOBID"
  fi
  alive "$CTLD_PID" || die "slurmctld exited while the array ran"
  alive "$SLURMD_PID" || die "slurmd exited while the array ran"
  t=$(($(now) - t_up))
  [ "$t" -lt "$TIMEOUT" ] || die "the job array did not finish within $TIMEOUT s (FITBENCH_SLURM_TIMEOUT)"
  if [ $((t - last)) -ge 10 ]; then
    last=$t
    say "${t}s: $(squeue -h -o '%i:%T' 2>/dev/null | tr '\n' ' ')"
  fi
  sleep 1
done
sbatch_rc=0
wait "$SBATCH_PID" || sbatch_rc=$?
SBATCH_PID=
t_done=$(now)
[ -n "$JOBID" ] || JOBID=$(cut -d';' -f1 < "$T/sbatch.out" 2>/dev/null || true)
cat "$T/sbatch.err" >&2
[ -n "$JOBID" ] || die "sbatch did not submit the job array (status $sbatch_rc)"
say "job array $JOBID finished in $((t_done - t_up)) s; sbatch --wait exit status $sbatch_rc"

# Every task: COMPLETED with exit code 0 (slurmctld keeps finished jobs for MinJobAge, > TIMEOUT),
# its log ends with the script's "done" line, and its shard folder exists.
scontrol -o show job "$JOBID" >"$T/jobs.txt" 2>&1 || true
bad=
i=0
while [ "$i" -lt "$SHARDS" ]; do
  line=$(grep " ArrayTaskId=$i " "$T/jobs.txt" || true)
  st=$(echo "$line" | sed -n 's/.* JobState=\([^ ]*\).*/\1/p')
  ec=$(echo "$line" | sed -n 's/.* ExitCode=\([^ ]*\).*/\1/p')
  log=$WORKDIR/logs/fitbench-${JOBID}_$i.out
  ok=yes
  [ "$st" = COMPLETED ] && [ "$ec" = 0:0 ] || ok=no
  grep -qxF "fitbench_array: shard $i/$SHARDS done" "$log" 2>/dev/null || ok=no
  [ -d "$WORKDIR/shards/shard-$i" ] || ok=no
  say "task $i: state ${st:-?}, exit code ${ec:-?}, log $log: $ok"
  if [ "$ok" = no ]; then
    bad="$bad $i"
    echo "----- $log -----" >&2
    tail -n 30 "$log" >&2 2>/dev/null || echo "(no log)" >&2
  fi
  i=$((i + 1))
done
[ "$sbatch_rc" -eq 0 ] || die "sbatch --wait exited with $sbatch_rc: the highest exit code of the array's tasks (failed:${bad:- ?})"
[ -z "$bad" ] || die "array task(s)$bad did not succeed"

stop_cluster

# --- 5. merge, the unsharded run, and the comparison -------------------------------------
set --
i=0
while [ "$i" -lt "$SHARDS" ]; do set -- "$@" "$WORKDIR/shards/shard-$i"; i=$((i + 1)); done
say "$FITBENCH merge $* -o $WORKDIR/merged"
"$FITBENCH" merge "$@" -o "$WORKDIR/merged" || die "fitbench merge failed"
say "$FITBENCH run $DATASETS -o $WORKDIR/single"
t0=$(now)
"$FITBENCH" run "$DATASETS" -o "$WORKDIR/single" || die "the unsharded fitbench run failed"
say "unsharded run took $(($(now) - t0)) s"
if diff -r "$WORKDIR/single" "$WORKDIR/merged" >"$WORKDIR/diff.txt" 2>&1; then
  nfiles=$(find "$WORKDIR/merged" -type f | wc -l)
  say "PASS: the merge of $SHARDS Slurm array shards equals the unsharded run byte for byte ($nfiles files; cluster up $((t_up - t_start)) s, array $((t_done - t_up)) s)"
else
  head -n 40 "$WORKDIR/diff.txt" >&2
  echo "slurm_test: FAIL: $WORKDIR/merged differs from $WORKDIR/single (diff -r in $WORKDIR/diff.txt)" >&2
  exit 1
fi
