#!/bin/bash
# Strong scaling of a sharded render on a real one-machine Slurm (issue 11).
#
#   bench/slurm/strong_scaling.sh [KETTLE] [REPO]
#
# KETTLE: the kettle binary (default: kettle on PATH, else REPO/build/kettle); it is copied
# into the temp folder first, so that a rebuild during the run cannot mix two versions.
# REPO: the repository root (default: two folders above this script). Needs root and
# slurm-wlm + munge (scripts/slurm/local-cluster.sh check); exit 77 without them.
#
# On one cluster (scripts/slurm/local-cluster.sh), ROUNDS times (odd rounds in the order
# below, even rounds reversed, so that a drift of the machine shows):
#   plain      kettle render SCENE --spp N (one process, no Slurm)
#   a<K>       render-array.sh --shards K --cpus-per-task=2: one shard at a time, each on
#              both cores (K = 1 2 4)
#   b<K>       POCL_MAX_PTHREAD_COUNT=1 render-array.sh --shards K --cpus-per-task=1: two
#              single-threaded shards at a time (K = 1 2 4). The variable reaches the shards
#              through sbatch's default --export=ALL: "--export=ALL,VAR=VALUE" works too but
#              delays every job's start by about a second here (Slurm 22.05).
# For each: wall time submit -> merged image, the shards' own render times (kettle's
# "render X s"), each shard's fixed cost (its wall time from its "kettle-shard: ... at T"
# line to its part file's mtime, minus its render time: process start, OpenCL platform,
# scene parse, BVH, kernel build, writing the part), Slurm's overheads (submit -> first
# shard running, time inside the array with no shard running, last part written -> merge
# running), the merge time, the cores the kettle processes used (from /proc over 2 s,
# 2.5 s after the start) and relMSE of the merged image against the plain render.
# Then at 1920x1080: one 1-sample shard of SCENE (a copy with the resolution raised) for the
# fixed cost of a final-frame shard; P one-sample renders (--samples i:1, two
# single-threaded at a time) of a cheap scene written to the temp folder, and `kettle merge`
# of 1 part and of all P parts, twice; and a paper estimate for P nodes.
#
# Writes OUT/scaling.csv (one row per run), OUT/shards.csv (one row per shard), OUT/hd.csv
# (the 1920x1080 shard's fixed cost, the parts' costs, the merge timings); prints a markdown
# summary on stdout, progress on stderr. About 8 minutes on 2 cores with the defaults.
#
# Environment (all optional):
#   KETTLE_BENCH_SPP=N          samples per pixel (default 288: ~21 s for spheres.pbrt on 2 cores)
#   KETTLE_BENCH_SCENE=FILE     scene (default REPO/scenes/spheres.pbrt)
#   KETTLE_BENCH_ROUNDS=R       repetitions of every configuration (default 2)
#   KETTLE_BENCH_SHARDS="1 2 4" shard counts
#   KETTLE_BENCH_MERGE_PARTS=P  parts of the 1920x1080 merge (default 64; 0: skip it)
#   KETTLE_BENCH_OUT=DIR        where the CSV files go (default REPO/docs/slurm)
#   KETTLE_BENCH_TMP=DIR        where the temp folder goes (default /tmp; keep it short)
#   KETTLE_BENCH_KEEP=1         keep the temp folder (kept anyway on a failure)
set -euo pipefail

say() { printf '[strong_scaling %s] %s\n' "$(date +%T)" "$*" >&2; }
fail() { say "FAIL: $*"; exit 1; }

