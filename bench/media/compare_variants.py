#!/usr/bin/env python3
"""Quick interleaved comparison of kettle builds and media techniques on a few scenes: per scene,
each variant's mean render time (kettle's own clock), its relMSE against a given reference (as
`kettle compare`) by the mean and the median over the rounds and without each render's worst 1%
of pixels (mean), and C = relMSE x time relative to the scene's best variant (1.00 =
best), by the mean and by the median. With a point light inside a scattering medium a collision
estimator's variance is infinite and one round can hold most of the mean: read the median too.

    python3 bench/media/compare_variants.py \\
        --variant delta=build/kettle:delta --variant mis=build/kettle:mis --variant new=/tmp/k2:mis \\
        --scene bench/media/scenes/plume-far.pbrt=/tmp/ref-plume-far.exr --spp 64 --rounds 4

How a rule change in integrator/media.cl was judged before a full error_vs_time.py run: one
build per variant (copy build/kettle aside before rebuilding), the same seeds for every variant
(identical estimators give identical relMSE), the order reversed every other round. Each variant
first renders once at 1 spp, so PoCL's lazy kernel compile (counted in the first render's time)
is out of the figures. Timings on a 2-core VM scatter by 10-20% between runs: repeat before
believing a difference of that size.
"""
import argparse
import os
import re
import statistics
import subprocess
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import exr  # noqa: E402


def render(binary, technique, scene, spp, seed, out):
    r = subprocess.run([binary, "render", scene, "--spp", str(spp), "--seed", str(seed), "-q", "-o", out,
                        "--media-sampling", technique], capture_output=True, text=True)
    if r.returncode:
        raise SystemExit(f"{binary} render {scene}: {r.stderr.strip()}")
    return float(re.findall(r"render ([0-9.]+) s", r.stderr)[-1])


def relmse(image, reference):
    """(relMSE, relMSE without the render's worst 1% of pixels: how much its fireflies hold)."""
    x, ref = exr.read_rgb(image), exr.read_rgb(reference)
    per_pixel = np.sort(((x - ref) ** 2 / (ref ** 2 + 0.01)).mean(axis=2).ravel())
    return float(per_pixel.mean()), float(per_pixel[: int(0.99 * per_pixel.size)].mean())


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--variant", action="append", required=True, help="NAME=KETTLE_BINARY:TECHNIQUE")
    p.add_argument("--scene", action="append", required=True, help="SCENE.pbrt=REFERENCE.exr")
    p.add_argument("--spp", type=int, default=64)
    p.add_argument("--rounds", type=int, default=3)
    p.add_argument("--out", default="/tmp/compare_variants.exr")
    a = p.parse_args()
    variants = []
    for v in a.variant:
        name, rest = v.split("=", 1)
        binary, technique = rest.rsplit(":", 1)
        variants.append((name, binary, technique))
    scenes = [tuple(s.split("=", 1)) for s in a.scene]
    for _, binary, technique in variants:  # warm PoCL's kernel cache
        render(binary, technique, scenes[0][0], 1, 999, a.out)
    results = {}
    for r in range(a.rounds):
        order = variants if r % 2 == 0 else variants[::-1]
        for scene, ref in scenes:
            for name, binary, technique in order:
                t = render(binary, technique, scene, a.spp, 100 + r, a.out)
                results.setdefault((scene, name), []).append((t, *relmse(a.out, ref)))
    for scene, _ in scenes:
        rows = []
        for name, _, _ in variants:
            ts, es, bulk = zip(*results[(scene, name)])
            rows.append((name, statistics.mean(ts), statistics.mean(es), statistics.median(es), statistics.mean(bulk)))
        best = min(t * e for _, t, e, _, _ in rows)
        best_median = min(t * m for _, t, _, m, _ in rows)
        for name, t, e, m, b in rows:
            print(f"{scene}  {name:12s} time {t:7.3f} s  relMSE mean {e:.3e} median {m:.3e} without worst 1% {b:.3e}"
                  f"  C/best {t * e / best:.3f} (median {t * m / best_median:.3f})")


if __name__ == "__main__":
    main()
