#!/usr/bin/env python3
"""Where each media technique fails: the plume (single scattering) lit by one point light at a
range of distances from the plume's axis, for a range of plume densities; per cell, each
technique's equal-time efficiency 1 / (relMSE x time) relative to the best technique of that cell.
Writes docs/media/failure_map.{png,csv,md}.

    build/media-venv/bin/python bench/media/failure_map.py [--kettle /tmp/build-bench/kettle] [--quick]

Every cell renders a reference (mis, --ref-spp, two halves to check its own noise), then delta,
equiangular and mis at --spp with --seeds seeds, interleaved. The light moves along +x from the
plume's axis at the height of the inside light of cases.py; its intensity grows with the squared
distance (plus one) so every cell is lit about alike.
"""
import argparse
import csv
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import cases  # noqa: E402
import exr  # noqa: E402
from error_vs_time import kettle_render, cpu_model, git_rev  # noqa: E402

TECHS = ("delta", "equiangular", "mis")


def scene(path, dist, scale, width, height):
    sigma_s, sigma_a = cases.SIGMA_S * scale, cases.SIGMA_A * scale
    rel = os.path.relpath(cases.VDB, os.path.dirname(path))
    medium = (f"MakeNamedMedium \"steam\" \"string type\" \"nanovdb\" \"string filename\" \"{rel}\"\n"
              f"    \"rgb sigma_a\" [{sigma_a} {sigma_a} {sigma_a}] \"rgb sigma_s\" [{sigma_s} {sigma_s} {sigma_s}]"
              f" \"float g\" {cases.G}\n")
    x, y, z = cases.LIGHT_INSIDE
    intensity = cases.I_INSIDE * (1.0 + (dist / 0.5) ** 2)
    text = (f"# bench/media failure map: light {dist} from the plume's axis, density x {scale}\n"
            + cases.header(1, width, height, medium, "steam")
            + "MediumInterface \"steam\" \"steam\"\n"
            + f"LightSource \"point\" \"rgb I\" [{intensity} {intensity} {intensity}] \"point3 from\" [{x + dist} {y} {z}]\n")
    with open(path, "w") as f:
        f.write(text)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--kettle", default="/tmp/build-bench/kettle")
    p.add_argument("--distances", default="0,0.3,0.6,1.2,2.4,4.8")
    p.add_argument("--scales", default="0.25,1,4")
    p.add_argument("--width", type=int, default=60)
    p.add_argument("--height", type=int, default=80)
    p.add_argument("--spp", type=int, default=64)
    p.add_argument("--seeds", type=int, default=2)
    p.add_argument("--ref-spp", type=int, default=2048)
    p.add_argument("--work", default="/tmp/bench-media/failure")
    p.add_argument("--out-dir", default=os.path.join(os.path.dirname(os.path.dirname(HERE)), "docs", "media"))
    p.add_argument("--quick", action="store_true", help="2 distances x 2 scales, fewer samples")
    a = p.parse_args()
    if a.quick:
        a.distances, a.scales, a.spp, a.ref_spp = "0,2.4", "0.25,4", 16, 256
    dists = [float(v) for v in a.distances.split(",")]
    scales = [float(v) for v in a.scales.split(",")]
    os.makedirs(a.work, exist_ok=True)
    rows = []
    for scale in scales:
        for dist in dists:
            path = os.path.join(a.work, f"d{dist}-s{scale}.pbrt")
            scene(path, dist, scale, a.width, a.height)
            halves = []
            for h in (1, 2):
                out = os.path.join(a.work, f"ref{h}.exr")
                kettle_render(a, path, "mis", a.ref_spp // 2, 1000 + h, out)
                halves.append(exr.read_rgb(out))
            ref = 0.5 * (halves[0] + halves[1])
            floor = 0.25 * exr.relmse(halves[0], halves[1])
            eff = {}
            for t in TECHS:
                errs, times = [], []
                for s in range(a.seeds):
                    out = os.path.join(a.work, f"{t}.exr")
                    times.append(kettle_render(a, path, t, a.spp, 10 + s, out))
                    errs.append(exr.relmse(exr.read_rgb(out), ref))
                e, tm = float(np.mean(errs)), float(np.mean(times))
                eff[t] = 1.0 / (max(e, 1e-30) * max(tm, 1e-3))
                rows.append({"scale": scale, "distance": dist, "technique": t, "relmse": e, "time_s": tm,
                             "ref_floor": floor})
            best = max(eff.values())
            for r in rows[-3:]:
                r["efficiency_vs_best"] = eff[r["technique"]] / best
            print(f"density x{scale} light {dist}: " + ", ".join(f"{t} {eff[t] / best:.2f}" for t in TECHS), flush=True)

    os.makedirs(a.out_dir, exist_ok=True)
    with open(os.path.join(a.out_dir, "failure_map.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(a.out_dir, "failure_map.md"), "w") as f:
        f.write(f"# Where each technique fails (failure_map.py)\n\n{cpu_model()}, kettle {git_rev()}, "
                f"{a.width}x{a.height}, single scattering, {a.spp} spp x {a.seeds} seeds per technique, reference "
                f"mis {a.ref_spp} spp. Efficiency 1 / (relMSE x time) relative to the cell's best technique "
                f"(1.00 = best).\n\n")
        for t in TECHS:
            f.write(f"## {t}\n\n| density scale \\ light distance | " + " | ".join(str(d) for d in dists) + " |\n")
            f.write("|---" * (len(dists) + 1) + "|\n")
            for scale in scales:
                vals = [r["efficiency_vs_best"] for r in rows if r["technique"] == t and r["scale"] == scale]
                f.write(f"| {scale} | " + " | ".join(f"{v:.2f}" for v in vals) + " |\n")
            f.write("\n")
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(13, 3.6))
    for ax, t in zip(axes, TECHS):
        grid = np.array([[r["efficiency_vs_best"] for r in rows if r["technique"] == t and r["scale"] == s]
                         for s in scales])
        im = ax.imshow(grid, origin="lower", vmin=0, vmax=1, cmap="viridis", aspect="auto")
        ax.set_xticks(range(len(dists)), [str(d) for d in dists])
        ax.set_yticks(range(len(scales)), [str(s) for s in scales])
        ax.set_xlabel("light distance from the plume's axis")
        ax.set_ylabel("density scale")
        ax.set_title(f"{t}: efficiency / best", fontsize=9)
        for i in range(grid.shape[0]):
            for j in range(grid.shape[1]):
                ax.text(j, i, f"{grid[i, j]:.2f}", ha="center", va="center", color="w" if grid[i, j] < 0.6 else "k",
                        fontsize=8)
    fig.colorbar(im, ax=axes, shrink=0.8)
    fig.suptitle(f"kettle media techniques, plume, single scattering, equal-time efficiency vs the cell's best "
                 f"({cpu_model()}, 2 cores)", fontsize=9)
    fig.savefig(os.path.join(a.out_dir, "failure_map.png"), dpi=110, bbox_inches="tight")
    print("wrote", os.path.join(a.out_dir, "failure_map.{png,csv,md}"))


if __name__ == "__main__":
    main()
