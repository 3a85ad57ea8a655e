#!/bin/bash
# Sharded renders through a real Slurm on this one machine (issue 11).
#
#   tests/slurm/slurm_test.sh KETTLE_BINARY REPO_ROOT
#
# Starts munged, slurmctld and slurmd (Debian 12: slurm-wlm 22.05 and munge 0.5.15) as root
# with everything (key, sockets, state, spool, logs, pid files) in one temp folder and
# their own ports (scripts/slurm/local-cluster.sh start), runs scripts/slurm/render-array.sh
# against them and stops every daemon by its pid on exit (local-cluster.sh stop).
# See tests/slurm/README.md for what it checks and what it needs.
#
# Exit 0: passed. 77: skipped (no Slurm/munge installed, or not root), unless
# KETTLE_REQUIRE_SLURM=1, which makes that a failure (exit 1). 1: failed; the temp
# folder is kept and the daemon and job log tails are printed.
#
# Environment (all optional):
#   KETTLE_REQUIRE_SLURM=1   missing Slurm/munge is a failure, not a skip
#   KETTLE_SLURM_KEEP=1      keep the temp folder after a pass too
#   KETTLE_SLURM_TMP=DIR     where the temp folder goes (default /tmp; keep the path
#                            short: munge's socket path must fit in 108 bytes)
#   KETTLE_SLURM_SCENE=FILE  scene (default REPO_ROOT/tests/oclgrind/tiny.pbrt, 8x4 pixels)
#   KETTLE_SLURM_SPP=N       scenario 1 samples per pixel (default 16)
#   KETTLE_SLURM_RESUME_SPP=N  scenario 3 samples per pixel, large enough that a shard
#                            still renders 2 s after it starts (default 262144: ~8 s a
#                            shard with PoCL on 2 cores at ~1 Msamples/s over 32 pixels)
#   KETTLE_SLURM_TIMEOUT=S   per-scenario limit for the jobs to end (default 180)
set -euo pipefail

