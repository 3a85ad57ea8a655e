#!/usr/bin/env bash
# Runs kettle's kernels under Oclgrind (an OpenCL device simulator that checks every memory access)
# and fails on anything it reports: out-of-bounds reads and writes, data races, OpenCL API errors,
# its own fatal errors, or a failing or crashing program. See tests/oclgrind/README.md.
#
#   tests/oclgrind/run_oclgrind.sh BUILD_DIR [CASE ...]
#
# CASE: layout trace lights bsdf probes render media (kettle_oclgrind_cases, small launches of every
# test and probe kernel; media: kernels/test_media.cl and tiny renders of tiny_fog.pbrt and
# tiny_grid.pbrt in every --media-sampling mode), cli (`kettle render` of tiny.pbrt), control
# (the negative control: a copy of src/cl with an out-of-bounds read in kernels/trace.cl, which
# must be reported), and,
# not by default, gtests (the three device gtests small enough for Oclgrind; they need
# tests/device_fixture.h to leak its context, see the README). Default: all but gtests.
# Exit 0: clean; 1: something was reported or failed; 2: usage or missing binaries; 77: skipped
# (oclgrind not installed, or a sanitizer build; CTest SKIP_RETURN_CODE).
#
# Environment: KETTLE_OCLGRIND_OPTIONS adds Oclgrind options (e.g. "--uninitialized", which
# Oclgrind 21.10 crashes on with most of these kernels; see the README); KETTLE_OCLGRIND_TIMEOUT
# bounds each run in seconds (default 300); KETTLE_OCLGRIND_KEEP=1 keeps the logs directory.
set -uo pipefail

