#!/usr/bin/env python3
"""Sanity checks behind the glint benchmark: do the methods render the same content?

    build/mitsuba-venv/bin/python bench/glints-peer/sanity_checks.py [--width 160 --height 90]
        [--spp-brute 4096 --spp-glint 1024 --spp-mitsuba 16384] [--cases ...] [--nice 10]

Every image is rendered twice (seeds 1 and 2) so that noise can be told from a real difference:
for two methods X and Y with means Xm, Ym,

    excess = relMSE(Xm, Ym) / ((relMSE(XA, XB) + relMSE(YA, YB)) / 4)

is about 1 when they differ only by noise and grows with any real (bias) difference. Also on 4x4
pixel block means (noise shrinks, structure stays), and over the object's interior and silhouette
pixels separately (per-pixel camera-ray coverage computed here).

Checks:
 1. kettle brute force vs Mitsuba 3 brute force (GGX), per case: must agree within noise. Power
    check: Mitsuba with one convention deliberately wrong (image not mirrored, normal map v not
    flipped, its y negated, env map turned 180 degrees, alpha = sqrt(roughness)) must come out
    clearly worse, or the check could not have seen that mistake.
 2. kettle glints vs the brute forces. kettle's brute force uses GGX, the glint model a Gaussian
    intrinsic lobe (sigma_r), so Mitsuba is also run with a Beckmann lobe of alpha = sqrt(2) sigma_r
    (the same Gaussian in slopes): the glint model's like-for-like brute force.
    - flat normal map (point-light cases): the bare lobes of the three;
    - corrugated maps (plane-point): slope 0.1 cos(2 pi U / P), P = 64 and 4 texels: the glint's
      Gaussian-element normal field against the brute force's bilinear one per feature size;
    - orientation test: Mitsuba Beckmann with the map's rows / columns flipped or its x / y
      negated; the glint must resemble the unmodified map most (a flipped tangent axis in the
      glint code would favour a modified one).
 3. Highlight centroid, principal-axis angle and elongation of every method's image.
 4. Plumbing: the sphere PLY against kettle's own `Shape "sphere"` (same image), this script's
    relMSE against `kettle compare`.
Writes docs/glints-peer/sanity.md, .json and sanity-CASE.png (top: kettle brute, Mitsuba GGX,
kettle glint, Mitsuba Beckmann; bottom: |Mitsuba - brute|, |glint - brute|, |glint - Mitsuba|,
|glint - Mitsuba Beckmann|, x4); images in build/glints-peer/sanity/.
"""
import argparse
import json
import math
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

import cases  # noqa: E402
import meshes  # noqa: E402
import renderers  # noqa: E402

SEEDS = (1, 2)


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--width", type=int, default=160)
    p.add_argument("--height", type=int, default=90)
    p.add_argument("--cases", default=",".join(cases.CASES))
    p.add_argument("--spp-brute", type=int, default=4096)
    p.add_argument("--spp-glint", type=int, default=1024)
    p.add_argument("--spp-mitsuba", type=int, default=16384)
    p.add_argument("--spp-variants", type=int, help="spp of the convention/orientation variants (default: a quarter)")
    p.add_argument("--skip-variants", action="store_true")
    p.add_argument("--work", default=os.path.join(cases.ROOT, "build", "glints-peer", "sanity"))
    p.add_argument("--docs", default=os.path.join(cases.ROOT, "docs", "glints-peer"))
    p.add_argument("--name", default="sanity")
    p.add_argument("--nice", type=int, default=0)
    a = p.parse_args(argv)
    a.cases = [c for c in a.cases.split(",") if c]
    a.work = os.path.abspath(a.work) if a.work else a.work
    a.docs = os.path.abspath(a.docs)
    return a


# --- geometry: which pixels see the object --------------------------------------------------------

