"""Diagnostic: how much of the equal-spp relMSE gap is Russian roulette's start depth?

Renders one scene in Mitsuba with its default rr_depth 5 and with rr_depth 2 (kettle's / pbrt-v4's
start: RR from the second bounce), against the Mitsuba reference a previous peers.py run saved.
    build/mitsuba-venv/bin/python bench/peers/rr_depth_check.py --scene cornell --work build/peers/peers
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


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", default="cornell")
    ap.add_argument("--work", default=os.path.join(P.ROOT, "build", "peers", "peers"))
    ap.add_argument("--mesh-dir", default=None)
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    z = np.load(os.path.join(args.work, f"ref-{args.scene}-mitsuba.npz"))
    ref, floor = z["ref"], float(z["floor"])
    H, W = ref.shape[:2]
    mesh_dir = args.mesh_dir or os.path.join(os.path.dirname(args.work), "meshes")
    mi = R.mitsuba()
    sc = P.SCENES[args.scene]
    out = {}
    for rr in (5, 2):
        m = peers.Mitsuba.__new__(peers.Mitsuba)
        d = P.mitsuba_dict(sc, W, H, mesh_dir)
        d["integrator"]["rr_depth"] = rr
        import drjit as dr
        m.mi, m.dr, m.llvm, m.chunk = mi, dr, mi.variant().startswith("llvm"), 64
        m.scene = mi.load_dict(d)
        if m.llvm:
            dr.set_flag(dr.JitFlag.KernelHistory, True)
        m.render(4, 999999, flip=False)
        t, e = [], []
        for r in range(args.repeats):
            img, s, _ = m.render(args.spp, 5000 + r)
            t.append(s)
            e.append(R.relmse(img, ref) - floor)
        out[rr] = (float(np.mean(t)), float(np.mean(e)))
        print(f"{args.scene} Mitsuba rr_depth {rr}: {args.spp} spp {out[rr][0]:.2f} s, relMSE {out[rr][1]:.4g}, "
              f"efficiency {1 / (out[rr][0] * out[rr][1]):.4g}", flush=True)
    (t5, e5), (t2, e2) = out[5], out[2]
    print(f"rr_depth 2 vs 5: time x{t2 / t5:.2f}, relMSE x{e2 / e5:.2f}, efficiency x{(t5 * e5) / (t2 * e2):.2f}")


if __name__ == "__main__":
    main()
