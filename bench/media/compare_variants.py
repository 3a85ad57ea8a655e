#!/usr/bin/env python3
"""Quick interleaved comparison of kettle builds and media techniques on a few scenes: per scene,
each variant's mean render time (kettle's own clock), mean relMSE against a given reference (as
`kettle compare`) and C = relMSE x time relative to the scene's best variant (1.00 = best).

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
import re
import statistics
import subprocess


def render(binary, technique, scene, spp, seed, out):
    r = subprocess.run([binary, "render", scene, "--spp", str(spp), "--seed", str(seed), "-q", "-o", out,
                        "--media-sampling", technique], capture_output=True, text=True)
    if r.returncode:
        raise SystemExit(f"{binary} render {scene}: {r.stderr.strip()}")
    return float(re.findall(r"render ([0-9.]+) s", r.stderr)[-1])


def relmse(binary, image, reference):
    r = subprocess.run([binary, "compare", image, reference], capture_output=True, text=True)
    if r.returncode:
        raise SystemExit(f"{binary} compare {image}: {r.stderr.strip()}")
    return float(re.search(r"relMSE ([0-9.eE+-]+)", r.stdout).group(1))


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
                results.setdefault((scene, name), []).append((t, relmse(binary, a.out, ref)))
    for scene, _ in scenes:
        rows = []
        for name, _, _ in variants:
            ts, es = zip(*results[(scene, name)])
            rows.append((name, statistics.mean(ts), statistics.mean(es)))
        best = min(t * e for _, t, e in rows)
        for name, t, e in rows:
            print(f"{scene}  {name:12s} time {t:7.3f} s  relMSE {e:.3e}  C/best {t * e / best:.3f}")


if __name__ == "__main__":
    main()