def camera_rays(width, height, sub=4):
    """pbrt's perspective camera of the cases (LookAt is left-handed: image right = up x dir),
    sub x sub stratified ray directions per pixel, shape (H, W, sub*sub, 3)."""
    eye, look, up = (np.array(v, float) for v in (cases.EYE, cases.LOOK, cases.UP))
    d = look - eye
    d /= np.linalg.norm(d)
    right = np.cross(up, d)
    right /= np.linalg.norm(right)
    upv = np.cross(d, right)
    t = math.tan(math.radians(cases.FOV) / 2)
    aspect = width / height
    sx, sy = (t * aspect, t) if width >= height else (t, t / aspect)
    o = (np.arange(sub) + 0.5) / sub
    px = (np.arange(width)[None, :, None, None] + o[None, None, None, :])
    py = (np.arange(height)[:, None, None, None] + o[None, None, :, None])
    px = np.broadcast_to(px, (height, width, sub, sub))
    py = np.broadcast_to(py, (height, width, sub, sub))
    x = (2 * px / width - 1) * sx
    y = (1 - 2 * py / height) * sy
    dirs = d + x[..., None] * right + y[..., None] * upv
    dirs /= np.linalg.norm(dirs, axis=-1, keepdims=True)
    return eye, dirs.reshape(height, width, sub * sub, 3)


def coverage(case, width, height):
    """Share of each pixel's area that sees the case's object."""
    o, obj, _ = cases.split_case(case)
    eye, dirs = camera_rays(width, height)
    if obj == "plane":
        t = -eye[2] / dirs[..., 2]
        p = eye + t[..., None] * dirs
        hit = (t > 0) & (np.abs(p[..., 0]) <= 1.2) & (np.abs(p[..., 1]) <= 1.2)
    else:
        c = np.array(o["translate"])
        r = o["scale"]
        oc = eye - c
        b = np.einsum("hwsk,k->hws", dirs, oc)
        disc = b * b - (oc @ oc - r * r)
        hit = disc > 0
    return hit.mean(axis=-1)


# --- metrics ---------------------------------------------------------------------------------------

