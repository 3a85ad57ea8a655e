# shellcheck shell=bash
# Shell functions shared by the scripts around the one-machine Slurm (local-cluster.sh,
# tests/slurm/slurm_test.sh, bench/slurm/strong_scaling.sh). Sourced, not run. The sourcing
# script defines say MESSAGE and fail MESSAGE (which exits).

wait_until() {  # SECONDS WHAT COMMAND...: poll every 0.1 s, for SECONDS of wall time
    local limit=$1 what=$2 end=$((SECONDS + $1))
    shift 2
    while ((SECONDS <= end)); do
        "$@" && return 0
        sleep 0.1
    done
    fail "timed out after ${limit} s waiting for $what"
}

# The EXIT trap of a script that runs a cluster in DIR: if STARTED is 1, stops the daemons by
# their pids (LOCAL_CLUSTER stop DIR); then keeps DIR on failure (after running ON_FAILURE...)
# or when KEEP is 1, removes it otherwise, and exits with the script's status (1 if the daemons
# would not stop).
finish_cluster_script() {  # LOCAL_CLUSTER DIR STARTED KEEP ON_FAILURE...
    local rc=$? local_cluster=$1 dir=$2 started=$3 keep=$4
    shift 4
    set +e
    trap - EXIT INT TERM
    if ((started)) && ! "$local_cluster" stop "$dir"; then
        ((rc != 0)) || rc=1
    fi
    if ((rc != 0)); then
        "$@"
        say "exit $rc; kept $dir for debugging"
    elif [[ $keep == 1 ]]; then
        say "kept $dir"
    else
        rm -rf -- "$dir"
    fi
    exit "$rc"
}
