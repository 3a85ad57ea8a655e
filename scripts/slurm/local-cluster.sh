#!/bin/bash
# A real one-machine Slurm (munged, slurmctld, slurmd) in one folder, for the Slurm test
# (tests/slurm/slurm_test.sh) and the scaling benchmark (bench/slurm/strong_scaling.sh).
#
#   local-cluster.sh check       exit 0 when a cluster can be started here; else print why, exit 77
#   local-cluster.sh start DIR   start one in DIR; prints "export SLURM_CONF=DIR/slurm.conf"
#   local-cluster.sh stop DIR    cancel its jobs, stop its daemons by their recorded pids
#   local-cluster.sh logs DIR    print the tails of its daemon logs
#
# Typical use (as root):
#   dir=$(mktemp -d /tmp/kslurm.XXXXXX)
#   trap 'scripts/slurm/local-cluster.sh stop "$dir"' EXIT
#   conf=$(scripts/slurm/local-cluster.sh start "$dir") || exit 1
#   eval "$conf"
#   sbatch ...; squeue; scontrol ...
#
# Needs root (slurmd runs each job as its submitter) and, on Debian 12, the packages
# slurm-wlm (Slurm 22.05) and munge (0.5.15); nothing in /etc/slurm, /etc/munge,
# /run/munge or systemd is used. Everything (munge key and socket, slurm.conf, state,
# spool, logs, pids) lives in DIR; keep its path short (munge's socket path must fit a
# unix socket). DIR is created if missing and made 0755 (munged refuses a 0700 folder).
# The cluster: one node named after `hostname -s` with CPUs=$(nproc), partition "test"
# (default, MaxTime 30 min), select/cons_tres + CR_CPU (1-CPU tasks run side by side),
# sched/backfill with 1 s intervals, cred_expire=20 (a requeued job restarts ~21 s later; shorter risks
# "credential expired" on a loaded machine),
# KillWait=5, MinJobAge=600 (no slurmdbd: ended jobs stay in scontrol/squeue for 10 min),
# two free ports picked at random. See tests/slurm/README.md for the quirks behind each.
#
# start stops what it started if it fails; stop is safe to run more than once, and on a
# DIR whose start failed. Daemons are stopped with SIGTERM, then SIGKILL after 10 s, and
# only when the recorded pid still runs the daemon of that name.
set -euo pipefail

say() { printf '[local-cluster %s] %s\n' "$(date +%T)" "$*" >&2; }
die() { say "error: $*"; exit 1; }
fail() { die "$@"; }  # for lib.sh
# shellcheck source=lib.sh
source "$(dirname -- "$(realpath -- "${BASH_SOURCE[0]}")")/lib.sh"

usage() {
    sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "$0"
}

daemon_cmds=(munged mungekey munge unmunge slurmctld slurmd sbatch squeue scontrol scancel sinfo)

