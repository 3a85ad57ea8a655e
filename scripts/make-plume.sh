#!/usr/bin/env bash
# Regenerates data/volumes/plume-64.vdb: bakes the steam plume with Blender's Mantaflow smoke solver
# (scripts/plume/bake_plume.py, Debian 12's `blender` 3.4.1) and keeps Blender's OpenVDB cache file
# of one frame as it is (its float grid is already named "density"). Never run by the build or tests.
#
#   scripts/make-plume.sh           # bake and overwrite data/volumes/plume-64.vdb
#   scripts/make-plume.sh --check   # bake into a temp dir and compare with the committed file
#
# The bake is deterministic, but every OpenVDB file carries a random UUID in its header (bytes
# 22-57), so --check compares everything after the first 58 bytes.
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
out="$root/data/volumes/plume-64.vdb"
frame=40   # the plume's cap is near the domain top and it has started to curl (data/volumes/README.md)
command -v blender >/dev/null || { echo "make-plume: blender not found (apt-get install -y blender)" >&2; exit 1; }

work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# Frames 1..frame are simulated; later frames would not change this one.
blender -b --factory-startup --python-exit-code 1 -P "$root/scripts/plume/bake_plume.py" \
  -- "$work/cache" "$frame" >"$work/blender.log" 2>&1 ||
  { tail -20 "$work/blender.log" >&2; echo "make-plume: the bake failed (log above)" >&2; exit 1; }
baked="$work/cache/data/fluid_data_$(printf %04d "$frame").vdb"
[ -f "$baked" ] || { echo "make-plume: $baked was not written" >&2; exit 1; }

if [ "${1:-}" = "--check" ]; then
  header=58
  if cmp -s <(tail -c +$((header + 1)) "$baked") <(tail -c +$((header + 1)) "$out"); then
    echo "make-plume: identical to $out after the $header-byte header"
  else
    echo "make-plume: DIFFERS from $out" >&2; exit 1
  fi
else
  mkdir -p "$(dirname "$out")"
  cp "$baked" "$out"
  echo "make-plume: wrote $out ($(stat -c %s "$out") bytes)"
fi
