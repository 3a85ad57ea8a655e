#!/usr/bin/env bash
# Regenerates the glint normal maps in data/normalmaps/ with `kettle make-normalmap` (deterministic:
# the same kettle source gives the same texels). The 1024 maps are committed; the 2048 ones (about
# 15 MB each) are not (data/normalmaps/.gitignore) and are made here on demand.
#
#   scripts/make-normalmaps.sh                  # brushed and scratched, 1024 and 2048, seed 1
#   scripts/make-normalmaps.sh 1024             # only the committed size
#   KETTLE=/tmp/build/kettle scripts/make-normalmaps.sh 2048   # another build's binary
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
kettle="${KETTLE:-$root/build/kettle}"
[ -x "$kettle" ] || { echo "make-normalmaps: $kettle not found (build first: scripts/setup.sh)" >&2; exit 1; }
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(1024 2048)
seed=1
for size in "${sizes[@]}"; do
  for kind in brushed scratched; do
    "$kettle" make-normalmap "$kind" --size "$size" --seed "$seed" --outfile "$root/data/normalmaps/$kind-$size.png"
  done
done
