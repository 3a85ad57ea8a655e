"""Diagnostic: is a small kettle-vs-Mitsuba brightness difference on GGX metals the masking term?

kettle's GGX uses height-correlated Smith masking-shadowing (pbrt-v4), Mitsuba's roughconductor the
separable G1(wi) G1(wo), which is never larger. A lone conductor sphere under a constant sky
(no floor, maxdepth 8) at alpha 0.05, 0.5 and a diffuse control: the image-mean difference in
standard errors and in percent, kettle / Mitsuba - 1.
    build/mitsuba-venv/bin/python bench/peers/smith_check.py [--spp 1024] [--size 128]
"""
import argparse
import os
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import peer_scenes as P   # noqa: E402
import renderers as R     # noqa: E402
import peers              # noqa: E402


def scene(tag, mat):
    return {"name": f"smith-{tag}", "title": f"lone sphere, {tag}", "eye": (0, -4, 0), "look": (0, 0, 0),
            "up": (0, 0, 1), "fov": 32.0, "maxdepth": 8, "lights": [{"type": "constant", "L": (1.0, 1.0, 1.0)}],
            "objects": [("ball", lambda: P.sphere((0, 0, 0), 1.0), mat)]}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--spp", type=int, default=1024)
    ap.add_argument("--size", type=int, default=128)
    ap.add_argument("--work", default=os.path.join(P.ROOT, "build", "peers", "smith"))
    ap.add_argument("--kettle", default=os.environ.get("KETTLE", os.path.join(P.ROOT, "build", "kettle")))
    args = ap.parse_args()
    R.KETTLE = os.path.abspath(args.kettle)
    os.makedirs(args.work, exist_ok=True)
    mesh_dir = os.path.join(args.work, "meshes")
    n = args.size
    for tag, mat in (("diffuse", P.diffuse((0.8, 0.8, 0.8))), ("Cu-0.05", P.conductor("Cu", 0.05)),
                     ("Cu-0.5", P.conductor("Cu", 0.5))):
        sc = scene(tag, mat)
        f = P.write_kettle_scene(sc, n, n, os.path.join(args.work, sc["name"] + ".pbrt"), mesh_dir)
        ka, _, _ = R.kettle_render(f, args.spp // 2, 1, os.path.join(args.work, "k.exr"))
        kb, _, _ = R.kettle_render(f, args.spp // 2, 2, os.path.join(args.work, "k.exr"))
        m = peers.Mitsuba(sc, n, n, mesh_dir, 64)
        ma, _, _ = m.render(args.spp // 2, 1)
        mb, _, _ = m.render(args.spp // 2, 2)
        mask = np.ones((n, n), bool)
        K, M = 0.5 * (ka + kb), 0.5 * (ma + mb)
        vk = (ka.astype(np.float64) - kb) ** 2 / 4
        vm = (ma.astype(np.float64) - mb) ** 2 / 4
        mk, mm = K.sum(axis=(0, 1), dtype=np.float64), M.sum(axis=(0, 1), dtype=np.float64)
        se = np.sqrt(vk.sum(axis=(0, 1)) + vm.sum(axis=(0, 1)))
        # the sphere's rim (outer 10% of its radius on screen), where the Smith forms differ most
        yy, xx = np.mgrid[0:n, 0:n]
        r = np.hypot(xx + 0.5 - n / 2, yy + 0.5 - n / 2) / (n / 2)
        rs = 1.0 / np.tan(np.radians(16.0)) / np.sqrt(16 - 1)   # sphere radius on screen / half-width
        rim = (r > 0.9 * rs) & (r < rs)
        rk, rm = K[rim].sum(dtype=np.float64), M[rim].sum(dtype=np.float64)
        rse = np.sqrt(vk[rim].sum() + vm[rim].sum())
        print(f"{tag:8s}: image mean kettle/Mitsuba - 1 = "
              + ", ".join(f"{(a / b - 1) * 100:+.3f}% ({(a - b) / s:+.1f} se)" for a, b, s in zip(mk, mm, se))
              + f"; rim {(rk / rm - 1) * 100:+.3f}% ({(rk - rm) / rse:+.1f} se)", flush=True)
        del mask


if __name__ == "__main__":
    main()
