#!/usr/bin/env python3
"""docs/media/steam-mis-vs-delta.png: scenes/steam.pbrt with --media-sampling mis and delta at equal
render time (kettle's own clock), side by side, labelled.

    build/media-venv/bin/python bench/media/readme_image.py [--mis-spp 64] [--kettle /tmp/build-bench/kettle]

Calibration first (both techniques at --probe-spp, interleaved, twice): delta's spp is the mis
spp times mis's cost per sample over delta's; then the two final renders, back to back, and delta
re-rendered (at most twice) with its spp scaled by the measured times until they agree within 10%.
"""
import argparse
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))


def render(kettle, scene, tech, spp, seed, out):
    env = dict(os.environ)
    env.pop("KETTLE_CL_DIR", None)
    r = subprocess.run([kettle, "render", scene, "--spp", str(spp), "--seed", str(seed), "-q", "-o", out,
                        "--media-sampling", tech, "--tonemap", "aces"], capture_output=True, text=True, env=env)
    if r.returncode:
        sys.exit(r.stderr)
    return float(re.findall(r"render ([0-9.]+) s", r.stderr)[-1])


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--kettle", default="/tmp/build-bench/kettle")
    p.add_argument("--scene", default=os.path.join(ROOT, "scenes", "steam.pbrt"))
    p.add_argument("--mis-spp", type=int, default=64)
    p.add_argument("--probe-spp", type=int, default=16)
    p.add_argument("--work", default="/tmp/bench-media/readme")
    p.add_argument("--out", default=os.path.join(ROOT, "docs", "media", "steam-mis-vs-delta.png"))
    a = p.parse_args()
    os.makedirs(a.work, exist_ok=True)
    probe = {"mis": [], "delta": []}
    for rep in range(2):
        for tech in ("mis", "delta") if rep == 0 else ("delta", "mis"):
            probe[tech].append(render(a.kettle, a.scene, tech, a.probe_spp, 90 + rep, os.path.join(a.work, "probe.png")))
    per = {k: sum(v) / len(v) / a.probe_spp for k, v in probe.items()}
    delta_spp = max(1, round(a.mis_spp * per["mis"] / per["delta"]))
    t_mis = render(a.kettle, a.scene, "mis", a.mis_spp, 7, os.path.join(a.work, "mis.png"))
    t_delta = render(a.kettle, a.scene, "delta", delta_spp, 7, os.path.join(a.work, "delta.png"))
    for _ in range(2):   # the machine is noisy: correct delta's spp by the measured times
        if abs(t_delta / t_mis - 1) <= 0.1:
            break
        delta_spp = max(1, round(delta_spp * t_mis / t_delta))
        t_delta = render(a.kettle, a.scene, "delta", delta_spp, 7, os.path.join(a.work, "delta.png"))
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.image as mpimg
    import matplotlib.pyplot as plt
    im_m, im_d = mpimg.imread(os.path.join(a.work, "mis.png")), mpimg.imread(os.path.join(a.work, "delta.png"))
    h, w = im_m.shape[:2]
    dpi = 100
    fig = plt.figure(figsize=(2 * w / dpi, (h + 34) / dpi), dpi=dpi)
    for i, (im, lab) in enumerate(((im_m, f"mis (equi-angular + delta + phase)\n{a.mis_spp} spp, {t_mis:.1f} s"),
                                   (im_d, f"delta tracking only (pbrt-v4, Mitsuba 3)\n{delta_spp} spp, {t_delta:.1f} s"))):
        ax = fig.add_axes([i * 0.5, 0, 0.5, h / (h + 34)])
        ax.imshow(im, interpolation="nearest")
        ax.axis("off")
        fig.text(i * 0.5 + 0.25, 1 - 17 / (h + 34), lab, ha="center", va="center", fontsize=7)
    fig.savefig(a.out, dpi=dpi)
    print(f"{a.out}: mis {a.mis_spp} spp {t_mis:.2f} s, delta {delta_spp} spp {t_delta:.2f} s "
          f"(probe s/spp: mis {per['mis']:.4f}, delta {per['delta']:.4f})")


if __name__ == "__main__":
    main()