if [[ $# -lt 1 || ! -d "$1" ]]; then
    echo "usage: $0 BUILD_DIR [layout|trace|lights|bsdf|probes|render|media|cli|control|gtests ...]" >&2
    exit 2
fi
BUILD=$(cd "$1" && pwd)
shift
CASES=("$@")
[[ ${#CASES[@]} -eq 0 ]] && CASES=(layout trace lights bsdf probes render media cli control)

if ! command -v oclgrind >/dev/null 2>&1; then
    echo "SKIP: oclgrind is not installed (Debian: apt-get install oclgrind); nothing was checked"
    exit 77
fi

HERE=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
ROOT=$(cd "$HERE/../.." && pwd)
SCENE=$HERE/tiny.pbrt
CASES_BIN=$BUILD/kettle_oclgrind_cases
KETTLE_BIN=$BUILD/kettle
TIMEOUT=${KETTLE_OCLGRIND_TIMEOUT:-300}
# The gtests small enough for Oclgrind as they are (the others launch 10^5-10^6 work items).
GTESTS=Layout.ProbeMatchesHost:Render.RayDifferentialsGiveThePixelFootprint:Render.SecondaryFootprintFollowsRayCone
for b in "$CASES_BIN" "$KETTLE_BIN"; do
    [[ -x "$b" ]] || { echo "error: $b not found: build the project first (cmake --build $BUILD)" >&2; exit 2; }
done
# Oclgrind runs the program with its runtime in LD_PRELOAD, ahead of AddressSanitizer's, which
# refuses to start that way: a KETTLE_SANITIZE build cannot be checked.
if ldd "$CASES_BIN" 2>/dev/null | grep -q libasan; then
    echo "SKIP: $BUILD is a sanitizer build (KETTLE_SANITIZE): ASan cannot run under Oclgrind's LD_PRELOAD"
    exit 77
fi

# -cl-opt-disable: Oclgrind 21.10 cannot run the optimised render and probe kernels (LLVM 14's
# inliner emits llvm.experimental.noalias.scope.decl, "Undefined external function"); unoptimised
# code also keeps every load and store the source has, so none is optimised away unchecked.
# shellcheck disable=SC2206
OPTIONS=(--check-api --data-races --build-options -cl-opt-disable ${KETTLE_OCLGRIND_OPTIONS:-})

WORK=$(mktemp -d "${TMPDIR:-/tmp}/kettle-oclgrind.XXXXXX")
if [[ "${KETTLE_OCLGRIND_KEEP:-0}" == 1 ]]; then
    echo "logs kept in $WORK"
else
    trap 'rm -rf "$WORK"' EXIT
fi

# Oclgrind writes kernel reports (invalid accesses, races, uninitialized values, ...) to --log,
# and API errors ("Oclgrind - OpenCL runtime error detected", with --check-api) and its fatal
# errors ("OCLGRIND FATAL ERROR") to stderr; its exit code is always the program's own.
api_reports() {  # FILE: prints every API error block Oclgrind wrote to it
    awk '/^Oclgrind - OpenCL runtime error detected/ { inblock = 1; print; next }
         inblock && /^\t/ { print; next }
         { inblock = 0 }' "$1"
}

# run NAME [VAR=VALUE ...] -- PROGRAM ARGS...: runs PROGRAM under Oclgrind; leaves its combined
# output in $WORK/NAME.out and Oclgrind's log in $WORK/NAME.log, sets REPORT to what was found
# (empty when clean) and returns 1 when anything was.
run() {
    local name=$1
    shift
    local envs=()
    while [[ $1 != -- ]]; do envs+=("$1"); shift; done
    shift
    local out=$WORK/$name.out log=$WORK/$name.log rc=0
    : >"$log"
    env "${envs[@]}" timeout -k 10 "$TIMEOUT" oclgrind "${OPTIONS[@]}" --log "$log" "$@" >"$out" 2>&1 || rc=$?
    REPORT=""
    if [[ -s "$log" ]]; then
        # Each report starts with an unindented line ("Invalid read of size 4 at ...").
        local n
        n=$(grep -c -E '^[^[:space:]]' "$log")
        REPORT+="Oclgrind reported $n problem(s) (its log, first 6000 bytes):"$'\n'"$(head -c 6000 "$log")"$'\n'
    fi
    local api
    api=$(api_reports "$out")
    if [[ -n "$api" ]]; then
        REPORT+="Oclgrind reported OpenCL API errors:"$'\n'"$(printf '%s\n' "$api" | head -c 4000)"$'\n'
    fi
    if grep -q -E 'OCLGRIND FATAL ERROR|Invalid (read|write)|data race|Uninitialized value' "$out"; then
        REPORT+="Oclgrind reported (stderr):"$'\n'"$(grep -A8 -E 'OCLGRIND FATAL ERROR|Invalid (read|write)|data race|Uninitialized value' "$out" | head -60)"$'\n'
    fi
    if [[ $rc -ne 0 ]]; then
        local why="exit code $rc"
        [[ $rc -eq 124 || $rc -eq 137 ]] && why="timed out after ${TIMEOUT}s"
        [[ $rc -gt 128 && $rc -ne 137 ]] && why="killed by signal $((rc - 128))"
        REPORT+="the program failed ($why); its output ends:"$'\n'"$(tail -n 25 "$out")"$'\n'
    elif ! grep -q 'Oclgrind Simulator' "$out"; then
        # It must have run on Oclgrind's device, not on another platform's.
        REPORT+="the program did not report running on the Oclgrind device; its output ends:"$'\n'"$(tail -n 10 "$out")"$'\n'
    fi
    [[ -z "$REPORT" ]]
}

status=0
summary=()
for c in "${CASES[@]}"; do
    start=$SECONDS
    case $c in
        layout|trace|lights|bsdf|probes|render|media)
            run "$c" -- "$CASES_BIN" "$SCENE" "$c"
            ok=$?
            ;;
        gtests)
            [[ -x "$BUILD/kettle_tests" ]] || { echo "error: $BUILD/kettle_tests not found" >&2; exit 2; }
            run gtests -- "$BUILD/kettle_tests" --gtest_filter="$GTESTS"
            ok=$?
            ;;
        cli)
            run cli -- "$KETTLE_BIN" render "$SCENE" --spp 2 --outfile "$WORK/tiny.exr"
            ok=$?
            ;;
        control)
            # The guard must see a real error: one element past the end of the ray buffer.
            rm -rf "$WORK/cl"
            cp -r "$ROOT/src/cl" "$WORK/cl"
            sed -i '0,/RayRecord r = rays\[i\];/s//RayRecord r = rays[i + 1];  \/\/ negative control/' "$WORK/cl/kernels/trace.cl"
            if ! grep -q 'rays\[i + 1\];  // negative control' "$WORK/cl/kernels/trace.cl"; then
                REPORT="could not insert the fault: 'RayRecord r = rays[i];' is no longer in src/cl/kernels/trace.cl (update the control)"
                ok=1
            elif run control KETTLE_CL_DIR="$WORK/cl" -- "$CASES_BIN" "$SCENE" trace; then
                REPORT="the out-of-bounds read went unreported: the guard is blind"
                ok=1
            elif ! grep -q -E '^Invalid read of size [0-9]+ at global memory address' "$WORK/control.log" ||
                 ! grep -q -E 'Kernel: +trace_closest' "$WORK/control.log"; then
                REPORT="the fault was not reported as an invalid read in trace_closest; what was found:"$'\n'"$REPORT"
                ok=1
            else
                REPORT=""
                ok=0
            fi
            ;;
        *)
            echo "error: unknown case $c" >&2
            exit 2
            ;;
    esac
    secs=$((SECONDS - start))
    if [[ $ok -eq 0 ]]; then
        summary+=("ok      $c (${secs}s)")
        [[ $c == control ]] && summary[-1]+=" - the inserted out-of-bounds read was reported"
    else
        status=1
        summary+=("FAILED  $c (${secs}s)")
        echo "=== $c: FAILED"
        printf '%s\n' "$REPORT"
    fi
done

echo "=== oclgrind $(oclgrind --version 2>/dev/null | grep -o 'Oclgrind [0-9.]*' | head -1), options: ${OPTIONS[*]}"
printf '%s\n' "${summary[@]}"
exit $status
