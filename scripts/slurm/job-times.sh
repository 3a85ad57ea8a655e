#!/bin/bash
# Timings of one render-array.sh render, from its logs and part files (no accounting needed).
#
#   job-times.sh PARTS_DIR ARRAY_JOB [MERGE_JOB]
#
# PARTS_DIR is the F.parts folder that render-array.sh printed ("parts DIR"). One line per
# shard that has a log, then one for the merge job when MERGE_JOB is given:
#
#   shard TASK START END RENDER BVH KERNEL
#   merge JOB START END
#
# START and END are epoch seconds with nanoseconds. A shard's START is the time on its first
# "kettle-shard: ... at T" line (printed right before it execs kettle), its END the
# modification time of its part file; RENDER, BVH and KERNEL are the seconds kettle reports
# ("BVH x s (depth d), kernel build y s, render z s"), summed over the runs in the log (a
# requeued or resumed shard appends to it). The merge's START and END come from its
# "kettle-merge: N of K parts ... at T" and "kettle-merge: wrote F at T" lines. A value that
# is not there (no part yet, a shard that was killed before kettle reported) is "-".
# Slurm's own StartTime/EndTime (scontrol show job) have whole-second resolution; these
# come from the shards' clocks, so they are comparable on one machine or a synchronised
# cluster.
set -euo pipefail

usage() { sed -n '2,/^set -euo/{/^set -euo/d;s/^# \{0,1\}//;p}' "$0"; }
[[ ${1:-} == -h || ${1:-} == --help ]] && { usage; exit 0; }
(($# == 2 || $# == 3)) || { usage >&2; exit 1; }
parts=$1 aj=$2 mj=${3:-}
[[ -d $parts/logs ]] || { echo "${0##*/}: $parts/logs is not a folder" >&2; exit 1; }

shopt -s nullglob
declare -A part_of=()
for f in "$parts"/part-*.exr; do
    i=${f##*/part-}
    i=${i%.exr}
    [[ $i =~ ^[0-9]+$ ]] && part_of[$((10#$i))]=$f
done

rows=()
for log in "$parts/logs/${aj}"_*.log; do
    task=${log##*/"${aj}"_}
    task=${task%.log}
    [[ $task =~ ^[0-9]+$ ]] || continue
    end=-
    [[ -n ${part_of[$task]:-} ]] && end=$(stat -c %.9Y -- "${part_of[$task]}")
    rows+=("$task $(awk -v end="$end" '
        /^kettle-shard: / && start == "" { start = $NF }
        /^kettle: BVH .*, kernel build .*, render [0-9.]+ s$/ {
            for (k = 2; k < NF; k++) {
                if ($k == "BVH") bvh += $(k + 1)
                else if ($k == "build") kernel += $(k + 1)
                else if ($k == "render") render += $(k + 1)
            }
            n++
        }
        END {
            if (start == "") start = "-"
            if (n) printf "%s %s %.3f %.3f %.3f\n", start, end, render, bvh, kernel
            else printf "%s %s - - -\n", start, end
        }' "$log")")
done
# in task order
if ((${#rows[@]})); then
    printf '%s\n' "${rows[@]}" | sort -n | sed 's/^/shard /'
fi

if [[ -n $mj && -f $parts/logs/merge-$mj.log ]]; then
    awk -v job="$mj" '
        /^kettle-merge: [0-9]+ of [0-9]+ parts on .* at / { start = $NF }
        /^kettle-merge: wrote .* at / { end = $NF }
        END { printf "merge %s %s %s\n", job, start == "" ? "-" : start, end == "" ? "-" : end }
    ' "$parts/logs/merge-$mj.log"
elif [[ -n $mj ]]; then
    echo "merge $mj - -"
fi
