# shellcheck shell=bash
#
# slurm_cluster.sh - throw-away single-node Slurm cluster for tests.
#
# Source this file from a bash test script, then:
#
#   if reason=$(slurm_cluster_skip_reason); then echo "SKIP: $reason"; exit 77; fi
#   trap slurm_cluster_stop EXIT
#   slurm_cluster_start /tmp/some-scratch-dir || exit 1
#   id=$(sbatch --parsable --array=0-2 --wrap 'echo $SLURM_ARRAY_TASK_ID')
#   slurm_wait_job "$id" 120
#
# After a successful start: SLURM_CONF=DIR/slurm.conf (exported),
# SLURM_CLUSTER_DIR, SLURM_CLUSTER_NODE (the node name), the daemons' pids in
# SLURM_CLUSTER_{MUNGED,SLURMCTLD,SLURMD}_PID and DIR/run/*.pid, and
# SLURM_CLUSTER_START_SECONDS (start to node idle).  Logs are in DIR/log.
# SLURM_CLUSTER_START_TIMEOUT (default 60 s) bounds the wait for the node.
#
# Why it looks like this:
#  * No systemd and no system-wide state: munged and the Slurm daemons are
#    started by hand and everything they touch (munge key, socket, pid/seed/log
#    files, slurm.conf, StateSaveLocation, SlurmdSpoolDir, logs) lives in the
#    scratch folder.  /etc/munge, /run/munge, /etc/slurm, /var/spool/slurm are
#    never used, so a system-installed cluster (if any) is neither used nor
#    disturbed.
#  * Ports: SlurmctldPort/SlurmdPort are picked at start among free TCP ports
#    (never the defaults 6817/6818), so several test runs, or a real Slurm on
#    the same host, do not collide.
#  * SLURM_CONF is exported, so the sbatch/squeue/scontrol the caller runs
#    afterwards talk to this cluster (and use its munge socket via AuthInfo).
#  * No cgroups: proctrack/linuxproc, task/none and jobacct_gather/none load no
#    cgroup plugin (containers often have no usable cgroup hierarchy), so no
#    cgroup.conf is needed.  No accounting: finished jobs are looked up with
#    `scontrol show job`, which works because MinJobAge is long.
#  * Root only: with SlurmUser=SlurmdUser=root jobs run as root and no slurm
#    user is needed.
#
# Requeue note (checked with Slurm 22.05.8): `scontrol requeue JOB_TASK` on a
# running task kills it (state COMPLETING, then PENDING, Restarts=1) and sets
# its EligibleTime to now + 120 s (Reason=BeginTime): slurmctld delays every
# requeued batch job by 2 minutes.  The task is not held, so `scontrol
# release` does not help (that is only for `scontrol requeuehold`).  To let it
# run again at once, once it shows PENDING:
#     scontrol update jobid="${array_id}_1" starttime=now
# ("begintime=now" is refused: "Update of this parameter is not supported").
# It then starts as soon as a CPU is free (Reason=Resources until then).

SLURM_CLUSTER_DIR=${SLURM_CLUSTER_DIR:-}
SLURM_CLUSTER_MUNGED_PID=${SLURM_CLUSTER_MUNGED_PID:-}
SLURM_CLUSTER_SLURMCTLD_PID=${SLURM_CLUSTER_SLURMCTLD_PID:-}
SLURM_CLUSTER_SLURMD_PID=${SLURM_CLUSTER_SLURMD_PID:-}
SLURM_CLUSTER_NODE=${SLURM_CLUSTER_NODE:-}

# Print a reason and return 0 if a cluster cannot be started here.
slurm_cluster_skip_reason() {
    if [ "$(id -u)" != 0 ]; then
        echo "not running as root (needed to run munged/slurmd as root)"
        return 0
    fi
    local b
    for b in slurmctld slurmd munged mungekey sbatch squeue scontrol sinfo; do
        if ! command -v "$b" >/dev/null 2>&1 &&
           ! [ -x "/usr/sbin/$b" ] && ! [ -x "/sbin/$b" ]; then
            echo "'$b' not found (install slurm-wlm and munge)"
            return 0
        fi
    done
    if ! command -v hostname >/dev/null 2>&1; then
        echo "'hostname' not found"
        return 0
    fi
    return 1
}

