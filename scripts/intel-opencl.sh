#!/usr/bin/env bash
# Opt-in second OpenCL implementation: Intel's CPU runtime (proprietary, from PyPI) in a venv
# inside build/, never installed system-wide. kettle never needs it; CI uses it to check that the
# kernels are correct on an implementation that vectorises across work items.
#
#   scripts/intel-opencl.sh install          # once: build/intel-opencl/ (about 850 MB)
#   scripts/intel-opencl.sh run CMD ARGS...  # CMD sees Intel's runtime beside PoCL
#   e.g. scripts/intel-opencl.sh run build/kettle render scenes/spheres.pbrt --device intel
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
dir="$root/build/intel-opencl"
venv="$dir/venv"

case "${1:-}" in
  install)
    if [ ! -f "$venv/lib/libintelocl.so" ]; then
      command -v python3 >/dev/null || { echo "intel-opencl: python3 is needed" >&2; exit 1; }
      python3 -m venv "$venv" 2>/dev/null || {
        echo "intel-opencl: python3 -m venv failed (Debian: apt-get install python3-venv)" >&2; exit 1; }
      # Pinned: the versions kettle was tested with, and whose vectoriser fault
      # kernels/repro_intel_vectorizer.cl reproduces.
      "$venv/bin/pip" install --quiet --disable-pip-version-check intel-opencl-rt==2026.2.0 intel-cmplr-lib-rt==2026.2.1
    fi
    mkdir -p "$dir/vendors"
    echo "$venv/lib/libintelocl.so" > "$dir/vendors/intel.icd"
    # PoCL stays visible too, so `kettle devices` lists both.
    for f in /etc/OpenCL/vendors/*.icd; do [ -e "$f" ] && cp "$f" "$dir/vendors/"; done
    echo "intel-opencl: installed in $dir"
    ;;
  run)
    shift
    [ -f "$dir/vendors/intel.icd" ] || { echo "intel-opencl: run '$0 install' first" >&2; exit 1; }
    # The runtime's own libraries (TBB, SVML, its ICD loader) live beside it in the venv.
    export LD_LIBRARY_PATH="$venv/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
    export OCL_ICD_VENDORS="$dir/vendors"
    exec "$@"
    ;;
  *)
    sed -n '2,9p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
    ;;
esac
