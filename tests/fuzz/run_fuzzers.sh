#!/usr/bin/env bash
# Builds the libFuzzer harnesses for the scene parser and the PLY reader with ASan + UBSan, runs
# each for SECONDS, and fails if any run reports a crash, leak, UB, timeout or out-of-memory.
#
#   tests/fuzz/run_fuzzers.sh SECONDS [scene|ply ...]
#
# Everything it makes goes under build-fuzz/ at the repository root (or $KETTLE_FUZZ_BUILD):
# objects, binaries, the growing corpora (corpus/NAME), crash inputs (artifacts/NAME/) and logs.
# build/ is never touched. See tests/fuzz/README.md.
set -euo pipefail

if [[ $# -lt 1 || ! "$1" =~ ^[0-9]+$ ]]; then
    echo "usage: $0 SECONDS [scene|ply ...]" >&2
    exit 2
fi
SECS=$1
shift
HARNESSES=("$@")
[[ ${#HARNESSES[@]} -eq 0 ]] && HARNESSES=(scene ply)

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
FUZZ=$ROOT/tests/fuzz
OUT=${KETTLE_FUZZ_BUILD:-$ROOT/build-fuzz}
CXX=${CXX_FUZZ:-clang++}

# --- Toolchain: Debian's clang with its libFuzzer runtime ---------------------------------------
have_fuzzer_runtime() {
    command -v "$CXX" >/dev/null 2>&1 || return 1
    echo 'extern "C" int LLVMFuzzerTestOneInput(const unsigned char*, unsigned long) { return 0; }' |
        "$CXX" -x c++ -fsanitize=fuzzer - -o /dev/null >/dev/null 2>&1
}
if ! have_fuzzer_runtime; then
    echo "== installing clang and its libFuzzer runtime (apt)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq clang libclang-rt-dev >/dev/null
    have_fuzzer_runtime || { echo "error: $CXX cannot link -fsanitize=fuzzer" >&2; exit 2; }
fi

# --- Build -----------------------------------------------------------------------------------------
mkdir -p "$OUT/obj"
SAN=(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
CXXFLAGS=(-std=c++17 -O1 -g "${SAN[@]}" -I"$ROOT/src/host" -I"$ROOT/src/cl"
          -DKETTLE_FUZZ_SCENE_DIR="\"$ROOT/tests/data/scenes\"")
# OpenVDB (media density grids, src/host/media/) with what its headers need at link time.
LIBS=(-lOpenImageIO -lOpenImageIO_Util -lopenvdb -ltbb -lImath-3_1)

echo "== building in $OUT"
# The sources compile in parallel, one per core (waiting on the oldest, so a failure stops us).
objs=()
pids=()
for src in "$ROOT"/src/host/scene/*.cpp "$ROOT"/src/host/media/*.cpp; do
    obj=$OUT/obj/$(basename "${src%.cpp}").o
    objs+=("$obj")
    "$CXX" "${CXXFLAGS[@]}" -fsanitize=fuzzer-no-link -c "$src" -o "$obj" &
    pids+=($!)
    if (( ${#pids[@]} >= $(nproc) )); then
        wait "${pids[0]}"
        pids=("${pids[@]:1}")
    fi
done
for p in "${pids[@]}"; do wait "$p"; done
for h in "${HARNESSES[@]}"; do
    [[ -f "$FUZZ/${h}_fuzzer.cpp" ]] || { echo "error: no harness $FUZZ/${h}_fuzzer.cpp" >&2; exit 2; }
    "$CXX" "${CXXFLAGS[@]}" -fsanitize=fuzzer "$FUZZ/${h}_fuzzer.cpp" "${objs[@]}" "${LIBS[@]}" -o "$OUT/${h}_fuzzer"
done

# --- Seeds -----------------------------------------------------------------------------------------
rm -rf "$OUT/seeds"
mkdir -p "$OUT/seeds/scene" "$OUT/seeds/ply"
i=0
while IFS= read -r -d '' f; do
    cp "$f" "$OUT/seeds/scene/$((i++))_$(basename "$f")"
done < <(find "$ROOT/scenes" "$ROOT/tests/data/scenes" "$FUZZ/seeds/scene" -name '*.pbrt' -print0)
cp "$ROOT"/tests/data/ply/*.ply "$FUZZ"/seeds/ply/*.ply "$OUT/seeds/ply/"

# --- Run -------------------------------------------------------------------------------------------
status=0
summary=()
for h in "${HARNESSES[@]}"; do
    corpus=$OUT/corpus/$h
    artifacts=$OUT/artifacts/$h
    log=$OUT/$h.log
    mkdir -p "$corpus" "$artifacts" "$OUT/seeds/$h"
    echo "== fuzzing $h for ${SECS}s (log: $log)"
    rc=0
    # The first directory receives new inputs; the seeds are only read.
    ASAN_OPTIONS=detect_leaks=1:abort_on_error=0 UBSAN_OPTIONS=print_stacktrace=1 \
        "$OUT/${h}_fuzzer" -max_total_time="$SECS" -print_final_stats=1 -timeout=10 -rss_limit_mb=4096 \
        -dict="$FUZZ/$h.dict" -artifact_prefix="$artifacts/" "$corpus" "$OUT/seeds/$h" >"$log" 2>&1 || rc=$?
    execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1 || true)
    reports=$(grep -c -E 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|==[0-9]+== ?ERROR|ALARM:|out-of-memory' "$log" || true)
    if [[ $rc -ne 0 || $reports -ne 0 ]]; then
        status=1
        summary+=("$h: ${execs:-?} executions, FAILED (exit $rc, $reports reports; inputs in $artifacts/)")
        grep -E -A12 'ERROR:|runtime error:|ALARM:|out-of-memory' "$log" | head -40 || true
    else
        summary+=("$h: ${execs:-?} executions, no crash, leak or UB report")
    fi
done

echo "== results"
printf '%s\n' "${summary[@]}"
exit $status