if (($# != 2)); then
    echo "usage: $0 KETTLE_BINARY REPO_ROOT" >&2
    exit 1
fi

say() { printf '[slurm_test %s] %s\n' "$(date +%T)" "$*"; }
fail() { say "FAIL: $*"; exit 1; }

skip() {
    if [[ ${KETTLE_REQUIRE_SLURM:-0} == 1 ]]; then
        say "FAIL (KETTLE_REQUIRE_SLURM=1): $*"
        exit 1
    fi
    say "SKIP: $*"
    exit 77
}

local_cluster=$(realpath -m -- "$2")/scripts/slurm/local-cluster.sh
[[ -x $local_cluster ]] || fail "$local_cluster is missing or not executable"
# shellcheck source=../../scripts/slurm/lib.sh
source "${local_cluster%/*}/lib.sh"
why=$("$local_cluster" check 2>&1) || skip "$why"

[[ -f $1 && -x $1 ]] || fail "kettle binary '$1' is not an executable file"
kettle=$(realpath -- "$1")
repo=$(realpath -- "$2")
render_array=$repo/scripts/slurm/render-array.sh
job_times=$repo/scripts/slurm/job-times.sh
for f in "$render_array" "$job_times"; do
    [[ -x $f ]] || fail "$f is missing or not executable"
done
scene=$(realpath -s -- "${KETTLE_SLURM_SCENE:-$repo/tests/oclgrind/tiny.pbrt}")
[[ -f $scene ]] || fail "scene $scene not found"
timeout=${KETTLE_SLURM_TIMEOUT:-180}

# ---- time in milliseconds (bash only: no floating point) ----
now_ms() { epoch_ms "$(date +%s.%N)"; }
epoch_ms() {  # SECONDS.FRACTION -> integer ms
    local s=${1%.*} f=${1#*.}000
    [[ $1 == *.* ]] || f=000
    echo $((10#$s * 1000 + 10#${f:0:3}))
}
secs() {  # MS -> "S.mmm"
    local ms=$1 sign=
    ((ms < 0)) && sign=- ms=$((-ms))
    printf '%s%d.%03d' "$sign" $((ms / 1000)) $((ms % 1000))
}
mtime_ms() { epoch_ms "$(stat -c %.9Y -- "$1")"; }

tmp=$(mktemp -d "${KETTLE_SLURM_TMP:-/tmp}/kslurm.XXXXXX")
cluster_started=0

print_logs() {
    local f
    "$local_cluster" logs "$tmp"
    for f in "$tmp"/s*/*.parts/logs/*.log; do
        [[ -s $f ]] || continue
        echo "----- tail of $f"
        tail -n 30 -- "$f"
    done
}

# local-cluster.sh stop cancels the remaining jobs while slurmd still runs, then stops the daemons.
trap 'finish_cluster_script "$local_cluster" "$tmp" "$cluster_started" "${KETTLE_SLURM_KEEP:-0}" print_logs' EXIT
trap 'exit 130' INT TERM

# ---------------------------------------------------------------- daemons
t_start=$(now_ms)
say "temp folder $tmp"
cluster_started=1
conf=$(LOCAL_CLUSTER_OWNER=$$ "$local_cluster" start "$tmp") || fail "scripts/slurm/local-cluster.sh start $tmp failed"
eval "$conf"
[[ ${SLURM_CONF:-} == "$tmp/slurm.conf" ]] || fail "local-cluster.sh start printed '$conf', not export SLURM_CONF=$tmp/slurm.conf"
cpus=$(sinfo -h -o %c)
t_up=$(now_ms)
say "cluster up in $(secs $((t_up - t_start))) s: $(sinfo -h -o '%P %a %D %T %N')"

# ---------------------------------------------------------------- helpers
# Fields of the records of a job (an array job: one line per task) from scontrol.
job_lines() { scontrol show job -o "$1" 2> /dev/null || true; }
field() {  # LINE NAME
    local re="(^| )$2=([^ ]*)"
    if [[ $1 =~ $re ]]; then echo "${BASH_REMATCH[2]}"; fi
}
task_line() {  # ARRAYJOB TASK: that task's record, empty if Slurm has none
    local l
    while IFS= read -r l; do
        [[ $(field "$l" ArrayTaskId) == "$2" ]] && { echo "$l"; return 0; }
    done < <(job_lines "$1")
    return 0
}
jobs_ended() {  # squeue lists pending, running and completing jobs; a failed squeue is not "ended"
    local q
    q=$(squeue -h -j "$1" -o %i 2> /dev/null) || return 1
    [[ -z $q ]]
}
wait_jobs() {  # IDS (comma list)
    wait_until "$timeout" "jobs $1 to end" jobs_ended "$1"
}
submit() {  # render-array.sh args...: sets sub_array sub_merge sub_parts
    local reply
    reply=$("$render_array" "$@") || fail "render-array.sh $* failed"
    sed 's/^/  | /' <<< "$reply"
    sub_array=$(sed -n 's/^array job \([0-9]*\)$/\1/p' <<< "$reply")
    sub_merge=$(sed -n 's/^merge job \([0-9]*\)$/\1/p' <<< "$reply")
    sub_parts=$(sed -n 's/^parts //p' <<< "$reply")
    [[ -n $sub_array && -n $sub_merge && -n $sub_parts ]] || fail "render-array.sh printed no job ids"
}
shard_range() {  # N K I -> "B E"
    echo "$(($3 * $1 / $2)) $((($3 + 1) * $1 / $2))"
}
# Scheduling overheads from the shards' and the merge's own log lines (ns clocks) and
# the part files' times (scripts/slurm/job-times.sh): submit -> first shard starts, last
# part written -> merge starts, merge start -> merged file written; and Slurm's own
# StartTime/EndTime (whole seconds).
report_overheads() {  # SUBMIT_MS ARRAY_JOB MERGE_JOB PARTS OUT
    local submit=$1 aj=$2 mj=$3 parts=$4 out=$5 first='' last=0 t mstart=0 l kind start end rest
    while read -r kind _ start end rest; do
        if [[ $kind == shard ]]; then
            if [[ $start != - ]]; then
                t=$(epoch_ms "$start")
                if [[ -z $first ]] || ((t < first)); then first=$t; fi
            fi
            if [[ $end != - ]]; then
                t=$(epoch_ms "$end")
                if ((t > last)); then last=$t; fi
            fi
        elif [[ $start != - ]]; then
            mstart=$(epoch_ms "$start")
        fi
    done < <("$job_times" "$parts" "$aj" "$mj")
    first=${first:-$submit}
    say "  Slurm overhead: submit -> first shard running $(secs $((first - submit))) s;" \
        "last part written -> merge running $(secs $((mstart - last))) s;" \
        "merge running -> merged image $(secs $(($(mtime_ms "$out") - mstart))) s"
    local smin='' smax='' e
    while IFS= read -r l; do
        t=$(field "$l" StartTime) e=$(field "$l" EndTime)
        if [[ -z $smin || $t < $smin ]]; then smin=$t; fi
        if [[ -z $smax || $e > $smax ]]; then smax=$e; fi
    done < <(job_lines "$aj")
    l=$(job_lines "$mj")
    say "  scontrol: shards started $smin, ended $smax; merge started $(field "$l" StartTime), ended $(field "$l" EndTime)"
}

passed=0

# ---------------------------------------------------------------- scenario 0
# An existing whole render inside a Slurm job: kettle, its OpenCL platform (PoCL) and the
# scene's files all work in slurmd's job environment, before any sharding.
say "scenario 0: kettle render --spp 4 inside one Slurm job (sbatch --wait), against the same render outside"
t0=$(now_ms)
s0=$tmp/s0
mkdir -p "$s0"
printf -v wrap 'exec %q render %q --spp 4 --seed 7 -o %q -q' "$kettle" "$scene" "$s0/in-slurm.exr"
set +e
timeout "$timeout" sbatch --wait --quiet --time=5 --chdir="$s0" --output="$s0/job-%j.log" --wrap="$wrap"
rc=$?
set -e
((rc == 0)) || { cat "$s0"/job-*.log 2> /dev/null; fail "kettle render inside a Slurm job: sbatch --wait exit $rc"; }
[[ -s $s0/in-slurm.exr ]] || fail "the Slurm job wrote no image"
say "  job done in $(secs $(($(now_ms) - t0))) s (submit to end, sbatch --wait)"
"$kettle" render "$scene" --spp 4 --seed 7 -o "$s0/outside.exr" -q || fail "kettle render outside Slurm failed"
"$kettle" compare "$s0/in-slurm.exr" "$s0/outside.exr" --max-relmse 1e-9 > "$s0/compare.out" 2>&1 ||
    { cat "$s0/compare.out"; fail "the render inside Slurm differs from the one outside"; }
say "scenario 0 passed in $(secs $(($(now_ms) - t0))) s"
passed=$((passed + 1))
merge_help=$("$kettle" merge --help 2>&1 || true)
render_help=$("$kettle" render --help 2>&1 || true)
[[ $merge_help == *--allow-gaps* && $render_help == *--samples* ]] ||
    fail "$kettle has no 'merge --allow-gaps' or 'render --samples': the kettle side of issue 11 is missing"

# ---------------------------------------------------------------- scenario 1
spp=${KETTLE_SLURM_SPP:-16}
shards=4
say "scenario 1: $shards-shard render of $scene, $spp spp, against one whole render"
t0=$(now_ms)
s1=$tmp/s1
mkdir -p "$s1"
submit "$scene" --spp "$spp" --shards "$shards" --out "$s1/merged.exr" --kettle "$kettle" \
    --render-args "--seed 7" --time=10
S1_array=$sub_array S1_merge=$sub_merge S1_parts=$sub_parts
wait_jobs "$S1_array,$S1_merge"
t1=$(now_ms)
for ((i = 0; i < shards; i++)); do
    l=$(task_line "$S1_array" "$i")
    [[ $(field "$l" JobState) == COMPLETED && $(field "$l" ExitCode) == 0:0 ]] ||
        fail "shard $i: $(field "$l" JobState) exit $(field "$l" ExitCode) (want COMPLETED 0:0)"
done
l=$(job_lines "$S1_merge")
[[ $(field "$l" JobState) == COMPLETED ]] || fail "merge job: $(field "$l" JobState) $(field "$l" Reason)"
[[ -s $s1/merged.exr ]] || fail "no $s1/merged.exr"
say "  array $S1_array and merge $S1_merge COMPLETED in $(secs $((t1 - t0))) s (submit to merged image)"
report_overheads "$t0" "$S1_array" "$S1_merge" "$S1_parts" "$s1/merged.exr"
t2=$(now_ms)
"$kettle" render "$scene" --spp "$spp" --seed 7 -o "$s1/single.exr" -q || fail "single render failed"
say "  one whole render ($spp spp, no Slurm): $(secs $(($(now_ms) - t2))) s"
set +e
cmp_out=$("$kettle" compare "$s1/merged.exr" "$s1/single.exr" --max-relmse 1e-9 2>&1)
rc=$?
set -e
sed 's/^/  | /' <<< "$cmp_out"
((rc == 0)) || fail "merged and single renders differ (kettle compare exit $rc)"
say "scenario 1 passed in $(secs $(($(now_ms) - t0))) s"
passed=$((passed + 1))

# ---------------------------------------------------------------- scenario 2
spp2=18   # an uneven split: shards [0,4) [4,9) [9,13) [13,18)
cancel=2
read -r cb ce <<< "$(shard_range "$spp2" "$shards" "$cancel")"
say "scenario 2: $shards shards of $spp2 spp, shard $cancel (samples [$cb, $ce)) cancelled before it runs"
t0=$(now_ms)
s2=$tmp/s2
mkdir -p "$s2"
# Held, so that the cancel surely comes before the shard starts; then released.
submit "$scene" --spp "$spp2" --shards "$shards" --out "$s2/merged.exr" --kettle "$kettle" \
    --render-args "--seed 7" --time=10 --hold
S2_array=$sub_array S2_merge=$sub_merge S2_parts=$sub_parts
scancel "${S2_array}_$cancel" || fail "scancel ${S2_array}_$cancel failed"
scontrol release "$S2_array" || fail "scontrol release $S2_array failed"
scontrol release "$S2_merge" 2> /dev/null || true  # may already be cancelled: the dependency failed
wait_jobs "$S2_array,$S2_merge"
for ((i = 0; i < shards; i++)); do
    l=$(task_line "$S2_array" "$i")
    st=$(field "$l" JobState) || st=
    if ((i == cancel)); then
        # A pending task cancelled before it was split off the array has no record left.
        [[ -z $st || $st == CANCELLED ]] || fail "cancelled shard $i: state $st"
        [[ ! -e $S2_parts/part-$i.exr ]] || fail "cancelled shard $i wrote its part"
    else
        [[ $st == COMPLETED ]] || fail "shard $i: $st (want COMPLETED)"
    fi
done
l=$(job_lines "$S2_merge")
[[ $(field "$l" JobState) == CANCELLED ]] ||
    fail "merge job: $(field "$l" JobState) (want CANCELLED: afterok cannot be met)"
say "  merge job $S2_merge: CANCELLED, Reason=$(field "$l" Reason) Dependency=$(field "$l" Dependency)"
[[ ! -e $s2/merged.exr ]] || fail "the merge job wrote $s2/merged.exr"
set +e
"$kettle" merge "$S2_parts"/part-*.exr --spp "$spp2" -o "$s2/manual.exr" > "$s2/merge.out" 2> "$s2/merge.err"
rc=$?
set -e
sed 's/^/  | /' "$s2/merge.err"
((rc == 1)) || fail "kettle merge without shard $cancel: exit $rc (want 1)"
grep -qF "missing samples [$cb, $ce)" "$s2/merge.err" || fail "kettle merge did not name 'missing samples [$cb, $ce)'"
n=$(grep -c 'missing samples \[' "$s2/merge.err" || true)
((n == 1)) || fail "kettle merge named $n missing ranges (want exactly 1)"
"$kettle" merge "$S2_parts"/part-*.exr --spp "$spp2" --allow-gaps -o "$s2/gaps.exr" > /dev/null 2> "$s2/gaps.err" ||
    fail "kettle merge --allow-gaps failed: $(cat "$s2/gaps.err")"
[[ -s $s2/gaps.exr ]] || fail "kettle merge --allow-gaps wrote no image"
say "scenario 2 passed in $(secs $(($(now_ms) - t0))) s"
passed=$((passed + 1))

# ---------------------------------------------------------------- scenario 3
spp3=${KETTLE_SLURM_RESUME_SPP:-262144}
if ((cpus < 2)); then
    say "scenario 3 skipped: it needs 2 CPUs to run both shards at once ($cpus here)"
    say "all done in $(secs $(($(now_ms) - t_start))) s"
    echo "slurm_test: $passed passed, 0 failed, 1 skipped"
    exit 0
fi
say "scenario 3: 2 shards of $spp3 spp with --requeue: shard 0 gets SIGTERM (scancel --signal=TERM --batch)," \
    "shard 1 is requeued; both resume their parts"
t0=$(now_ms)
s3=$tmp/s3
mkdir -p "$s3"
# --checkpoint: each part is on disk once its shard is under way, so the signals below go when
# both have rendered something, not after a fixed sleep.
args3=("$scene" --spp "$spp3" --shards 2 --out "$s3/merged.exr" --kettle "$kettle" --render-args "--seed 7 --checkpoint 0.5"
    --time=10 --requeue)
submit "${args3[@]}"
S3_array=$sub_array S3_merge=$sub_merge S3_parts=$sub_parts
started() {  # the shard's log line comes right before exec kettle
    grep -q '^kettle-shard:' "$S3_parts/logs/${S3_array}_0.log" 2> /dev/null &&
        grep -q '^kettle-shard:' "$S3_parts/logs/${S3_array}_1.log" 2> /dev/null
}
wait_until 60 "both shards to start" started
parts_written() { [[ -e $S3_parts/part-0.exr && -e $S3_parts/part-1.exr ]]; }
wait_until 120 "both shards to write their first checkpoint" parts_written
l0=$(task_line "$S3_array" 0) l1=$(task_line "$S3_array" 1)
if [[ $(field "$l0" JobState) != RUNNING || $(field "$l1" JobState) != RUNNING ]]; then
    say "  NOTE: a shard ended before the signal (raise KETTLE_SLURM_RESUME_SPP): the signal and requeue reach a finished shard"
fi
scancel --signal=TERM --batch "${S3_array}_0" 2> /dev/null || say "  NOTE: scancel --signal: shard 0 had ended"
scontrol requeue "${S3_array}_1" || fail "scontrol requeue ${S3_array}_1 failed"
# A requeued job is eligible again cred_expire + 1 s later (its BeginTime; AuthInfo above).
# Starting it sooner ("scontrol update StartTime=now") fails it: "Job credential revoked".
wait_jobs "$S3_array,$S3_merge"
l0=$(task_line "$S3_array" 0) l1=$(task_line "$S3_array" 1) lm=$(job_lines "$S3_merge")
say "  shard 0: $(field "$l0" JobState) exit $(field "$l0" ExitCode); shard 1: $(field "$l1" JobState)" \
    "restarts $(field "$l1" Restarts); merge: $(field "$lm" JobState) $(field "$lm" Reason)"
if [[ $(field "$l0" JobState) == COMPLETED ]]; then
    say "  NOTE: shard 0 finished before the signal; not checking its exit 130"
    interrupted=0
    [[ $(field "$lm" JobState) == COMPLETED ]] || fail "merge job: $(field "$lm" JobState) $(field "$lm" Reason)"
else
    [[ $(field "$l0" ExitCode) == 130:0 ]] ||
        fail "shard 0 after SIGTERM: exit $(field "$l0" ExitCode) (want 130:0: kettle, exec'd as the batch shell, saves and exits 130)"
    [[ -e $S3_parts/part-0.exr ]] || fail "shard 0 left no partial part after SIGTERM"
    interrupted=1
    [[ $(field "$lm" JobState) == CANCELLED ]] || fail "merge job: $(field "$lm" JobState) (want CANCELLED: shard 0 failed)"
fi
[[ $(field "$l1" JobState) == COMPLETED ]] || fail "requeued shard 1: $(field "$l1" JobState)"
grep -q '^kettle-shard: .*(resume)' "$S3_parts/logs/${S3_array}_1.log" ||
    fail "requeued shard 1 did not run with --resume"
if ((interrupted)); then
    say "  shard 0 again: render-array.sh ... --tasks 0"
    submit "${args3[@]}" --tasks 0
    S3B_array=$sub_array S3B_merge=$sub_merge
    wait_jobs "$S3B_array,$S3B_merge"
    l0=$(task_line "$S3B_array" 0) lm=$(job_lines "$S3B_merge")
    [[ $(field "$l0" JobState) == COMPLETED ]] || fail "resubmitted shard 0: $(field "$l0" JobState)"
    grep -q '^kettle-shard: .*(resume)' "$S3_parts/logs/${S3B_array}_0.log" ||
        fail "resubmitted shard 0 did not run with --resume"
    [[ $(field "$lm" JobState) == COMPLETED ]] || fail "merge job $S3B_merge: $(field "$lm" JobState) $(field "$lm" Reason)"
fi
[[ -s $s3/merged.exr ]] || fail "no $s3/merged.exr (the merge checks that the parts cover [0, $spp3))"
say "scenario 3 passed in $(secs $(($(now_ms) - t0))) s"
passed=$((passed + 1))

say "all done in $(secs $(($(now_ms) - t_start))) s (cluster start $(secs $((t_up - t_start))) s)"
echo "slurm_test: $passed passed, 0 failed"