def block(a, k=4):
    h, w = a.shape[0] // k * k, a.shape[1] // k * k
    return a[:h, :w].reshape(h // k, k, w // k, k, -1).mean(axis=(1, 3))


def rel_terms(x, ref):
    x = x.astype(np.float64)
    ref = ref.astype(np.float64)
    return (x - ref) ** 2 / (ref ** 2 + 0.01)


def compare(XA, XB, YA, YB, mask=None):
    """relMSE of the means (Y's mean as reference), the noise-only expectation and their ratio."""
    Xm, Ym = 0.5 * (XA + XB), 0.5 * (YA + YB)

    def m(a, b):
        t = rel_terms(a, b)
        if mask is not None:
            t = t[mask]
        return float(np.mean(t)) if t.size else float("nan")
    d = m(Xm, Ym)
    noise = (m(XA, XB) + m(YA, YB)) / 4.0
    return {"relmse": d, "noise": noise, "excess": d / noise if noise > 0 else float("inf")}


def lum(a):
    return a[..., 0] * 0.2126 + a[..., 1] * 0.7152 + a[..., 2] * 0.0722


def highlight(a, mask):
    """Centroid (x, y in pixels) and principal axis angle (degrees from +x, image y down) of the
    luminance over the object's pixels."""
    L = lum(a) * mask
    s = L.sum()
    if not s > 0:
        return None
    h, w = L.shape
    y, x = np.mgrid[0:h, 0:w] + 0.5
    cx, cy = (L * x).sum() / s, (L * y).sum() / s
    cxx = (L * (x - cx) ** 2).sum() / s
    cyy = (L * (y - cy) ** 2).sum() / s
    cxy = (L * (x - cx) * (y - cy)).sum() / s
    ang = 0.5 * math.degrees(math.atan2(2 * cxy, cxx - cyy))
    elong = math.sqrt((cxx + cyy + math.hypot(cxx - cyy, 2 * cxy)) / max(cxx + cyy - math.hypot(cxx - cyy, 2 * cxy), 1e-12))
    return {"cx": cx, "cy": cy, "angle": ang, "elongation": elong}


# --- the checks ------------------------------------------------------------------------------------

class Sanity:
    def __init__(self, a):
        self.a = a
        os.makedirs(a.work, exist_ok=True)
        os.makedirs(a.docs, exist_ok=True)
        meshes.write_all(os.path.join(HERE, "meshes"))
        self.mi_cache = {}
        self.res = {"settings": {k: v for k, v in vars(a).items() if k not in ("work", "docs")}, "cases": {}}
        self.vspp = a.spp_variants

    def kettle_pair(self, case, method, spp, scene_text=None, tag=None):
        """Two kettle renders (seeds 1, 2), cached: a render is redone only when its scene text changed."""
        import hashlib
        tag = tag or method
        scene = os.path.join(self.a.work, f"{case}-{tag}.pbrt")
        text = scene_text if scene_text is not None else cases.kettle_scene_text(
            case, method, self.a.width, self.a.height, root=cases.ROOT, mesh_dir=os.path.join(HERE, "meshes"))
        st = os.stat(renderers.KETTLE)   # a rebuilt kettle re-renders too
        digest = hashlib.sha1(f"{text}\n{st.st_size} {st.st_mtime_ns}".encode()).hexdigest()
        if not (os.path.exists(scene) and open(scene).read() == text):
            with open(scene, "w") as f:
                f.write(text)
        out = []
        for s in SEEDS:
            path = os.path.join(self.a.work, f"{case}-{tag}-{spp}spp-s{s}.exr")
            ok = path + ".ok"
            if os.path.exists(path) and os.path.exists(ok) and open(ok).read().split()[-1:] == [digest]:
                out.append(renderers.read_exr(path))
                continue
            # full footprints: like for like with the brute forces' pixel filter (pixel footprints
            # converge to a Gaussian of the filter's variance under the point light).
            img, sec, _ = renderers.kettle_render(scene, spp, s, path, extra=["--glint-footprint", "full"])
            with open(ok, "w") as f:
                f.write(f"{sec} {digest}\n")
            print(f"  kettle {case} {tag} {spp} spp seed {s}: {sec:.1f} s")
            out.append(img)
        return out

    def mitsuba_pair(self, case, spp, tag="mitsuba", mutate=None, distribution="ggx"):
        out = []
        paths = [os.path.join(self.a.work, f"{case}-{tag}-{spp}spp-s{s}.exr") for s in SEEDS]
        if all(os.path.exists(p) for p in paths):
            return [renderers.read_exr(p) for p in paths]
        mi = renderers.mitsuba()
        d = cases.mitsuba_scene_dict(case, self.a.width, self.a.height, self.mi_cache, distribution)
        flip = True
        if mutate:
            flip = mutate(d, mi)
        scene = mi.load_dict(d)
        for s, p in zip(SEEDS, paths):
            acc = None
            k = 0
            done = 0
            t0 = time.perf_counter()
            while done < spp:
                n = min(64, spp - done)
                img = np.array(mi.render(scene, spp=n, seed=s * 100003 + k), dtype=np.float64)[..., :3]
                acc = img * n if acc is None else acc + img * n
                done += n
                k += 1
            img = (acc / spp).astype(np.float32)
            if flip:
                img = np.fliplr(img)
            img = np.ascontiguousarray(img)
            renderers.write_exr(p, img)
            print(f"  mitsuba {case} {tag} {spp} spp seed {s}: {time.perf_counter() - t0:.1f} s")
            out.append(img)
        return out

    def region_compare(self, X, Y, cov):
        interior = cov >= 1.0
        edge = (cov > 0.0) & (cov < 1.0)
        r = {"all": compare(*X, *Y), "object": compare(*X, *Y, mask=cov > 0), "interior": compare(*X, *Y, mask=interior),
             "silhouette": compare(*X, *Y, mask=edge),
             "blocks4": compare(*(block(x) for x in X), *(block(y) for y in Y))}
        return r

    # Mitsuba with one convention deliberately wrong (the power check of check 1).
    def mitsuba_variants(self, case):
        _, obj, light = cases.split_case(case)
        nm_key = ("nmap", cases.OBJECTS[obj]["normalmap"])

        def no_mirror(d, mi):
            return False

        def no_vflip(d, mi):
            data = np.flipud(self.mi_cache[nm_key])
            d["object"]["bsdf"]["normalmap"]["data"] = mi.TensorXf(np.ascontiguousarray(data))
            return True

        def neg_y(d, mi):
            data = self.mi_cache[nm_key].copy()
            data[..., 1] = 1.0 - data[..., 1]
            d["object"]["bsdf"]["normalmap"]["data"] = mi.TensorXf(np.ascontiguousarray(data))
            return True

        def env_rot180(d, mi):
            T = mi.ScalarTransform4f
            d["light"]["to_world"] = T().rotate([0, 0, 1], 180) @ T(cases.ENV_TO_WORLD)
            return True

        def alpha_sqrt(d, mi):
            d["object"]["bsdf"]["bsdf"]["alpha"] = math.sqrt(cases.OBJECTS[obj]["alpha"])
            return True
        v = {"not mirrored": no_mirror, "normal map v not flipped": no_vflip, "normal map y negated": neg_y,
             "GGX alpha = sqrt(0.0057)": alpha_sqrt}
        if light == "env":
            v["env map turned 180 deg about z"] = env_rot180
        return v

    # Mitsuba (Beckmann: the glint model's lobe) with a modified normal map: the orientation test.
    def map_mutations(self, case):
        _, obj, _ = cases.split_case(case)
        nm_key = ("nmap", cases.OBJECTS[obj]["normalmap"])

        def make(f):
            def mutate(d, mi):
                data = np.ascontiguousarray(f(self.mi_cache[nm_key].copy()).astype(np.float32))
                d["object"]["bsdf"]["normalmap"]["data"] = mi.TensorXf(data)
                return True
            return mutate

        def neg(c):
            def f(a):
                a[..., c] = 1.0 - a[..., c]
                return a
            return f
        return {"rows flipped (v -> 1 - v)": make(np.flipud), "y negated": make(neg(1)), "x negated": make(neg(0)),
                "columns flipped (u -> 1 - u)": make(np.fliplr)}

    def flat_lobe(self, case):
        """The three lobes on a flat normal map (no microstructure): kettle's GGX, kettle's glint
        (Gaussian sigma_r), Mitsuba Beckmann (alpha = sqrt(2) sigma_r)."""
        o, obj, _ = cases.split_case(case)
        flat = os.path.join(self.a.work, "flat-normalmap.exr")
        if not os.path.exists(flat):
            a = np.zeros((64, 64, 3), np.float32)
            a[..., :2] = 0.5
            a[..., 2] = 1.0
            renderers.write_exr(flat, a)
        out = {}
        for m in ("glint", "brute"):
            text = cases.kettle_scene_text(case, m, self.a.width, self.a.height, root=cases.ROOT,
                                           mesh_dir=os.path.join(HERE, "meshes")).replace(f'{cases.ROOT}/{o["normalmap"]}', flat)
            out[m] = self.kettle_pair(case, m, 256, scene_text=text, tag=f"flat-{m}")
        nm_key = ("nmap", o["normalmap"])

        def flat_map(d, mi):
            a = np.zeros((64, 64, 3), np.float32)
            a[..., :2] = 0.5
            a[..., 2] = 1.0
            d["object"]["bsdf"]["normalmap"]["data"] = mi.TensorXf(a)
            return True
        out["mitsuba-beckmann"] = self.mitsuba_pair(case, 1024, tag="flat-mitsuba-beckmann", mutate=flat_map,
                                                    distribution="beckmann")
        res = {}
        for k, v in out.items():
            img = 0.5 * (v[0] + v[1])
            L = lum(img)
            res[k] = {"sum": float(L.sum()), "peak": float(L.max()), "pixels_above_1pct_of_peak": int((L > 0.01 * L.max()).sum())}
        res["glint vs brute"] = compare(*out["glint"], *out["brute"])
        res["glint vs mitsuba-beckmann"] = compare(*out["glint"], *out["mitsuba-beckmann"])
        return res

    def feature_size(self, case):
        """The glint's Gaussian-element normal field (Yan 2016: sigma_h = 0.7 texel elements with
        linearised normals) against the brute force's bilinear one, on corrugations of one feature
        size: slope 0.1 cos(2 pi U / P) along U. A long period P should agree, a period of a few
        texels shows what the element approximation does to the sharp features of the real maps."""
        o, obj, _ = cases.split_case(case)
        res = {}
        for period in (64, 4):
            path = os.path.join(self.a.work, f"sine-P{period}-normalmap.exr")
            U = np.arange(1024) + 0.5
            sl = 0.1 * np.cos(2 * np.pi * U / period)
            n = np.zeros((1024, 1024, 3))
            n[..., 0] = -sl[None, :]
            n[..., 2] = 1.0
            n /= np.linalg.norm(n, axis=-1, keepdims=True)
            tex = ((n + 1) * 0.5).astype(np.float32)
            if not os.path.exists(path):
                renderers.write_exr(path, tex)
            text = cases.kettle_scene_text(case, "glint", self.a.width, self.a.height, root=cases.ROOT,
                                           mesh_dir=os.path.join(HERE, "meshes")).replace(f'{cases.ROOT}/{o["normalmap"]}', path)
            G = self.kettle_pair(case, "glint", 256, scene_text=text, tag=f"sineP{period}-glint")

            def sine_map(d, mi, tex=tex):
                d["object"]["bsdf"]["normalmap"]["data"] = mi.TensorXf(np.ascontiguousarray(np.flipud(tex)))
                return True
            MB = self.mitsuba_pair(case, 2048, tag=f"sineP{period}-mitsuba-beckmann", mutate=sine_map, distribution="beckmann")
            cov = coverage(case, self.a.width, self.a.height)
            res[f"P = {period} texels"] = compare(*G, *MB, mask=cov > 0)
            res[f"P = {period} texels, blocks4"] = compare(*(block(x) for x in G), *(block(y) for y in MB))
        return res

    def smooth_orientation(self, case):
        """The orientation test on a smooth, chiral map (no feature below ~100 texels, where the
        glint's element approximation is accurate): glint vs Mitsuba Beckmann with the map as is,
        rows / columns flipped, x / y negated. Only the unmodified map may agree."""
        o, obj, _ = cases.split_case(case)
        path = os.path.join(self.a.work, "smooth-normalmap.exr")
        N = 1024
        # h = sum a sin(2 pi (ku U + kv V) / N + phase), V up (row 0 is the top, V = N - 1/2).
        terms = [(3, 1, 0.0, 1.0), (1, 5, 1.3, 0.8), (6, -2, 2.1, 0.5), (-2, 7, 0.4, 0.45), (9, 4, 2.9, 0.3)]
        U = np.arange(N)[None, :] + 0.5
        V = (N - 1 - np.arange(N))[:, None] + 0.5
        dU = np.zeros((N, N))
        dV = np.zeros((N, N))
        for ku, kv, ph, amp in terms:
            w = 2 * np.pi * (ku * U + kv * V) / N + ph
            dU += amp * ku * np.cos(w)
            dV += amp * kv * np.cos(w)
        scale = 0.08 / np.sqrt(np.mean(dU ** 2 + dV ** 2))   # RMS slope 0.08
        n = np.stack([-dU * scale, -dV * scale, np.ones((N, N))], axis=-1)
        n /= np.linalg.norm(n, axis=-1, keepdims=True)
        tex = ((n + 1) * 0.5).astype(np.float32)
        if not os.path.exists(path):
            renderers.write_exr(path, tex)
        text = cases.kettle_scene_text(case, "glint", self.a.width, self.a.height, root=cases.ROOT,
                                       mesh_dir=os.path.join(HERE, "meshes")).replace(f'{cases.ROOT}/{o["normalmap"]}', path)
        G = self.kettle_pair(case, "glint", 256, scene_text=text, tag="smooth-glint")
        mtex = np.ascontiguousarray(np.flipud(tex))   # Mitsuba's row order
        variants = {"unmodified map": lambda a: a, "rows flipped (v -> 1 - v)": np.flipud,
                    "columns flipped (u -> 1 - u)": np.fliplr}

        def neg(c):
            def f(a):
                a = a.copy()
                a[..., c] = 1.0 - a[..., c]
                return a
            return f
        variants["y negated"] = neg(1)
        variants["x negated"] = neg(0)
        cov = coverage(case, self.a.width, self.a.height)
        res = {}
        for name, f in variants.items():
            def mutate(d, mi, f=f):
                d["object"]["bsdf"]["normalmap"]["data"] = mi.TensorXf(np.ascontiguousarray(f(mtex)).astype(np.float32))
                return True
            tag = "smooth-mitsuba-beckmann-" + "".join(c if c.isalnum() else "-" for c in name.split(" (")[0])
            MB = self.mitsuba_pair(case, 2048, tag=tag, mutate=mutate, distribution="beckmann")
            res[name] = compare(*G, *MB, mask=cov > 0)
            res[name + ", blocks4"] = compare(*(block(x) for x in G), *(block(y) for y in MB))
        return res

    def run_case(self, case):
        a = self.a
        W, H = a.width, a.height
        cov = coverage(case, W, H)
        R = {"object_pixels": int((cov > 0).sum()), "silhouette_pixels": int(((cov > 0) & (cov < 1)).sum())}
        print(f"case {case}: {R['object_pixels']} object pixels, {R['silhouette_pixels']} on the silhouette")
        B = self.kettle_pair(case, "brute", a.spp_brute)
        G = self.kettle_pair(case, "glint", a.spp_glint)
        M = self.mitsuba_pair(case, a.spp_mitsuba)
        R["mitsuba_vs_kettle_brute"] = self.region_compare(M, B, cov)
        R["glint_vs_kettle_brute"] = self.region_compare(G, B, cov)
        R["glint_vs_mitsuba"] = self.region_compare(G, M, cov)
        mask = cov > 0
        R["highlight"] = {k: highlight(0.5 * (v[0] + v[1]), mask) for k, v in (("brute", B), ("glint", G), ("mitsuba", M))}
        # The glint model's own brute force: Mitsuba with a Beckmann lobe of the glint's sigma_r.
        MB = self.mitsuba_pair(case, a.spp_mitsuba, tag="mitsuba-beckmann", distribution="beckmann")
        R["glint_vs_mitsuba_beckmann"] = self.region_compare(G, MB, cov)
        R["mitsuba_beckmann_vs_kettle_brute"] = self.region_compare(MB, B, cov)
        R["highlight"]["mitsuba-beckmann"] = highlight(0.5 * (MB[0] + MB[1]), mask)
        if cases.split_case(case)[2] == "point":
            R["flat_lobe"] = self.flat_lobe(case)
        if case == "plane-point":
            R["feature_size"] = self.feature_size(case)
        R["smooth_orientation"] = self.smooth_orientation(case)
        if not a.skip_variants:
            vs = self.vspp or max(16, a.spp_mitsuba // 4)
            Mq = self.mitsuba_pair(case, vs, tag="mitsuba-q")
            R["mitsuba_variants"] = {"correct conventions": compare(*Mq, *B, mask=mask)}
            for name, fn in self.mitsuba_variants(case).items():
                tag = "mitsuba-" + "".join(c if c.isalnum() else "-" for c in name)
                V = self.mitsuba_pair(case, vs, tag=tag, mutate=fn)
                R["mitsuba_variants"][name] = compare(*V, *B, mask=mask)
            MBq = self.mitsuba_pair(case, vs, tag="mitsuba-beckmann-q", distribution="beckmann")
            R["glint_vs_map_variants"] = {"unmodified map": compare(*G, *MBq, mask=mask),
                                          "unmodified map, blocks4": compare(*(block(x) for x in G), *(block(y) for y in MBq))}
            for name, fn in self.map_mutations(case).items():
                tag = "mitsuba-beckmann-map-" + "".join(c if c.isalnum() else "-" for c in name.split(" (")[0])
                V = self.mitsuba_pair(case, vs, tag=tag, mutate=fn, distribution="beckmann")
                R["glint_vs_map_variants"][name] = compare(*G, *V, mask=mask)
                R["glint_vs_map_variants"][name + ", blocks4"] = compare(*(block(x) for x in G), *(block(y) for y in V))
        self.extra = {"mitsuba-beckmann": MB}
        self.save_images(case, B, G, M)
        self.res["cases"][case] = R

    def save_images(self, case, B, G, M):
        mi = renderers.mitsuba()

        def tm(x):
            x = np.clip(x, 0, None)
            x = x / (1 + x)
            return np.clip(np.where(x <= 0.0031308, 12.92 * x, 1.055 * np.power(x, 1 / 2.4) - 0.055), 0, 1)
        b, g, m = (0.5 * (x[0] + x[1]) for x in (B, G, M))
        mb = 0.5 * (self.extra["mitsuba-beckmann"][0] + self.extra["mitsuba-beckmann"][1])
        ev = 2.0 if "env" in case else 0.0
        rows = [np.concatenate([tm(x * 2 ** ev) for x in (b, m, g, mb)], axis=1),
                np.concatenate([tm(np.abs(m - b) * 4 * 2 ** ev), tm(np.abs(g - b) * 4 * 2 ** ev),
                                tm(np.abs(g - m) * 4 * 2 ** ev), tm(np.abs(g - mb) * 4 * 2 ** ev)], axis=1)]
        # Crop to the object (with a margin) and enlarge.
        cov = coverage(case, self.a.width, self.a.height)
        ys, xs = np.nonzero(cov > 0)
        y0, y1 = max(ys.min() - 3, 0), min(ys.max() + 4, self.a.height)
        x0, x1 = max(xs.min() - 3, 0), min(xs.max() + 4, self.a.width)
        w = self.a.width
        tiles = [[r[y0:y1, k * w + x0:k * w + x1] for k in range(4)] for r in rows]
        sep = np.ones((y1 - y0, 1, 3))
        rows = [np.concatenate(sum([[t, sep] for t in tr], [])[:-1], axis=1) for tr in tiles]
        img = np.concatenate([rows[0], np.ones((1, rows[0].shape[1], 3)), rows[1]], axis=0)
        up = max(2, int(round(220 / (y1 - y0))))
        img = np.repeat(np.repeat(img, up, 0), up, 1)
        path = os.path.join(self.a.docs, f"{self.a.name}-{case}.png")
        mi.Bitmap((img * 255 + 0.5).astype(np.uint8), mi.Bitmap.PixelFormat.RGB).write(path)

    def plumbing(self):
        """The PLY sphere against kettle's own `Shape "sphere"`, and relMSE against kettle compare."""
        W, H = self.a.width, self.a.height
        text = cases.kettle_scene_text("sphere-point", "brute", W, H, root=cases.ROOT, mesh_dir=os.path.join(HERE, "meshes"))
        lines = text.split("\n")
        builtin = [ln for ln in lines if "Scale 0.5" not in ln]
        builtin = "\n".join(ln.replace('Shape "plymesh" "string filename" "' + os.path.join(HERE, "meshes") + '/sphere.ply"',
                                        'Shape "sphere" "float radius" 0.5') for ln in builtin)
        P = self.kettle_pair("sphere-point", "brute", 64, scene_text=text, tag="plumbing-ply")
        S = self.kettle_pair("sphere-point", "brute", 64, scene_text=builtin, tag="plumbing-builtin")
        r = {"ply_vs_builtin_sphere_relmse": renderers.relmse(P[0], S[0]),
             "ply_vs_builtin_sphere_max_abs": float(np.abs(P[0] - S[0]).max())}
        pa = os.path.join(self.a.work, "sphere-point-plumbing-ply-64spp-s1.exr")
        pb = os.path.join(self.a.work, "sphere-point-plumbing-ply-64spp-s2.exr")
        r["relmse_here"] = renderers.relmse(renderers.read_exr(pa), renderers.read_exr(pb))
        r["relmse_kettle_compare"] = renderers.kettle_compare(pa, pb)
        self.res["plumbing"] = r
        print(f"plumbing: {r}")

    def report(self):
        L = [f"# Glint benchmark sanity checks ({self.a.width}x{self.a.height})", "",
             f"kettle brute force {self.a.spp_brute} spp, glints {self.a.spp_glint} spp, Mitsuba {self.a.spp_mitsuba} spp, "
             "each twice (seeds 1, 2). `excess` = relMSE of the two means / what noise alone gives (~1: same content "
             "within noise). Blocks4: 4x4-pixel means (bias stays, noise shrinks 16x).", ""]
        for case, R in self.res["cases"].items():
            L += [f"## {case}", "", f"{R['object_pixels']} object pixels, {R['silhouette_pixels']} on its silhouette.", "",
                  "| pair | region | relMSE | noise only | excess |", "|---|---|---|---|---|"]
            for pair in ("mitsuba_vs_kettle_brute", "glint_vs_kettle_brute", "glint_vs_mitsuba", "glint_vs_mitsuba_beckmann",
                         "mitsuba_beckmann_vs_kettle_brute"):
                for reg, c in R[pair].items():
                    L.append(f"| {pair} | {reg} | {c['relmse']:.3g} | {c['noise']:.3g} | {c['excess']:.3g} |")
            L += ["", "| highlight | centroid x, y (px) | axis angle (deg) | elongation |", "|---|---|---|---|"]
            for k, h in R["highlight"].items():
                if h:
                    L.append(f"| {k} | {h['cx']:.2f}, {h['cy']:.2f} | {h['angle']:.1f} | {h['elongation']:.2f} |")
            if "mitsuba_variants" in R:
                L += ["", "Mitsuba vs kettle brute force over the object, one convention deliberately wrong in Mitsuba:", "",
                      "| Mitsuba variant | relMSE | excess |", "|---|---|---|"]
                for k, c in R["mitsuba_variants"].items():
                    L.append(f"| {k} | {c['relmse']:.3g} | {c['excess']:.3g} |")
                L += ["", "Glint vs Mitsuba Beckmann brute force with a modified normal map, over the object "
                      "(the unmodified map should be closest):", "",
                      "| Mitsuba Beckmann map | relMSE | excess |", "|---|---|---|"]
                for k, c in R["glint_vs_map_variants"].items():
                    L.append(f"| {k} | {c['relmse']:.3g} | {c['excess']:.3g} |")
            if "flat_lobe" in R:
                f = R["flat_lobe"]
                L += ["", "Flat normal map (the bare lobes; whole image):", "",
                      "| renderer | luminance sum | peak | pixels > 1% of peak |", "|---|---|---|---|"]
                for k in ("brute", "glint", "mitsuba-beckmann"):
                    L.append(f"| {k} | {f[k]['sum']:.4g} | {f[k]['peak']:.4g} | {f[k]['pixels_above_1pct_of_peak']} |")
                for k in ("glint vs brute", "glint vs mitsuba-beckmann"):
                    L.append(f"\n{k}: relMSE {f[k]['relmse']:.3g}, excess {f[k]['excess']:.3g}.")
            if "smooth_orientation" in R:
                L += ["", "Orientation test on a smooth chiral map (RMS slope 0.08, features >= 100 texels): glint vs "
                      "Mitsuba Beckmann with the map modified, over the object (only the unmodified map may agree):", "",
                      "| Mitsuba Beckmann map | relMSE | excess |", "|---|---|---|"]
                for k, c in R["smooth_orientation"].items():
                    L.append(f"| {k} | {c['relmse']:.3g} | {c['excess']:.3g} |")
            if "feature_size" in R:
                L += ["", "Glint vs Mitsuba Beckmann on corrugated maps (slope 0.1 cos(2 pi U / P)), over the object:", "",
                      "| map | relMSE | excess |", "|---|---|---|"]
                for k, c in R["feature_size"].items():
                    L.append(f"| {k} | {c['relmse']:.3g} | {c['excess']:.3g} |")
            L.append("")
        if "plumbing" in self.res:
            p = self.res["plumbing"]
            L += ["## Plumbing", "",
                  f"- sphere.ply vs kettle's `Shape \"sphere\"` (same seed, 64 spp): relMSE {p['ply_vs_builtin_sphere_relmse']:.3g}, "
                  f"max abs difference {p['ply_vs_builtin_sphere_max_abs']:.3g}.",
                  f"- relMSE here {p['relmse_here']:.6g}, `kettle compare` {p['relmse_kettle_compare']}.", ""]
        base = os.path.join(self.a.docs, self.a.name)
        with open(base + ".md", "w") as f:
            f.write("\n".join(L))
        with open(base + ".json", "w") as f:
            json.dump(self.res, f, indent=1, default=float)
        print("\n".join(L))


def main(argv=None):
    a = parse_args(argv)
    if a.nice:
        os.nice(a.nice)
    s = Sanity(a)
    s.plumbing()
    for c in a.cases:
        s.run_case(c)
        s.report()


if __name__ == "__main__":
    main()
