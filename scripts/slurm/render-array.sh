#!/bin/bash
# Sharded kettle render through one Slurm job array plus a merge job (issue 11).
# Run with --help for the usage. Needs only bash, coreutils and the Slurm client commands.
set -euo pipefail
# Empty arrays under set -u ("${a[@]}") need bash 4.4; the shard scripts run on the nodes' bash too.
if ((BASH_VERSINFO[0] < 4 || (BASH_VERSINFO[0] == 4 && BASH_VERSINFO[1] < 4))); then
    echo "${0##*/}: needs bash 4.4 or newer (this is $BASH_VERSION)" >&2
    exit 1
fi

prog=${0##*/}

usage() {
    cat <<EOF
Usage: $prog SCENE --spp N --shards K --out F.exr [options] [sbatch options...]

Renders the samples [0, N) of SCENE as K Slurm array tasks and merges them:

  array job  (sbatch --array=0-(K-1)): task i runs
               kettle render SCENE --samples BEGIN:COUNT -o F.parts/part-<i>.exr -q
             with BEGIN = floor(i*N/K), COUNT = floor((i+1)*N/K) - BEGIN;
             logs in F.parts/logs/<arrayjob>_<i>.log
  merge job  (sbatch --dependency=afterok:<arrayjob> --kill-on-invalid-dep=yes) runs
               kettle merge F.parts/part-*.exr --spp N -o F.exr
             log in F.parts/logs/merge-<job>.log

F.parts is F.exr without its extension plus ".parts" (F.png works too: merge writes PNG).

Options:
  --spp N               samples per pixel of the merged image (integer >= 1)
  --shards K            number of array tasks (integer, 1 <= K <= N)
  --out F.exr           merged image (.exr or .png); F.parts/ is created beside it
  --kettle PATH         kettle binary (default: kettle on PATH); made absolute, so it
                        must be at the same path on the compute nodes
  --render-args "ARGS"  more kettle render flags for every shard, split on blanks
                        (e.g. "--seed 7 --device pocl"); no quoting inside
  --max-running M       at most M shards at once (--array=0-(K-1)%M)
  --tasks LIST          submit only these shards (Slurm index list such as 2 or 0,3-5),
                        e.g. again after a shard failed; the merge still takes all K parts
  --dry-run             print the two batch scripts and sbatch command lines, submit nothing
  -h, --help            this text
  --                    everything after it goes to sbatch

Every other option (--partition=P, -p P, --time=T, --account=A, --requeue, --hold,
--signal=B:TERM@120, --gres=gpu:1, ...) goes, in order, to both sbatch calls. SCENE is
the first argument that is not an option and comes before any sbatch option.
--array and --dependency are the script's own and are refused.

Output on stdout, one per line (for scripts): "array job ID", "merge job ID",
"parts DIR", "output FILE". Paths are made absolute: they must be on a filesystem
that the compute nodes share. The batch scripts are kept as F.parts/shard.sbatch and
F.parts/merge.sbatch (job name, logs and working folder are #SBATCH lines in them).

A shard failed, timed out or was cancelled: the merge job is then cancelled by Slurm
(afterok can no longer be met). Once the other shards have ended, run the same command
again with --tasks I (or --tasks I,J-K): those shards continue their parts and a new
merge job follows them. Note: "scontrol requeue" of a *failed* task does not help the
merge: Slurm keeps the array's failure and cancels an afterok:ARRAY merge even when
every task has since completed; submit a new array (--tasks) instead.

Signals, requeue and resume: each shard execs kettle, so kettle itself is the batch
shell: Slurm's SIGTERM at the time limit, on preemption or from
"scancel --signal=TERM --batch" reaches kettle, which writes the samples it finished
to its part and exits 130. Use --signal=B:TERM@SECONDS ("B:": a plain --signal only
reaches job steps, and a shard has none besides the batch one). A shard whose part file
already exists is run with --resume PART: kettle continues a partial part and, for a
complete one, has nothing left to render (this script does not read EXR files; it
leaves "is it complete?" to kettle). So --requeue (a preempted or requeued running
shard resumes, and the first merge job still follows it), --tasks, or running this
script again with the same arguments all continue where the parts stopped.
F.parts/render.conf records N, K, the scene and the render flags; running again with
other values and the same --out is refused (remove F.parts or pick another --out).

Exit status: 0 when both jobs were submitted, 1 on a bad argument or a failed sbatch
(if the merge submission fails after the array was submitted, the array job id has
been printed and the array is left running).
EOF
}

die() {
    echo "$prog: $*" >&2
    exit 1
}

need_value() {  # OPTION REMAINING_ARGC
    (($2 >= 2)) || die "$1 needs a value (see --help)"
}

is_uint() { [[ $1 =~ ^[0-9]+$ ]]; }

scene='' spp='' shards='' out='' kettle=kettle render_args='' max_running='' tasks='' dry_run=0
sbatch_opts=()
while (($#)); do
    case $1 in
        -h|--help) usage; exit 0 ;;
        --spp) need_value "$1" $#; spp=$2; shift 2 ;;
        --spp=*) spp=${1#*=}; shift ;;
        --shards) need_value "$1" $#; shards=$2; shift 2 ;;
        --shards=*) shards=${1#*=}; shift ;;
        --out) need_value "$1" $#; out=$2; shift 2 ;;
        --out=*) out=${1#*=}; shift ;;
        --kettle) need_value "$1" $#; kettle=$2; shift 2 ;;
        --kettle=*) kettle=${1#*=}; shift ;;
        --render-args) need_value "$1" $#; render_args=$2; shift 2 ;;
        --render-args=*) render_args=${1#*=}; shift ;;
        --max-running) need_value "$1" $#; max_running=$2; shift 2 ;;
        --max-running=*) max_running=${1#*=}; shift ;;
        --tasks) need_value "$1" $#; tasks=$2; shift 2 ;;
        --tasks=*) tasks=${1#*=}; shift ;;
        --dry-run) dry_run=1; shift ;;
        --) shift; sbatch_opts+=("$@"); break ;;
        -a|-a*|--array|--array=*|-d|-d*|--dependency|--dependency=*)
            die "$1: the array and the merge dependency are set by $prog" ;;
        -*) sbatch_opts+=("$1"); shift ;;
        *)
            if [[ -z $scene && ${#sbatch_opts[@]} -eq 0 ]]; then
                scene=$1
            else
                sbatch_opts+=("$1")  # the value of an sbatch option such as "-p debug"
            fi
            shift ;;
    esac
done

[[ -n $scene ]] || die "no SCENE given (see --help)"
[[ -n $spp ]] || die "--spp N is required"
[[ -n $shards ]] || die "--shards K is required"
[[ -n $out ]] || die "--out F.exr is required"
positive() {  # NAME VALUE
    if ! is_uint "$2" || ((${#2} > 12 || 10#$2 < 1)); then die "$1 '$2' is not an integer >= 1 (12 digits at most)"; fi
}
positive --spp "$spp"
positive --shards "$shards"
spp=$((10#$spp)) shards=$((10#$shards))
((spp <= 1 << 24)) || die "--spp $spp is too large (a film counts at most 2^24 samples per pixel)"
((shards <= spp)) || die "--shards $shards is more than --spp $spp: a shard would have no samples"
if [[ -n $max_running ]]; then
    positive --max-running "$max_running"
    max_running=$((10#$max_running))
fi
if [[ -n $tasks ]]; then
    [[ $tasks =~ ^[0-9]+(-[0-9]+)?(,[0-9]+(-[0-9]+)?)*$ ]] ||
        die "--tasks '$tasks' is not a list of shard indices such as 2 or 0,3-5"
    IFS=, read -r -a ranges <<< "$tasks"
    for r in "${ranges[@]}"; do
        lo=$((10#${r%-*})) hi=$((10#${r#*-}))
        ((lo <= hi && hi < shards)) || die "--tasks: '$r' is not within the shards 0-$((shards - 1))"
    done
fi
[[ -e $scene ]] || die "scene '$scene' does not exist"
[[ -f $scene && -r $scene ]] || die "scene '$scene' is not a readable file"
case $out in
    *.exr|*.png) ;;
    *) die "--out '$out' must end in .exr or .png" ;;
esac
[[ ! -d $out ]] || die "--out '$out' is a directory"

# kettle: a path, or a name looked up on PATH; absolute either way.
if [[ $kettle != */* ]]; then
    found=$(command -v -- "$kettle" 2>/dev/null) || die "kettle binary '$kettle' not found on PATH (use --kettle PATH)"
    kettle=$found
fi
[[ -f $kettle && -x $kettle ]] || die "kettle binary '$kettle' is not an executable file"
kettle=$(realpath -- "$kettle")
# -s: keep symlinks in the scene path, so that its relative includes resolve as they would here.
scene=$(realpath -s -- "$scene")
out=$(realpath -s -m -- "$out")
parts=${out%.*}.parts
read -r -a render_arr <<< "$render_args" || true
for a in "${render_arr[@]}"; do
    case $a in
        --samples|--samples=*|--spp|--spp=*|-o|-o*|--outfile|--outfile=*|--resume|--resume=*)
            die "--render-args: $a is set by $prog" ;;
    esac
done

sbatch=$(command -v sbatch 2>/dev/null) || { ((dry_run)) && sbatch=sbatch; } ||
    die "sbatch not found on PATH: is the Slurm client installed (and SLURM_CONF set, off a cluster)?"

case $parts in
    *[\"$'\n']*) die "--out '$out': the path must not hold a double quote or a newline (#SBATCH lines)" ;;
esac
logs_pattern=${parts//%/%%}/logs   # % starts a Slurm file name pattern
name=${out##*/}
name=${name%.*}
name=${name//[^A-Za-z0-9._-]/_}
last=$((shards - 1))
width=${#last}   # part-<i> zero-padded to the digits of K-1, so the names sort by index
q() { printf '%q' "$1"; }

# What a parts folder holds; a second run must agree with it to reuse the parts.
conf="scene=$scene
spp=$spp
shards=$shards
render_args=${render_arr[*]}"

shard_script="#!/bin/bash
#SBATCH --job-name=\"kettle-shard-$name\"
#SBATCH --output=\"$logs_pattern/%A_%a.log\"
#SBATCH --open-mode=append
#SBATCH --chdir=\"$parts\"
# kettle shard, written by $prog: array task i of K renders samples
# [floor(i*N/K), floor((i+1)*N/K)) into $(q "$parts")/part-<i>.exr.
# Resubmit some tasks with: sbatch --array=2,5 [your sbatch options] $(q "$parts/shard.sbatch")
set -euo pipefail
kettle=$(q "$kettle")
scene=$(q "$scene")
parts=$(q "$parts")
spp=$spp shards=$shards width=$width
render_args=($(for a in "${render_arr[@]}"; do printf '%q ' "$a"; done))
i=\${SLURM_ARRAY_TASK_ID:?not a Slurm array task: submit with sbatch --array=0-$last $(q "$parts/shard.sbatch")}
if ((i < 0 || i >= shards)); then
    echo \"kettle-shard: array task \$i is outside 0-$last\" >&2
    exit 1
fi
begin=\$((i * spp / shards))
count=\$(((i + 1) * spp / shards - begin))
part=\$(printf '%s/part-%0*d.exr' \"\$parts\" \"\$width\" \"\$i\")
args=(render \"\$scene\" --samples \"\$begin:\$count\" -o \"\$part\" -q \"\${render_args[@]}\")
how=new
if [[ -e \$part ]]; then
    # Requeued or resubmitted: kettle continues a partial part; a complete one has nothing left.
    args+=(--resume \"\$part\")
    how=resume
fi
echo \"kettle-shard: task \$i of \$shards: samples [\$begin, \$((begin + count))) (\$how) on \$(uname -n) at \$(date +%s.%N)\" >&2
# exec: kettle becomes the batch shell, so Slurm's SIGTERM (time limit, preemption,
# --signal=B:TERM@T, scancel --signal=TERM --batch) reaches it and it saves its samples.
exec \"\$kettle\" \"\${args[@]}\"
"

merge_script="#!/bin/bash
#SBATCH --job-name=\"kettle-merge-$name\"
#SBATCH --output=\"$logs_pattern/merge-%j.log\"
#SBATCH --open-mode=append
#SBATCH --chdir=\"$parts\"
#SBATCH --kill-on-invalid-dep=yes
# kettle merge, written by $prog: merges the parts of $(q "$parts") into $(q "$out").
# Resubmit with: sbatch [--dependency=afterok:ARRAYJOB] [your sbatch options] $(q "$parts/merge.sbatch")
set -euo pipefail
kettle=$(q "$kettle")
parts=$(q "$parts")
out=$(q "$out")
spp=$spp shards=$shards width=$width
files=()
for ((i = 0; i < shards; i++)); do
    part=\$(printf '%s/part-%0*d.exr' \"\$parts\" \"\$width\" \"\$i\")
    if [[ -e \$part ]]; then files+=(\"\$part\"); else echo \"kettle-merge: no \$part\" >&2; fi
done
if ((\${#files[@]} == 0)); then
    echo \"kettle-merge: no parts in \$parts\" >&2
    exit 1
fi
echo \"kettle-merge: \${#files[@]} of \$shards parts on \$(uname -n) at \$(date +%s.%N)\" >&2
\"\$kettle\" merge \"\${files[@]}\" --spp \"\$spp\" -o \"\$out\"
echo \"kettle-merge: wrote \$out at \$(date +%s.%N)\" >&2
"

array_spec=${tasks:-0-$last}${max_running:+%$max_running}
# The job name, log files, working folder (and the merge's --kill-on-invalid-dep) are
# #SBATCH lines of the two scripts, so that a resubmission by hand keeps them.
shard_cmd=("$sbatch" --parsable "${sbatch_opts[@]}" "--array=$array_spec" "$parts/shard.sbatch")
merge_command() {  # ARRAY_JOB_ID
    merge_cmd=("$sbatch" --parsable "${sbatch_opts[@]}" "--dependency=afterok:$1" --kill-on-invalid-dep=yes
               "$parts/merge.sbatch")
}

if ((dry_run)); then
    printf '%s\n' "--- $parts/render.conf" "$conf" "--- $parts/shard.sbatch" "$shard_script" \
        "--- $parts/merge.sbatch" "$merge_script" "--- commands"
    merge_command ARRAY_JOB_ID
    printf '%q ' "${shard_cmd[@]}"; echo
    printf '%q ' "${merge_cmd[@]}"; echo
    exit 0
fi

mkdir -p -- "$parts/logs" || die "cannot create $parts/logs"
if [[ -e $parts/render.conf ]]; then
    old=$(<"$parts/render.conf")
    [[ $old == "$conf" ]] || die "$parts holds another render:
$old
  this one:
$conf
(remove $parts or choose another --out)"
    echo "$prog: $parts exists: shards with a part resume it" >&2
else
    printf '%s\n' "$conf" > "$parts/render.conf"
fi
printf '%s' "$shard_script" > "$parts/shard.sbatch"
printf '%s' "$merge_script" > "$parts/merge.sbatch"
chmod +x "$parts/shard.sbatch" "$parts/merge.sbatch"

job_id() {  # sbatch --parsable prints "ID" or "ID;CLUSTER"
    local id=${1%%;*}
    is_uint "$id" || return 1
    echo "$id"
}

reply=$("${shard_cmd[@]}") || die "sbatch of the array job failed (command: ${shard_cmd[*]})"
array_id=$(job_id "$reply") || die "sbatch printed '$reply', not a job id"
echo "array job $array_id"
merge_command "$array_id"
reply=$("${merge_cmd[@]}") ||
    die "sbatch of the merge job failed; array job $array_id is queued: merge later with sbatch $parts/merge.sbatch"
merge_id=$(job_id "$reply") || die "sbatch printed '$reply' for the merge job, not a job id"
echo "merge job $merge_id"
echo "parts $parts"
echo "output $out"
echo "$prog: shards ${tasks:-0-$last} of $shards, samples [0, $spp) of $scene; logs in $parts/logs" >&2