# --- internal helpers ------------------------------------------------------

# Is TCP port $1 free (nothing bound to it, IPv4 or IPv6)?
_slurm_cluster_port_free() {
    local port=$1
    if command -v python3 >/dev/null 2>&1; then
        python3 - "$port" <<'EOF' 2>/dev/null
import socket, sys
p = int(sys.argv[1])
s = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
try:
    s.bind(("0.0.0.0", p))
except OSError:
    sys.exit(1)
finally:
    s.close()
EOF
        return
    fi
    # Fallback: look for the port in the local_address column of /proc/net/tcp*.
    local hex f
    hex=$(printf '%04X' "$port")
    for f in /proc/net/tcp /proc/net/tcp6; do
        [ -r "$f" ] || continue
        if awk -v h=":$hex" 'NR > 1 && substr($2, length($2) - 4) == h { found = 1 }
                             END { exit !found }' "$f"; then
            return 1
        fi
    done
    return 0
}

# Print a free TCP port in 20000..59999 other than the ones given as args.
_slurm_cluster_pick_port() {
    local port i ex ok
    for ((i = 0; i < 200; i++)); do
        port=$((20000 + (RANDOM * 32768 + RANDOM) % 40000))
        ok=1
        for ex in 6817 6818 6819 "$@"; do
            [ "$port" = "$ex" ] && ok=0
        done
        [ "$ok" = 1 ] && _slurm_cluster_port_free "$port" && { echo "$port"; return 0; }
    done
    return 1
}

_slurm_cluster_find() {  # path of a binary, also in sbin dirs not in PATH
    command -v "$1" 2>/dev/null && return 0
    local d
    for d in /usr/sbin /sbin /usr/local/sbin; do
        [ -x "$d/$1" ] && { echo "$d/$1"; return 0; }
    done
    return 1
}

# Is pid $1 alive (a zombie counts as dead)?
_slurm_cluster_alive() {
    local pid=$1 state
    [ -n "$pid" ] || return 1
    kill -0 "$pid" 2>/dev/null || return 1
    state=$(awk '/^State:/ { print $2 }' "/proc/$pid/status" 2>/dev/null) || true
    [ "$state" != Z ]
}

# Stop pid $1 (name $2 for messages): SIGTERM, wait up to $3 s, then SIGKILL.
_slurm_cluster_kill() {
    local pid=$1 name=$2 timeout=${3:-10} i
    _slurm_cluster_alive "$pid" || { wait "$pid" 2>/dev/null || true; return 0; }
    kill -TERM "$pid" 2>/dev/null || true
    for ((i = 0; i < timeout * 10; i++)); do
        _slurm_cluster_alive "$pid" || break
        sleep 0.1
    done
    if _slurm_cluster_alive "$pid"; then
        echo "slurm_cluster: $name (pid $pid) ignored SIGTERM, sending SIGKILL" >&2
        kill -KILL "$pid" 2>/dev/null || true
        for ((i = 0; i < 50; i++)); do
            _slurm_cluster_alive "$pid" || break
            sleep 0.1
        done
    fi
    wait "$pid" 2>/dev/null || true   # reap it if it is our child
    return 0
}

# SIGKILL pid $1 and all its descendants (children first).
_slurm_cluster_kill_tree() {
    local c
    for c in $(pgrep -P "$1" 2>/dev/null); do
        _slurm_cluster_kill_tree "$c"
    done
    kill -KILL "$1" 2>/dev/null || true
}

_slurm_cluster_logs_to_stderr() {
    local f
    for f in munged.log slurmctld.log slurmd.log slurmctld.out slurmd.out; do
        [ -s "$SLURM_CLUSTER_DIR/log/$f" ] || continue
        {
            echo "----- tail of $SLURM_CLUSTER_DIR/log/$f -----"
            tail -n 30 "$SLURM_CLUSTER_DIR/log/$f"
        } >&2
    done
}

# --- public API ------------------------------------------------------------