here=$(dirname -- "$(realpath -- "$0")")
repo=$(realpath -- "${2:-$here/../..}")
if (($# >= 1)); then
    kettle_src=$1
else
    kettle_src=$(command -v kettle 2> /dev/null || echo "$repo/build/kettle")
fi
[[ -f $kettle_src && -x $kettle_src ]] || fail "kettle binary '$kettle_src' is not an executable file"
local_cluster=$repo/scripts/slurm/local-cluster.sh
render_array=$repo/scripts/slurm/render-array.sh
job_times=$repo/scripts/slurm/job-times.sh
for f in "$local_cluster" "$render_array" "$job_times"; do
    [[ -x $f ]] || fail "$f is missing or not executable"
done
# shellcheck source=../../scripts/slurm/lib.sh
source "${local_cluster%/*}/lib.sh"
if ! why=$("$local_cluster" check 2>&1); then
    say "SKIP: $why"
    exit 77
fi
spp=${KETTLE_BENCH_SPP:-288}
scene=$(realpath -s -- "${KETTLE_BENCH_SCENE:-$repo/scenes/spheres.pbrt}")
[[ -f $scene ]] || fail "scene $scene not found"
rounds=${KETTLE_BENCH_ROUNDS:-2}
read -r -a shard_counts <<< "${KETTLE_BENCH_SHARDS:-1 2 4}"
merge_parts=${KETTLE_BENCH_MERGE_PARTS:-64}
out=${KETTLE_BENCH_OUT:-$repo/docs/slurm}
mkdir -p -- "$out"
out=$(realpath -- "$out")
seed=7
unset POCL_MAX_PTHREAD_COUNT   # the plain render and the a<K> shards use every core

tmp=$(mktemp -d "${KETTLE_BENCH_TMP:-/tmp}/kbench.XXXXXX")
cluster_started=0
print_logs() { "$local_cluster" logs "$tmp" >&2; }
trap 'finish_cluster_script "$local_cluster" "$tmp" "$cluster_started" "${KETTLE_BENCH_KEEP:-0}" print_logs' EXIT
trap 'exit 130' INT TERM

kettle=$tmp/kettle
cp -- "$kettle_src" "$kettle"
now() { date +%s.%N; }
calc() { awk "BEGIN { printf \"%.${2:-3}f\", $1 }"; }   # EXPR [DECIMALS]

# Cores used by the kettle processes whose command line holds PATTERN, over 2 s:
# prints "PROCESSES CORES THREADS" (0 0 0 when none ran through the window).
clk_tck=$(getconf CLK_TCK)
kettle_pids() {  # PATTERN
    local d comm
    for d in /proc/[0-9]*; do
        read -r comm 2> /dev/null < "$d/comm" || continue
        [[ $comm == kettle ]] || continue
        tr '\0' ' ' 2> /dev/null < "$d/cmdline" | grep -qF -- "$1" && echo "${d#/proc/}"
    done
    return 0
}
cpu_ticks() {  # PID: utime + stime, and the thread count
    local s
    read -r s 2> /dev/null < "/proc/$1/stat" || return 1
    s=${s##*) }
    set -- $s
    echo "$((${12} + ${13})) ${18}"
}
cpu_use() {  # PATTERN
    local p a b t n=0 ticks=0 threads=0
    declare -A t0=()
    for p in $(kettle_pids "$1"); do
        a=$(cpu_ticks "$p") && t0[$p]=${a% *}
    done
    sleep 2
    for p in "${!t0[@]}"; do
        b=$(cpu_ticks "$p") || continue
        n=$((n + 1)) ticks=$((ticks + ${b% *} - t0[$p])) threads=$((threads + ${b#* }))
    done
    echo "$n $(calc "$ticks / $clk_tck / 2" 2) $threads"
}
sample_cpu() {  # PATTERN START_EPOCH FILE: 2.5 s after START, in the background
    (
        sleep "$(calc "$2 + 2.5 - $(now)")" 2> /dev/null || true
        cpu_use "$1" > "$3"
    ) &
    sampler=$!
}

# kettle's "BVH x s (depth d), kernel build y s, render z s" line
kettle_times() {  # LOG...: "RENDER BVH KERNEL" summed over kettle's timing lines
    awk '/^kettle: BVH .*, render [0-9.]+ s$/ {
        for (k = 2; k < NF; k++) { if ($k == "BVH") b += $(k+1); if ($k == "build") c += $(k+1); if ($k == "render") r += $(k+1) }
        n++
    } END { if (n) printf "%.3f %.3f %.3f\n", r, b, c }' "$@"
}

# ---------------------------------------------------------------- cluster
say "temp folder $tmp; $(
    "$kettle" --version 2> /dev/null | head -n 1
) (copied from $kettle_src); POCL_CACHE_DIR=${POCL_CACHE_DIR:-(unset: the PoCL default)}"
cluster_started=1
conf=$(LOCAL_CLUSTER_OWNER=$$ "$local_cluster" start "$tmp") || fail "local-cluster.sh start $tmp failed"
eval "$conf"
cpus=$(sinfo -h -o %c)
device=$("$kettle" devices 2>&1 | sed 's/^ *//' | paste -sd ' ' -)
cpu_model=$(lscpu | sed -n 's/^Model name: *//p' | head -n 1)
say "device: $device"
say "CPU: $cpu_model, $cpus CPUs"

say "warm-up: 1 spp (fills PoCL's kernel cache)"
"$kettle" render "$scene" --spp 1 --seed "$seed" -o "$tmp/warmup.exr" -q 2> "$tmp/warmup.log" ||
    { cat "$tmp/warmup.log" >&2; fail "warm-up render failed"; }
res=$(sed -n 's/^kettle: rendering .*: \([0-9]*x[0-9]*\), .*/\1/p' "$tmp/warmup.log")
width=${res%x*} height=${res#*x}
[[ -n $width && -n $height ]] || fail "no resolution in kettle's output: $(cat "$tmp/warmup.log")"

# ---------------------------------------------------------------- runs
runs=$tmp/runs.txt shards_txt=$tmp/shards.txt
: > "$runs"
: > "$shards_txt"

# Every row of runs.txt: round config shards cpus_per_task pocl_threads wall render_sum
# render_max fixed_mean fixed_max bvh_kernel_mean submit_to_first array_gap last_to_merge
# merge procs cores threads image
run_plain() {  # ROUND
    local r=$1 d=$tmp/r$1-plain t0 t1 render bvh kernel
    mkdir -p "$d"
    say "round $r: plain kettle render --spp $spp"
    t0=$(now)
    "$kettle" render "$scene" --spp "$spp" --seed "$seed" -o "$d/single.exr" -q 2> "$d/render.log" &
    local pid=$!
    sample_cpu "$d/single.exr" "$t0" "$d/cpu"
    wait "$pid" || { cat "$d/render.log" >&2; fail "plain render failed"; }
    t1=$(now)
    wait "$sampler" || true
    read -r render bvh kernel <<< "$(kettle_times "$d/render.log")"
    [[ -n $render ]] || fail "no render time in $d/render.log"
    local wall fixed
    wall=$(calc "$t1 - $t0") fixed=$(calc "$t1 - $t0 - $render")
    echo "$r plain - - default $wall $render $render $fixed $fixed $(calc "$bvh + $kernel") - - - - $(cat "$d/cpu") $d/single.exr" >> "$runs"
    say "  wall $wall s, render $render s, fixed $fixed s (BVH $bvh s, kernel build $kernel s); cpu: $(cat "$d/cpu")"
}

job_line() { scontrol show job -o "$1" 2> /dev/null || true; }
jobs_ended() { local q; q=$(squeue -h -j "$1" -o %i 2> /dev/null) || return 1; [[ -z $q ]]; }

run_slurm() {  # ROUND WAY(a|b) SHARDS
    local r=$1 way=$2 k=$3 c=2 threads=default env=() d reply aj mj parts t0 i
    if [[ $way == b ]]; then
        c=1 threads=1 env=(POCL_MAX_PTHREAD_COUNT=1)
    fi
    d=$tmp/r$r-$way$k
    mkdir -p "$d"
    say "round $r: $way$k: $k shard(s), --cpus-per-task=$c${env:+, ${env[*]}}"
    t0=$(now)
    reply=$(env "${env[@]}" "$render_array" "$scene" --spp "$spp" --shards "$k" --out "$d/merged.exr" \
        --kettle "$kettle" --render-args "--seed $seed" --time=20 "--cpus-per-task=$c" 2> "$d/submit.err") ||
        { cat "$d/submit.err" >&2; fail "render-array.sh failed"; }
    aj=$(sed -n 's/^array job //p' <<< "$reply") mj=$(sed -n 's/^merge job //p' <<< "$reply")
    parts=$(sed -n 's/^parts //p' <<< "$reply")
    sample_cpu "$parts" "$t0" "$d/cpu"
    for ((i = 0; i < 6000; i++)); do
        jobs_ended "$aj,$mj" && break
        sleep 0.2
    done
    jobs_ended "$aj,$mj" || fail "jobs $aj,$mj still running after 20 minutes"
    wait "$sampler" || true
    local l st
    while IFS= read -r l; do
        st=$(sed -n 's/.* JobState=\([^ ]*\) .*/\1/p' <<< "$l")
        [[ $st == COMPLETED ]] || { cat "$parts"/logs/*.log >&2; fail "$way$k: a job ended $st: $l"; }
    done < <(job_line "$aj"; job_line "$mj")
    [[ -s $d/merged.exr ]] || fail "$way$k: no merged image"
    "$job_times" "$parts" "$aj" "$mj" > "$d/times"
    awk -v t0="$t0" -v r="$r" -v cfg="$way$k" -v k="$k" -v c="$c" -v th="$threads" \
        -v cpu="$(cat "$d/cpu")" -v img="$d/merged.exr" -v shards="$shards_txt" '
        $1 == "shard" {
            n++; s[n] = $3 - t0; e[n] = $4 - t0; w = $4 - $3
            rs += $5; if ($5 > rm) rm = $5
            f = w - $5; fs += f; if (f > fm) fm = f; bk += $6 + $7
            printf "%s %s %s %s %.3f %.3f %.3f %.3f %.3f %.3f %.3f\n", r, cfg, k, $2, s[n], e[n], w, $5, $6, $7, f >> shards
        }
        $1 == "merge" { ms = $3 - t0; me = $4 - t0 }
        END {
            # sort the shards by start; union of their [start, end] intervals
            for (i = 2; i <= n; i++) for (j = i; j > 1 && s[j] < s[j-1]; j--) {
                x = s[j]; s[j] = s[j-1]; s[j-1] = x; x = e[j]; e[j] = e[j-1]; e[j-1] = x
            }
            first = s[1]; last = e[1]; u = 0; cs = s[1]; ce = e[1]
            for (i = 2; i <= n; i++) {
                if (s[i] > ce) { u += ce - cs; cs = s[i]; ce = e[i] } else if (e[i] > ce) ce = e[i]
                if (e[i] > last) last = e[i]
            }
            u += ce - cs
            printf "%s %s %s %s %s %.3f %.3f %.3f %.3f %.3f %.3f %.3f %.3f %.3f %.3f %s %s\n", r, cfg, k, c, th,
                me, rs, rm, fs / n, fm, bk / n, first, (last - first) - u, ms - last, me - ms, cpu, img
        }' "$d/times" >> "$runs"
    say "  $(tail -n 1 "$runs" | awk '{ printf "wall %s s, render sum %s max %s, fixed mean %s max %s, submit->first %s, gaps %s, last->merge %s, merge %s; cpu: %s procs %s cores %s threads", $6, $7, $8, $9, $10, $12, $13, $14, $15, $16, $17, $18 }')"
}

configs=(plain)
for k in "${shard_counts[@]}"; do configs+=("a$k"); done
for k in "${shard_counts[@]}"; do configs+=("b$k"); done
t_bench=$(now)
for ((r = 1; r <= rounds; r++)); do
    order=("${configs[@]}")
    if ((r % 2 == 0)); then
        order=()
        for ((i = ${#configs[@]} - 1; i >= 0; i--)); do order+=("${configs[i]}"); done
    fi
    for cfg in "${order[@]}"; do
        case $cfg in
            plain) run_plain "$r" ;;
            a*) run_slurm "$r" a "${cfg#a}" ;;
            b*) run_slurm "$r" b "${cfg#b}" ;;
        esac
    done
done
say "scaling runs done in $(calc "$(now) - $t_bench" 1) s"

# relMSE of every image against the plain render of its round; speed-up vs that plain wall
say "kettle compare: every merged image against the plain render of its round"
{
    echo "round,config,shards,cpus_per_task,pocl_threads,spp,wall_s,speedup_vs_plain,render_sum_s,render_max_s,fixed_mean_s,fixed_max_s,bvh_kernel_mean_s,submit_to_first_start_s,array_gap_s,last_end_to_merge_start_s,merge_s,kettle_procs_sampled,kettle_cores_sampled,kettle_threads_sampled,relmse_vs_plain"
    while read -r rr cfg k c th wall rs rm fm fx bk sf gap lm mg np nc nt img; do
        plain_img=$tmp/r$rr-plain/single.exr
        plain_wall=$(awk -v r="$rr" '$1 == r && $2 == "plain" { print $6 }' "$runs")
        rel=$("$kettle" compare "$img" "$plain_img" 2>&1 | sed -n 's/^relMSE //p')
        [[ -n $rel ]] || fail "kettle compare $img $plain_img printed no relMSE"
        [[ $k == - ]] && k=0
        [[ $c == - ]] && c=$cpus
        printf '%s\n' "$rr,$cfg,$k,$c,$th,$spp,$wall,$(calc "$plain_wall / $wall"),$rs,$rm,$fm,$fx,$bk,${sf/#-/},${gap/#-/},${lm/#-/},${mg/#-/},$np,$nc,$nt,$rel"
    done < "$runs"
} > "$out/scaling.csv"
{
    echo "round,config,shards,task,start_after_submit_s,end_after_submit_s,wall_s,render_s,bvh_s,kernel_build_s,fixed_s"
    tr ' ' ',' < "$shards_txt"
} > "$out/shards.csv"
say "wrote $out/scaling.csv and $out/shards.csv"

# ---------------------------------------------------------------- 1920x1080: fixed cost and merge
# Rows of OUT/hd.csv: measurement,run,parts,wall_s,render_s,bvh_s,kernel_build_s,fixed_s,peak_rss_mb
hd_rows=()
if ((merge_parts > 0)); then
    hd=$tmp/hd
    mkdir -p "$hd/parts" "$hd/logs"
    # The stand-in final frame: this scene at 1920x1080 (a copy in the temp folder: fine for a
    # scene that reads no other files by relative path, as scenes/spheres.pbrt).
    sed -E 's/"integer xresolution" *\[ *[0-9]+ *\]/"integer xresolution" [ 1920 ]/;
            s/"integer yresolution" *\[ *[0-9]+ *\]/"integer yresolution" [ 1080 ]/' "$scene" > "$hd/scene-1080.pbrt"
    say "1920x1080: one 1-sample shard of $scene (the fixed cost of a final-frame shard), twice"
    for run in 1 2; do
        s0=$(now)
        "$kettle" render "$hd/scene-1080.pbrt" --samples 0:1 --seed "$seed" -o "$hd/scene-1080-$run.exr" -q 2> "$hd/scene-1080-$run.log" ||
            { cat "$hd/scene-1080-$run.log" >&2; fail "1920x1080 render of $scene failed"; }
        w=$(calc "$(now) - $s0")
        grep -q '^kettle: rendering .*: 1920x1080,' "$hd/scene-1080-$run.log" || fail "$hd/scene-1080.pbrt did not render at 1920x1080"
        read -r rt bt kt <<< "$(kettle_times "$hd/scene-1080-$run.log")"
        hd_rows+=("scene-1080p-1spp-shard,$run,1,$w,$rt,$bt,$kt,$(calc "$w - $rt"),")
        say "  run $run: wall $w s, render $rt s, BVH $bt s, kernel build $kt s, fixed $(calc "$w - $rt") s"
    done
    cat > "$hd/cheap.pbrt" << 'EOF'
# strong_scaling.sh: a cheap 1920x1080 scene for the merge timing (one sphere on a floor).
LookAt 0 -5 1.6   0 0 0.5   0 0 1
Camera "perspective" "float fov" [ 32 ]
Film "rgb" "integer xresolution" [ 1920 ] "integer yresolution" [ 1080 ]
Sampler "independent" "integer pixelsamples" [ 1 ]
Integrator "volpath" "integer maxdepth" [ 1 ]
PixelFilter "box"
WorldBegin
LightSource "infinite" "rgb L" [ 0.3 0.35 0.45 ]
LightSource "distant" "point3 from" [ 2 -3 4 ] "point3 to" [ 0 0 0 ] "rgb L" [ 1.5 1.4 1.2 ]
AttributeBegin
  Material "diffuse" "rgb reflectance" [ 0.5 0.5 0.45 ]
  Shape "trianglemesh" "integer indices" [ 0 1 2 0 2 3 ]
      "point3 P" [ -6 -6 0   6 -6 0   6 6 0   -6 6 0 ]
AttributeEnd
AttributeBegin
  Translate 0 0 0.5
  Material "diffuse" "rgb reflectance" [ 0.2 0.5 0.7 ]
  Shape "sphere" "float radius" 0.5
AttributeEnd
EOF
    say "merge: $merge_parts one-sample parts of a 1920x1080 film of a cheap scene ($cpus single-threaded renders at a time)"
    t0=$(now)
    export kettle hd seed
    seq 0 $((merge_parts - 1)) | xargs -P "$cpus" -I{} bash -c '
        i=$1; p=$(printf "%s/parts/part-%03d.exr" "$hd" "$i")
        s=$(date +%s.%N)
        POCL_MAX_PTHREAD_COUNT=1 "$kettle" render "$hd/cheap.pbrt" --samples "$i:1" --seed "$seed" -o "$p" -q 2> "$hd/logs/$i.log" || exit 255
        echo "wall $s $(date +%s.%N)" >> "$hd/logs/$i.log"' _ {} ||
        fail "rendering the 1920x1080 parts failed (logs in $hd/logs)"
    parts_wall=$(calc "$(now) - $t0" 1)
    p_wall=$(cat "$hd"/logs/*.log | awk '/^wall / { w += $3 - $2; n++ } END { printf "%.3f", w / n }')
    read -r p_render p_bvh p_kernel <<< "$(kettle_times "$hd"/logs/*.log)"
    p_render=$(calc "$p_render / $merge_parts") p_bvh=$(calc "$p_bvh / $merge_parts") p_kernel=$(calc "$p_kernel / $merge_parts")
    parts_mb=$(du -sm "$hd/parts" | cut -f1)
    hd_rows+=("cheap-1080p-1spp-part-mean,1,$merge_parts,$p_wall,$p_render,$p_bvh,$p_kernel,$(calc "$p_wall - $p_render"),")
    say "  $merge_parts parts in $parts_wall s ($parts_mb MB): per part wall $p_wall s, render $p_render s," \
        "BVH $p_bvh s, fixed $(calc "$p_wall - $p_render") s (single-threaded, $cpus at once)"
    merge_once() {  # N_PARTS RUN
        local files=("$hd"/parts/part-*.exr) t s rss=
        files=("${files[@]:0:$1}")
        s=$(now)
        if [[ -x /usr/bin/time ]]; then
            /usr/bin/time -f 'maxrss_kb %M' -o "$hd/time.out" "$kettle" merge "${files[@]}" --spp "$1" -o "$hd/merged-$1.exr" > "$hd/merge.err" 2>&1 ||
                { cat "$hd/merge.err" >&2; fail "kettle merge of $1 parts failed"; }
            rss=$(awk '/^maxrss_kb/ { printf "%.0f", $2 / 1024 }' "$hd/time.out")
        else
            "$kettle" merge "${files[@]}" --spp "$1" -o "$hd/merged-$1.exr" > "$hd/merge.err" 2>&1 ||
                { cat "$hd/merge.err" >&2; fail "kettle merge of $1 parts failed"; }
        fi
        t=$(calc "$(now) - $s")
        hd_rows+=("merge-1080p,$2,$1,$t,,,,,$rss")
        say "  kettle merge of $1 part(s), run $2: $t s, peak RSS ${rss:-?} MB"
    }
    for run in 1 2; do
        merge_once 1 "$run"
        merge_once "$merge_parts" "$run"
    done
    {
        echo "measurement,run,parts,wall_s,render_s,bvh_s,kernel_build_s,fixed_s,peak_rss_mb"
        printf '%s\n' "${hd_rows[@]}"
    } > "$out/hd.csv"
    say "wrote $out/hd.csv"
fi

# ---------------------------------------------------------------- summary (stdout)
vals_of() {  # CONFIG COLUMN(1-based, scaling.csv): the rounds' values, "v1/v2/..."
    awk -F, -v c="$1" -v k="$2" '$2 == c { s += $k; n++; v = v (v == "" ? "" : "/") $k } END { if (n) printf "%s", v }' "$out/scaling.csv"
}
echo "## Strong scaling: $scene, ${width}x$height, $spp spp, $rounds rounds"
echo
echo "$device; $cpu_model, $cpus CPUs"
echo
echo "| config | shards | cpus/task | wall s | speed-up | render sum s | render max s | fixed/shard s | submit->first s | gaps s | last->merge s | merge s | kettle cores | relMSE |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for cfg in "${configs[@]}"; do
    echo "| $cfg | $(vals_of "$cfg" 3 | cut -d/ -f1) | $(vals_of "$cfg" 4 | cut -d/ -f1) | $(vals_of "$cfg" 7) | $(vals_of "$cfg" 8) | $(vals_of "$cfg" 9) | $(vals_of "$cfg" 10) | $(vals_of "$cfg" 11) | $(vals_of "$cfg" 14) | $(vals_of "$cfg" 15) | $(vals_of "$cfg" 16) | $(vals_of "$cfg" 17) | $(vals_of "$cfg" 19) | $(vals_of "$cfg" 21) |"
done
echo
echo "(a/b: the rounds' values, in round order)"

# Paper estimate: this scene at 1920x1080 and 4096 spp, on 1 node and on P nodes like this one:
# cost per pixel-sample from the plain renders, fixed cost per node from the 1920x1080 shard.
if ((merge_parts > 0)); then
    hdcol() {  # MEASUREMENT COLUMN [PARTS]: mean over the runs
        awk -F, -v m="$1" -v k="$2" -v p="${3:-}" '$1 == m && (p == "" || $3 == p) { s += $k; n++ } END { printf "%.3f", s / n }' "$out/hd.csv"
    }
    c_ps=$(awk -F, -v px="$((width * height))" -v spp="$spp" '$2 == "plain" { s += $9; n++ } END { printf "%.4e", s / n / px / spp }' "$out/scaling.csv")
    fixed_s=$(hdcol scene-1080p-1spp-shard 8)
    sched=$(awk -F, '$2 ~ /^[ab]/ { s += $14 + $16; n++ } END { printf "%.3f", s / n }' "$out/scaling.csv")
    merge_p=$(hdcol merge-1080p 4 "$merge_parts")
    render1=$(calc "1920 * 1080 * 4096 * $c_ps" 1)
    t1=$(calc "$fixed_s + $render1" 1)
    tp=$(calc "$fixed_s + $render1 / $merge_parts + $sched + $merge_p" 1)
    echo
    echo "## Paper estimate: $scene at 1920x1080, 4096 spp, $merge_parts nodes like this one"
    echo
    echo "cost per pixel-sample $c_ps s on $cpus cores (plain renders); fixed per shard $fixed_s s (1920x1080, 1 spp);"
    echo "Slurm submit->first + last->merge $sched s; merge of $merge_parts 1920x1080 parts $merge_p s."
    echo "T(1) = $fixed_s + $render1 = $t1 s; T($merge_parts) = $fixed_s + $render1/$merge_parts + $sched + $merge_p = $tp s;" \
        "speed-up $(calc "$t1 / $tp" 1), efficiency $(calc "100 * $t1 / $tp / $merge_parts" 0) %"
fi
say "all done in $(calc "$(now) - $t_bench" 1) s"
