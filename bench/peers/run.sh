#!/usr/bin/env bash
# kettle vs Mitsuba 3, equal-time efficiency per scene (bench/peers/README.md).
#   bench/peers/run.sh --quick     # a few minutes: 128x128, references 256 spp, ladder 4,16 x 2
#   bench/peers/run.sh             # the full run: 256x256, references 2048 spp, ladder 4,16,64 x 2 (19 min on 2 shared cores)
# Other options: bench/peers/run.sh --help. Outputs in docs/peers/, renders in build/peers/.
# Environment: MITSUBA_VENV (default build/mitsuba-venv), KETTLE (default build/kettle),
# DRJIT_LIBLLVM_PATH (found by itself on Debian 12 once libllvm19 is installed).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
VENV=${MITSUBA_VENV:-$ROOT/build/mitsuba-venv}
if ! "$VENV/bin/python" -c "import mitsuba, numpy, matplotlib" 2>/dev/null; then
    echo "run.sh: creating the Mitsuba venv in $VENV" >&2
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install mitsuba numpy matplotlib
fi
# Mitsuba's llvm variants need libLLVM >= 16; Debian 12's default is 14, libllvm19 is in bookworm.
if [ -z "${DRJIT_LIBLLVM_PATH:-}" ]; then
    find_llvm() { ls /usr/lib/x86_64-linux-gnu/libLLVM-19.so /usr/lib/llvm-19/lib/libLLVM-19.so \
                     /usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 2>/dev/null | head -1 || true; }
    lib=$(find_llvm)
    if [ -z "$lib" ] && command -v apt-get >/dev/null; then
        if [ "$(id -u)" = 0 ]; then
            apt-get install -y libllvm19 >&2
        else
            echo "run.sh: Mitsuba's llvm variant needs libLLVM 19: sudo apt-get install -y libllvm19" >&2
        fi
        lib=$( (dpkg -L libllvm19 2>/dev/null || true) | grep -E '/libLLVM(-19)?\.so' | head -1 || true)
        [ -n "$lib" ] || lib=$(find_llvm)
    fi
    [ -n "$lib" ] && export DRJIT_LIBLLVM_PATH=$lib
fi
export KETTLE=${KETTLE:-$ROOT/build/kettle}
if [ ! -x "$KETTLE" ]; then
    echo "run.sh: no kettle at $KETTLE: cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && make -C build -j2 kettle (or set KETTLE)" >&2
    exit 1
fi
exec "$VENV/bin/python" "$ROOT/bench/peers/peers.py" "$@"