cmd_check() {
    local missing=() c
    for c in "${daemon_cmds[@]}"; do
        command -v "$c" > /dev/null 2>&1 || missing+=("$c")
    done
    if ((${#missing[@]})); then
        echo "not installed: ${missing[*]} (Debian: apt-get install -y slurm-wlm munge)"
        exit 77
    fi
    if (($(id -u) != 0)); then
        echo "needs root: slurmd runs each job as its submitter, and munged/slurmd here run as root"
        exit 77
    fi
}

# ---------------------------------------------------------------- processes
pid_file() { echo "$dir/local-cluster.pids"; }   # lines "NAME PID"

# PID runs NAME (not a zombie)?
runs() {  # NAME PID
    local comm stat
    [[ -n $2 ]] || return 1
    read -r comm 2> /dev/null < "/proc/$2/comm" || return 1
    [[ $comm == "$1" ]] || return 1
    read -r stat 2> /dev/null < "/proc/$2/stat" || return 1
    stat=${stat##*) }
    [[ ${stat%% *} != Z ]]
}

gone_within() {  # TENTHS NAME PID: 0 once the process has gone, 1 if it still runs after TENTHS
    local i
    for ((i = 0; i < $1; i++)); do
        runs "$2" "$3" || return 0
        sleep 0.1
    done
    return 1
}

stop_pid() {  # NAME PID: TERM, up to 10 s, then KILL; 1 if it survives
    local name=$1 pid=$2
    runs "$name" "$pid" || return 0
    kill -TERM "$pid" 2> /dev/null || true
    gone_within 100 "$name" "$pid" && return 0
    say "$name (pid $pid) ignored SIGTERM for 10 s: SIGKILL"
    kill -KILL "$pid" 2> /dev/null || true
    gone_within 20 "$name" "$pid" && return 0
    say "$name (pid $pid) survived SIGKILL"
    return 1
}

recorded_pid() {  # NAME: its pid from the pid file, empty if none
    local n p
    [[ -f $(pid_file) ]] || return 0
    while read -r n p; do
        [[ $n == "$1" ]] && { echo "$p"; return 0; }
    done < "$(pid_file)"
    return 0
}

# slurmstepd processes that are alive (not zombies), from /proc: those not there at the start
# are this cluster's (a machine that runs this runs no other Slurm).
live_stepds() {
    local d
    for d in /proc/[0-9]*; do
        runs slurmstepd "${d#/proc/}" && echo "${d#/proc/}"
    done
    return 0
}
new_stepds() {
    local p at_start
    at_start=" $(cat "$dir/stepds-at-start" 2> /dev/null | tr '\n' ' ') "
    for p in $(live_stepds); do
        [[ $at_start == *" $p "* ]] || echo "$p"
    done
    return 0
}
# Each running slurmstepd (one per job) has a socket NODE_JOB.STEP in the spool folder.
stepds_gone() {
    local f
    for f in "$dir"/spool/*; do
        [[ -S $f ]] && return 1
    done
    return 0
}

cmd_stop() {
    local i ctld slurmd munged watchdog rc=0
    export SLURM_CONF=$dir/slurm.conf
    # The owner's watchdog (start), unless it is the one stopping (it execs this script).
    watchdog=$(recorded_pid watchdog)
    if [[ -n $watchdog && $watchdog != "$$" ]] && kill -0 "$watchdog" 2> /dev/null; then kill "$watchdog" 2> /dev/null || true; fi
    ctld=$(recorded_pid slurmctld) slurmd=$(recorded_pid slurmd) munged=$(recorded_pid munged)
    if runs slurmctld "$ctld"; then
        # slurmstepd and the jobs outlive slurmd: cancel them first, while slurmd runs.
        scancel --quiet --user="$(id -un)" 2> /dev/null || true
        for ((i = 0; i < 100; i++)); do
            [[ -z $(squeue -h -o %i 2> /dev/null) ]] && break
            sleep 0.1
        done
    fi
    # and let their slurmstepds finish (they linger a moment after a job has ended)
    for ((i = 0; i < 150; i++)); do
        stepds_gone && break
        sleep 0.1
    done
    stepds_gone || say "WARNING: slurmstepd sockets left in $dir/spool: a job step is still running"
    stop_pid slurmd "$slurmd" || rc=1
    stop_pid slurmctld "$ctld" || rc=1
    stop_pid munged "$munged" || rc=1
    # A slurmstepd lives on briefly after its socket is gone.
    for ((i = 0; i < 50; i++)); do
        [[ -z $(new_stepds) ]] && break
        sleep 0.1
    done
    [[ -z $(new_stepds) ]] ||
        say "WARNING: slurmstepd still running after the daemons stopped: pids $(new_stepds | tr '\n' ' ')"
    ((rc != 0)) || rm -f -- "$(pid_file)"
    return "$rc"
}

cmd_logs() {
    local f
    for f in "$dir"/log/*.log "$dir"/log/*.out "$dir"/munge/munged.log; do
        [[ -s $f ]] || continue
        echo "----- tail of $f"
        tail -n "${1:-30}" -- "$f"
    done
}

# ---------------------------------------------------------------- start
port_free() { ! (exec 3<> "/dev/tcp/127.0.0.1/$1") 2> /dev/null; }
pick_ports() {  # two free consecutive ports in 20000-59999
    local i p
    for ((i = 0; i < 50; i++)); do
        p=$((20000 + (RANDOM * 32768 + RANDOM) % 40000))
        if port_free "$p" && port_free $((p + 1)); then
            echo "$p"
            return 0
        fi
    done
    return 1
}


cmd_start() {
    local why t0 sock node port cpus cred_expire=20 munged_pid ctld_pid slurmd_pid
    why=$(cmd_check) || die "$why"
    t0=$(date +%s.%N)
    mkdir -p -- "$dir" || die "cannot create $dir"
    dir=$(realpath -- "$dir")  # slurmctld needs an absolute -f (it chdirs)
    if [[ -f $(pid_file) ]]; then
        local n p
        while read -r n p; do
            runs "$n" "$p" && die "$dir already runs a cluster ($n pid $p): stop it first"
        done < "$(pid_file)"
    fi
    chmod 755 "$dir"  # munged: "Socket is inaccessible: execute permissions for all required" in 0700
    mkdir -p "$dir"/{munge,state,spool,log}
    sock=$dir/munge/munge.socket
    ((${#sock} < 100)) || die "socket path $sock is too long for a unix socket: use a shorter folder"
    export SLURM_CONF=$dir/slurm.conf
    : > "$(pid_file)"
    live_stepds > "$dir/stepds-at-start"
    trap 'cmd_stop || true' EXIT  # a failed start leaves nothing running

    mungekey -c -k "$dir/munge/munge.key" > /dev/null 2>&1 ||
        { dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none && chmod 400 "$dir/munge/munge.key"; }
    start_munged() {  # [--force]
        munged -F "$@" --key-file="$dir/munge/munge.key" --socket="$sock" --pid-file="$dir/munge/munged.pid" \
            --log-file="$dir/munge/munged.log" --seed-file="$dir/munge/munged.seed" \
            < /dev/null >> "$dir/log/munged.out" 2>&1 &
        munged_pid=$!
        echo "munged $munged_pid" >> "$(pid_file)"
    }
    munge_works() { munge -n -S "$sock" 2> /dev/null | unmunge -S "$sock" > /dev/null 2>&1; }
    munge_up() {
        local i
        for ((i = 0; i < 50; i++)); do
            munge_works && return 0
            kill -0 "$munged_pid" 2> /dev/null || return 1
            sleep 0.1
        done
        return 1
    }
    start_munged
    if ! munge_up; then
        say "munged did not start (log below); trying again with --force"
        cat "$dir/log/munged.out" "$dir/munge/munged.log" >&2 2> /dev/null || true
        stop_pid munged "$munged_pid" || true
        start_munged --force
        munge_up || die "munged did not start, even with --force"
    fi

    node=$(hostname -s 2> /dev/null || uname -n)
    node=${node%%.*}
    port=$(pick_ports) || die "no two free ports found"
    cpus=$(nproc)
    cat > "$SLURM_CONF" << EOF
# Generated by scripts/slurm/local-cluster.sh: one node, everything in $dir.
ClusterName=kettlelocal
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
# cred_expire (default 120 s) is also how long a requeued job waits before it may start again.
AuthInfo=socket=$sock,cred_expire=$cred_expire
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SwitchType=switch/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=1,bf_interval=1,sched_min_interval=100000
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
KillWait=5
# Ended jobs stay visible to scontrol/squeue for 10 minutes (there is no slurmdbd/sacct).
MinJobAge=600
InactiveLimit=0
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=500 State=UNKNOWN
PartitionName=test Nodes=$node Default=YES MaxTime=30 State=UP
EOF

    say "slurmctld and slurmd (node $node, $cpus CPUs, ports $port-$((port + 1))) in $dir"
    slurmctld -D -c -f "$SLURM_CONF" < /dev/null > "$dir/log/slurmctld.out" 2>&1 &
    ctld_pid=$!
    echo "slurmctld $ctld_pid" >> "$(pid_file)"
    ctld_up() { kill -0 "$ctld_pid" 2> /dev/null || die "slurmctld exited"; scontrol ping 2> /dev/null | grep -q 'is UP'; }
    wait_until 30 "slurmctld to answer" ctld_up
    slurmd -D -N "$node" -f "$SLURM_CONF" < /dev/null > "$dir/log/slurmd.out" 2>&1 &
    slurmd_pid=$!
    echo "slurmd $slurmd_pid" >> "$(pid_file)"
    node_idle() {
        kill -0 "$slurmd_pid" 2> /dev/null || die "slurmd exited"
        [[ $(sinfo -h -N -n "$node" -o %T 2> /dev/null) == idle ]]
    }
    wait_until 60 "node $node to be idle" node_idle
    # LOCAL_CLUSTER_OWNER=PID: stop the cluster when that process ends, however it ends (ctest
    # SIGKILLs a test past its timeout, and no trap of the test runs then).
    if [[ -n ${LOCAL_CLUSTER_OWNER:-} ]]; then
        setsid bash -c 'while kill -0 "$1" 2> /dev/null; do sleep 1; done; exec "$2" stop "$3"' \
            watchdog "$LOCAL_CLUSTER_OWNER" "$(realpath -- "$0")" "$dir" < /dev/null > "$dir/log/watchdog.out" 2>&1 &
        echo "watchdog $!" >> "$(pid_file)"
    fi
    trap - EXIT
    say "cluster up in $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN { printf "%.3f", b - a }') s:" \
        "$(sinfo -h -o '%P %a %D %T %N')"
    printf 'export SLURM_CONF=%q\n' "$SLURM_CONF"
}

# ---------------------------------------------------------------- main
case ${1:-} in
    check) (($# == 1)) || { usage >&2; exit 1; }; cmd_check ;;
    start|stop|logs)
        (($# == 2)) || { usage >&2; exit 1; }
        dir=$2
        if [[ $1 != start ]]; then
            [[ -d $dir ]] || die "$dir is not a folder"
            dir=$(realpath -- "$dir")
        fi
        "cmd_$1" ;;
    -h|--help) usage ;;
    *) usage >&2; exit 1 ;;
esac