# slurm_cluster_start DIR: start munged + slurmctld + slurmd inside DIR.
slurm_cluster_start() {
    local dir=${1:?usage: slurm_cluster_start DIR}
    local reason
    if reason=$(slurm_cluster_skip_reason); then
        echo "slurm_cluster_start: cannot start: $reason" >&2
        return 1
    fi
    if _slurm_cluster_alive "$SLURM_CLUSTER_SLURMCTLD_PID"; then
        echo "slurm_cluster_start: a cluster is already running in $SLURM_CLUSTER_DIR" >&2
        return 1
    fi
    local munged mungekey slurmctld slurmd
    munged=$(_slurm_cluster_find munged) &&
    mungekey=$(_slurm_cluster_find mungekey) &&
    slurmctld=$(_slurm_cluster_find slurmctld) &&
    slurmd=$(_slurm_cluster_find slurmd) || return 1

    mkdir -p "$dir" || return 1
    dir=$(cd "$dir" && pwd -P) || return 1
    SLURM_CLUSTER_DIR=$dir
    # munged refuses key/socket dirs writable by others; keep it all 0700.
    chmod 0700 "$dir"
    mkdir -p "$dir/munge" "$dir/log" "$dir/state" "$dir/spool" "$dir/run" || return 1
    chmod 0700 "$dir/munge" "$dir/log" "$dir/state" "$dir/spool" "$dir/run"
    # A reused DIR must not bring back jobs or node state of an earlier run.
    rm -rf "${dir:?}"/state/* "${dir:?}"/spool/* "${dir:?}"/log/*

    local start_s=$SECONDS

    # ---- munge: own key, socket, pid, log and seed file ----
    local sock="$dir/munge/munge.socket"
    rm -f "$dir/munge/munge.key"
    if ! "$mungekey" --create --keyfile="$dir/munge/munge.key" >/dev/null 2>&1; then
        dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 2>/dev/null || return 1
    fi
    chmod 0600 "$dir/munge/munge.key"
    rm -f "$sock" "$sock.lock" "$dir/munge/munged.pid"
    # --force: munged as root otherwise refuses some checks (e.g. in /tmp).
    # It forks into the background and exits once the socket is ready.
    if ! "$munged" --force \
            --socket="$sock" \
            --key-file="$dir/munge/munge.key" \
            --pid-file="$dir/munge/munged.pid" \
            --log-file="$dir/log/munged.log" \
            --seed-file="$dir/munge/munged.seed" \
            >"$dir/log/munged.out" 2>&1; then
        echo "slurm_cluster_start: munged failed to start" >&2
        cat "$dir/log/munged.out" >&2
        _slurm_cluster_logs_to_stderr
        return 1
    fi
    local i
    for ((i = 0; i < 50; i++)); do
        [ -s "$dir/munge/munged.pid" ] && [ -S "$sock" ] && break
        sleep 0.1
    done
    SLURM_CLUSTER_MUNGED_PID=$(cat "$dir/munge/munged.pid" 2>/dev/null) || true
    echo "$SLURM_CLUSTER_MUNGED_PID" >"$dir/run/munged.pid"

    # ---- slurm.conf ----
    local node cpus mem_mb ctld_port d_port
    node=$(hostname -s)
    SLURM_CLUSTER_NODE=$node
    cpus=$(nproc)
    # Socket/core layout as slurmd detects it (avoids a "Node reconfigured
    # socket/core boundaries" notice), unless that disagrees with nproc.
    local hw topo=""
    hw=$("$slurmd" -C 2>/dev/null | head -n 1) || true
    if [[ $hw == *" CPUs=$cpus "* ]]; then
        topo=$(printf '%s\n' "$hw" | grep -o -E '(SocketsPerBoard|CoresPerSocket|ThreadsPerCore)=[0-9]+' |
               tr '\n' ' ') || topo=""
    fi
    # RealMemory must not exceed what slurmd detects, else the node is drained
    # ("Low RealMemory"); use half of MemTotal, at most 4096 MB, at least 1.
    mem_mb=$(awk '/^MemTotal:/ { m = int($2 / 1024 / 2); if (m > 4096) m = 4096;
                                 if (m < 1) m = 1; print m }' /proc/meminfo)
    if ! ctld_port=$(_slurm_cluster_pick_port) ||
       ! d_port=$(_slurm_cluster_pick_port "$ctld_port"); then
        echo "slurm_cluster_start: no free TCP port found" >&2
        slurm_cluster_stop
        return 1
    fi

    cat >"$dir/slurm.conf" <<EOF
# Generated by tests/slurm/slurm_cluster.sh - single-node test cluster.
ClusterName=testcluster
SlurmctldHost=$node
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$sock
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/run/slurmctld.pid
SlurmdPidFile=$dir/run/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SwitchType=switch/none
MpiDefault=none
MailProg=/bin/true
JobRequeue=1
# Keep finished jobs in slurmctld memory (scontrol show job) for an hour.
MinJobAge=3600
ReturnToService=2
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=1,bf_interval=1,default_queue_depth=1000
MessageTimeout=10
SlurmdTimeout=60
InactiveLimit=0
KillWait=5
Waittime=0
NodeName=$node CPUs=$cpus ${topo}RealMemory=$mem_mb State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
    export SLURM_CONF="$dir/slurm.conf"

    # ---- slurmctld and slurmd in the foreground (-D), backgrounded here ----
    "$slurmctld" -D -f "$SLURM_CONF" >"$dir/log/slurmctld.out" 2>&1 &
    SLURM_CLUSTER_SLURMCTLD_PID=$!
    echo "$SLURM_CLUSTER_SLURMCTLD_PID" >"$dir/run/slurmctld.daemon.pid"
    "$slurmd" -D -f "$SLURM_CONF" -N "$node" >"$dir/log/slurmd.out" 2>&1 &
    SLURM_CLUSTER_SLURMD_PID=$!
    echo "$SLURM_CLUSTER_SLURMD_PID" >"$dir/run/slurmd.daemon.pid"

    # ---- wait for the node to be idle ----
    local state="" deadline=$((SECONDS + ${SLURM_CLUSTER_START_TIMEOUT:-60})) resumed=0
    while ((SECONDS < deadline)); do
        if ! _slurm_cluster_alive "$SLURM_CLUSTER_SLURMCTLD_PID" ||
           ! _slurm_cluster_alive "$SLURM_CLUSTER_SLURMD_PID"; then
            state="(a daemon exited)"
            break
        fi
        state=$(sinfo -h -N -n "$node" -o '%T' 2>/dev/null | head -n 1) || true
        case $state in
            idle) break ;;
            down*|drain*|fail*)
                # Possible right after registration; ReturnToService=2 should
                # avoid it, but resume once just in case.
                if [ "$resumed" = 0 ]; then
                    scontrol update nodename="$node" state=resume >/dev/null 2>&1 || true
                    resumed=1
                fi ;;
        esac
        sleep 0.5
    done
    if [ "$state" != idle ]; then
        echo "slurm_cluster_start: node '$node' not idle after" \
             "$((SECONDS - start_s)) s (state: ${state:-unknown})" >&2
        _slurm_cluster_logs_to_stderr
        slurm_cluster_stop
        return 1
    fi
    SLURM_CLUSTER_START_SECONDS=$((SECONDS - start_s))
    export SLURM_CLUSTER_DIR SLURM_CLUSTER_NODE SLURM_CLUSTER_START_SECONDS
    return 0
}

# slurm_cluster_stop: stop what slurm_cluster_start started (idempotent).
slurm_cluster_stop() {
    local dir=$SLURM_CLUSTER_DIR
    [ -n "$dir" ] || return 0
    # Pids from the files too, in case we are in another shell than start.
    # (Written so that it also works under `set -euo pipefail`.)
    if [ -z "$SLURM_CLUSTER_SLURMCTLD_PID" ]; then
        SLURM_CLUSTER_SLURMCTLD_PID=$(cat "$dir/run/slurmctld.daemon.pid" 2>/dev/null) || true
    fi
    if [ -z "$SLURM_CLUSTER_SLURMD_PID" ]; then
        SLURM_CLUSTER_SLURMD_PID=$(cat "$dir/run/slurmd.daemon.pid" 2>/dev/null) || true
    fi
    if [ -z "$SLURM_CLUSTER_MUNGED_PID" ]; then
        SLURM_CLUSTER_MUNGED_PID=$(cat "$dir/run/munged.pid" 2>/dev/null) || true
    fi

    # Running jobs live in slurmstepd processes that survive slurmd, so cancel
    # all jobs first, while the controller is still up.  Repeat the scancel:
    # a pending job may be started between two scancel calls.
    if _slurm_cluster_alive "$SLURM_CLUSTER_SLURMCTLD_PID"; then
        local i
        for ((i = 0; i < 30; i++)); do
            [ -z "$(SLURM_CONF=$dir/slurm.conf squeue -h -o %i \
                    -t pending,running,suspended,completing,configuring,requeued 2>/dev/null)" ] &&
                break
            SLURM_CONF=$dir/slurm.conf scancel --user="$(id -un)" >/dev/null 2>&1 || true
            sleep 0.5
        done
    fi

    _slurm_cluster_kill "$SLURM_CLUSTER_SLURMD_PID" slurmd 10
    _slurm_cluster_kill "$SLURM_CLUSTER_SLURMCTLD_PID" slurmctld 10

    # Fallback: slurmstepd processes of this cluster that are still there
    # (they hold its slurmd log open) and their job processes.  slurmstepd
    # ignores SIGTERM, so kill the job processes first, then SIGKILL it.
    local p fd
    for p in $(pgrep -x slurmstepd 2>/dev/null); do
        for fd in /proc/"$p"/fd/*; do
            case $(readlink "$fd" 2>/dev/null) in
                "$dir"/*)
                    echo "slurm_cluster: killing leftover slurmstepd $p and its children" >&2
                    _slurm_cluster_kill_tree "$p"
                    break ;;
            esac
        done
    done

    _slurm_cluster_kill "$SLURM_CLUSTER_MUNGED_PID" munged 10

    rm -f "$dir/run/slurmctld.daemon.pid" "$dir/run/slurmd.daemon.pid" "$dir/run/munged.pid"
    SLURM_CLUSTER_SLURMCTLD_PID=
    SLURM_CLUSTER_SLURMD_PID=
    SLURM_CLUSTER_MUNGED_PID=
    return 0
}

# slurm_wait_job JOBID TIMEOUT_S: wait until the job (all tasks of an array)
# is in a final state; print "JobId State" per task; 0 if all COMPLETED.
slurm_wait_job() {
    local job=${1:?usage: slurm_wait_job JOBID TIMEOUT_S} timeout=${2:-300}
    local deadline=$((SECONDS + timeout)) out states line all_final all_ok
    local invalid=0
    while :; do
        if out=$(scontrol -o show job "$job" 2>&1); then
            invalid=0
            # One line per job record: "<JobId[_task]> <JobState>"
            states=$(printf '%s\n' "$out" | awk '
                /JobId=/ {
                    id = ""; aj = ""; at = ""; st = ""
                    for (i = 1; i <= NF; i++) {
                        split($i, kv, "=")
                        if (kv[1] == "JobId") id = kv[2]
                        else if (kv[1] == "ArrayJobId") aj = kv[2]
                        else if (kv[1] == "ArrayTaskId") at = kv[2]
                        else if (kv[1] == "JobState") st = kv[2]
                    }
                    if (aj != "" && at != "") id = aj "_" at
                    print id, st
                }')
            all_final=1
            all_ok=1
            while read -r _ line; do
                case $line in
                    COMPLETED) ;;
                    FAILED|CANCELLED|TIMEOUT|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE|PREEMPTED|REVOKED)
                        all_ok=0 ;;
                    *) all_final=0 ;;   # PENDING RUNNING COMPLETING REQUEUED ...
                esac
            done <<<"$states"
            if [ -n "$states" ] && [ "$all_final" = 1 ]; then
                printf '%s\n' "$states" | sort -V
                if [ "$all_ok" = 1 ]; then return 0; fi
                return 1
            fi
        else
            # "Invalid job id specified": unknown or already purged.
            invalid=$((invalid + 1))
            if [ "$invalid" -ge 5 ]; then
                echo "slurm_wait_job: $job: $out" >&2
                return 1
            fi
        fi
        if ((SECONDS >= deadline)); then
            echo "slurm_wait_job: timeout after ${timeout}s waiting for job $job" >&2
            [ -n "$states" ] && printf '%s\n' "$states" | sort -V >&2
            return 1
        fi
        sleep 1
    done
}
