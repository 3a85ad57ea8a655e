#!/usr/bin/env python3
"""Error vs time of glints against the brute force, with Mitsuba 3's brute force beside them.

Four cases (plane/sphere x environment map/point light, cases.py), three methods:
kettle's P-NDF glint material ("glint"), kettle's normal-mapped GGX conductor ("brute") and
Mitsuba 3's normalmap over roughconductor ("mitsuba"). Each method is measured against its own
converged reference (relMSE as `kettle compare`), over a ladder of 1, 2, 4, ... spp, and timed by
the renderer's own clock: kettle's "render X s" line, Mitsuba's mi.render wall time less its JIT
compilation (drjit's kernel history; the wall time with it is in the CSV too).

Run it under the Mitsuba venv:

    python3 -m venv build/mitsuba-venv && build/mitsuba-venv/bin/pip install mitsuba matplotlib
    build/mitsuba-venv/bin/python bench/glints-peer/error_vs_time.py            # the full run
    build/mitsuba-venv/bin/python bench/glints-peer/error_vs_time.py --smoke    # minutes

Writes docs/glints-peer/NAME.csv (one row per render), NAME.png (log-log, one panel per case),
NAME.md (per case: the time each method needs for the brute force's final error, and the ratio)
and NAME.json; renders and references go to build/glints-peer/NAME/.
"""
import argparse
import datetime
import json
import math
import os
import platform
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import numpy as np  # noqa: E402

import cases  # noqa: E402
import meshes  # noqa: E402
import renderers  # noqa: E402

METHODS = ("glint", "brute", "mitsuba")
LABELS = {"glint": "kettle P-NDF glints", "brute": "kettle brute force (normalmap + GGX)",
          "mitsuba": "Mitsuba 3 brute force (normalmap + roughconductor)"}
COLORS = {"glint": "tab:red", "brute": "tab:blue", "mitsuba": "tab:green"}
REF_SEEDS = (1, 2)          # the two halves of each reference
LADDER_SEED0 = 1000         # ladder seeds: 1000 + log2(spp), never a reference's


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--width", type=int, default=320)
    p.add_argument("--height", type=int, default=180)
    p.add_argument("--cases", default=",".join(cases.CASES), help="comma-separated subset of " + ",".join(cases.CASES))
    p.add_argument("--methods", default=",".join(METHODS))
    p.add_argument("--ref-spp", type=int, default=16384,
                   help="reference spp of kettle's methods (default 16384, 16x the ladder's top: the reference's own "
                        "noise then sits ~1/16 below the brute force's final error)")
    p.add_argument("--ref-spp-glint", type=int, help="override --ref-spp for the glint material")
    p.add_argument("--ref-spp-brute", type=int, help="override --ref-spp for kettle's brute force")
    p.add_argument("--ref-spp-mitsuba", type=int, help="Mitsuba's reference spp (default 4 x --ref-spp, as its ladder)")
    p.add_argument("--max-spp", type=int, default=1024, help="top of the kettle ladders (default 1024)")
    p.add_argument("--max-spp-glint", type=int, help="top of the glint ladder (default --max-spp)")
    p.add_argument("--max-spp-mitsuba", type=int, help="top of Mitsuba's ladder (default 4 x --max-spp)")
    p.add_argument("--name", default="error_vs_time", help="output base name (default error_vs_time)")
    p.add_argument("--docs", default=os.path.join(cases.ROOT, "docs", "glints-peer"))
    p.add_argument("--work", help="renders and references (default build/glints-peer/NAME)")
    p.add_argument("--reuse-references", action="store_true",
                   help="keep references already in --work rendered with the same spp and resolution")
    p.add_argument("--nice", type=int, default=0, help="renice this process (and kettle) by N")
    p.add_argument("--glint-pixelsamples", default=str(cases.PIXELSAMPLES),
                   help="the glint scenes' Sampler pixelsamples, which sets kettle's glint footprint (1/N of the "
                        "pixel): a number (default 16, as scenes/glints.pbrt) or 'spp' (each render's own spp)")
    p.add_argument("--glint-footprint", default="pixel", choices=["full", "axes", "pixel"],
                   help="kettle's --glint-footprint for the glint material (pixel, the default: one whole-pixel "
                        "footprint per pixel for point and distant lights, so --glint-pixelsamples only sets the "
                        "other lights' and the footprints past the first bounce; it "
                        "converges to a slightly different image, a Gaussian of the filter's variance in place of "
                        "the filter, which its own reference does not show)")
    p.add_argument("--keep-renders", action="store_true",
                   help="keep every ladder render's EXR (default: only the top level's first)")
    p.add_argument("--mitsuba-variant", help="default llvm_ad_rgb, falling back to scalar_rgb")
    p.add_argument("--mitsuba-chunk", type=int, default=16, help="spp per mi.render call (memory bound)")
    p.add_argument("--mitsuba-threads", type=int, help="drjit threads (default: all cores)")
    p.add_argument("--repeats", type=int, default=3,
                   help="renders per ladder level with different seeds, their mean relMSE is the curve (default 3; "
                        "levels below the top get up to 8, as long as a level costs no more than the top one)")
    p.add_argument("--reanalyse", action="store_true",
                   help="tables and chart again from docs/.../NAME.csv and NAME.json (no rendering)")
    p.add_argument("--smoke", action="store_true",
                   help="tiny settings: 160x90, references 256 spp, ladders to 32 (Mitsuba 128), name smoke")
    a = p.parse_args(argv)
    if a.smoke:
        a.width, a.height = 160, 90
        a.ref_spp = 256 if a.ref_spp == p.get_default("ref_spp") else a.ref_spp
        a.ref_spp_mitsuba = a.ref_spp_mitsuba or a.ref_spp
        a.max_spp = 32 if a.max_spp == p.get_default("max_spp") else a.max_spp
        a.name = "smoke" if a.name == p.get_default("name") else a.name
        a.repeats = 2 if a.repeats == p.get_default("repeats") else a.repeats
    a.cases = [c for c in a.cases.split(",") if c]
    a.work = os.path.abspath(a.work) if a.work else a.work
    a.docs = os.path.abspath(a.docs)
    a.methods = [m for m in a.methods.split(",") if m]
    for c in a.cases:
        if c not in cases.CASES:
            p.error(f"unknown case {c}")
    for m in a.methods:
        if m not in METHODS:
            p.error(f"unknown method {m}")
    a.ref = {"glint": a.ref_spp_glint or a.ref_spp, "brute": a.ref_spp_brute or a.ref_spp,
             "mitsuba": a.ref_spp_mitsuba or 4 * a.ref_spp}
    a.top = {"glint": a.max_spp_glint or a.max_spp, "brute": a.max_spp, "mitsuba": a.max_spp_mitsuba or 4 * a.max_spp}
    for m, v in list(a.ref.items()) + list(a.top.items()):
        if v < 2:
            p.error("spp settings must be >= 2")
    if a.glint_pixelsamples != "spp" and not a.glint_pixelsamples.isdigit():
        p.error("--glint-pixelsamples: a number or 'spp'")
    a.work = a.work or os.path.join(cases.ROOT, "build", "glints-peer", a.name)
    return a


def ladder(top):
    s, out = 1, []
    while s <= top:
        out.append(s)
        s *= 2
    if out[-1] != top:
        out.append(top)
    return out


class Bench:
    def __init__(self, args):
        self.a = args
        self.rows = []
        self.refs = {}       # (case, method) -> dict(path, spp, seconds, floor)
        self.mi_cache = {}
        self.mi_cases = {}
        self.mi_overheads = {}
        self.written = set()
        self.mitsuba_variant = None
        os.makedirs(args.work, exist_ok=True)
        os.makedirs(args.docs, exist_ok=True)
        self.scene_dir = os.path.join(args.work, "scenes")
        os.makedirs(self.scene_dir, exist_ok=True)
        meshes.write_all(os.path.join(HERE, "meshes"))

    # -- rendering one image of a method ----------------------------------------------------------

    def scene(self, case, method, spp=None):
        """kettle's glint footprint is 1/pixelsamples of the pixel (the Sampler's, not --spp): with
        --glint-pixelsamples spp each glint render gets its own scene with pixelsamples = its spp."""
        ps = cases.PIXELSAMPLES
        if method == "glint" and self.a.glint_pixelsamples == "spp" and spp is not None:
            ps = spp
        elif method == "glint" and self.a.glint_pixelsamples != "spp":
            ps = int(self.a.glint_pixelsamples)
        name = f"{case}-{method}.pbrt" if ps == cases.PIXELSAMPLES else f"{case}-{method}-ps{ps}.pbrt"
        p = os.path.join(self.scene_dir, name)
        if p not in self.written:   # rewritten once per run: never a stale copy of an older run
            cases.write_kettle_scene(p, case, method, self.a.width, self.a.height, pixelsamples=ps)
            self.written.add(p)
        return p

    def digest(self, case, method):
        """What a reference depends on: the scene text (kettle) or cases.py (Mitsuba's dict)."""
        import hashlib
        if method == "mitsuba":
            text = open(os.path.join(HERE, "cases.py")).read() + f"{case} {self.a.width}x{self.a.height}"
        else:
            text = open(self.scene(case, method, self.a.ref[method] // 2)).read()
        return hashlib.sha1(text.encode()).hexdigest()

    def mitsuba_case(self, case):
        if case not in self.mi_cases:
            mi = renderers.mitsuba(self.a.mitsuba_variant)
            self.mitsuba_variant = mi.variant()
            if self.a.mitsuba_threads:
                import drjit as dr
                dr.set_thread_count(self.a.mitsuba_threads)
            mc = renderers.MitsubaCase(case, self.a.width, self.a.height, self.mi_cache, self.a.mitsuba_chunk)
            # Warm-up: compile the kernels once (kept in drjit's cache for every later spp/seed).
            t0 = time.perf_counter()
            mc.render(1, 0)
            mc.warmup_seconds = time.perf_counter() - t0
            print(f"  mitsuba {case}: scene load {mc.load_seconds:.2f} s, first render (JIT) {mc.warmup_seconds:.2f} s")
            self.mi_overheads[case] = {"scene_load_seconds": mc.load_seconds, "first_render_with_jit_seconds": mc.warmup_seconds}
            self.mi_cases[case] = mc
        return self.mi_cases[case]

    def render(self, case, method, spp, seed, tag, keep=True):
        """(image, seconds by the renderer's clock, wall seconds, file or "" when not kept)."""
        out = os.path.join(self.a.work, "renders", f"{case}-{method}-{tag}.exr")
        os.makedirs(os.path.dirname(out), exist_ok=True)
        if method == "mitsuba":
            img, sec, wall = self.mitsuba_case(case).render(spp, seed)
            if keep:
                renderers.write_exr(out, img)
            return img, sec, wall, out if keep else ""
        extra = ["--glint-footprint", self.a.glint_footprint] if method == "glint" else []
        img, sec, wall = renderers.kettle_render(self.scene(case, method, spp), spp, seed, out, extra=extra)
        if not keep:
            os.remove(out)
        return img, sec, wall, out if keep else ""

    # -- references -------------------------------------------------------------------------------

    def reference(self, case, method):
        spp = self.a.ref[method]
        half = spp // 2
        path = os.path.join(self.a.work, "refs", f"{case}-{method}-ref.exr")
        meta = path + ".json"
        os.makedirs(os.path.dirname(path), exist_ok=True)
        want = {"spp": 2 * half, "width": self.a.width, "height": self.a.height, "case": case, "method": method,
                "scene_digest": self.digest(case, method)}
        if method == "glint":
            want["glint_footprint"] = self.a.glint_footprint
        if self.a.reuse_references and os.path.exists(meta) and os.path.exists(path):
            with open(meta) as f:
                m = json.load(f)
            # References from before --glint-footprint existed were made with full footprints.
            if all(m.get(k, "full" if k == "glint_footprint" else None) == v for k, v in want.items()):
                print(f"  reference {case} {method}: reusing {2 * half} spp")
                self.refs[(case, method)] = m | {"path": path, "image": renderers.read_exr(path)}
                return
        halves, secs = [], 0.0
        for s in REF_SEEDS:
            img, sec, wall, _ = self.render(case, method, half, s, f"refhalf{s}")
            halves.append(img)
            secs += sec
        ref = 0.5 * (halves[0] + halves[1])
        renderers.write_exr(path, ref)
        # relMSE(A, B) ~ 2 x the error of one half ~ 4 x the error of their mean (the reference):
        # the reference's own noise floor under every ladder curve.
        floor = renderers.relmse(halves[0], halves[1]) / 4.0
        m = want | {"seconds": secs, "floor": floor}
        with open(meta, "w") as f:
            json.dump(m, f, indent=1)
        print(f"  reference {case} {method}: {2 * half} spp in {secs:.1f} s, noise floor relMSE ~{floor:.3g}")
        self.refs[(case, method)] = m | {"path": path, "image": ref}

    # -- the ladders ------------------------------------------------------------------------------

    def run_ladder(self, case, method):
        ref = self.refs[(case, method)]["image"]
        brute_ref = self.refs.get((case, "brute"), {}).get("image")
        top = self.a.top[method]
        for i, spp in enumerate(ladder(top)):
            es, ts = [], []
            # Cheap low-spp levels get more repeats (heavy-tailed glint noise makes single renders jumpy).
            reps = max(self.a.repeats, min(8, top // spp))
            for rep in range(reps):
                seed = LADDER_SEED0 + 100 * rep + i
                # Kept: every render with --keep-renders, else the first of the top level (for the
                # kettle compare check and a look).
                keep = self.a.keep_renders or (spp == top and rep == 0)
                img, sec, wall, path = self.render(case, method, spp, seed, f"spp{spp}-r{rep}", keep)
                e = renderers.relmse(img, ref)
                row = {"case": case, "method": method, "spp": spp, "repeat": rep, "seed": seed, "seconds": sec,
                       "wall_seconds": wall, "relmse": e,
                       "relmse_vs_kettle_brute_ref": renderers.relmse(img, brute_ref) if brute_ref is not None else "",
                       "ref_spp": self.refs[(case, method)]["spp"], "ref_floor": self.refs[(case, method)]["floor"],
                       "width": self.a.width, "height": self.a.height,
                       "file": os.path.relpath(path, cases.ROOT) if path else ""}
                self.rows.append(row)
                es.append(e)
                ts.append(sec)
            print(f"  {case:13s} {method:8s} {spp:6d} spp  {np.mean(ts):8.3f} s  relMSE {np.mean(es):.4g}"
                  + (f"  (repeats {' '.join(f'{x:.3g}' for x in es)})" if len(es) > 1 else ""))
        # The metric is kettle compare's: check it once per kettle ladder.
        if method != "mitsuba":
            kept = [r for r in self.rows if r["case"] == case and r["method"] == method and r["file"]][-1]
            k = renderers.kettle_compare(os.path.join(cases.ROOT, kept["file"]), self.refs[(case, method)]["path"])
            mine = kept["relmse"]
            if k is not None and abs(k - mine) > 1e-3 * max(k, 1e-12) + 1e-9:
                print(f"  WARNING: relMSE {mine:.6g} here but kettle compare says {k:.6g}")

    def curve(self, case, method):
        """Per ladder level: (spp, mean seconds, mean and median relMSE over the repeats)."""
        out = []
        rows = [r for r in self.rows if r["case"] == case and r["method"] == method]
        for spp in sorted({r["spp"] for r in rows}):
            rr = [r for r in rows if r["spp"] == spp]
            out.append({"spp": spp, "seconds": float(np.mean([r["seconds"] for r in rr])),
                        "relmse": float(np.mean([r["relmse"] for r in rr])),
                        "relmse_median": float(np.median([r["relmse"] for r in rr]))})
        return out

    def run(self):
        a = self.a
        t_start = time.time()
        if a.nice:
            os.nice(a.nice)
        for case in a.cases:
            print(f"case {case}")
            # The brute force first: its final error is every method's target.
            for method in sorted(a.methods, key=lambda m: m != "brute"):
                self.reference(case, method)
            self.cross_references(case)
            for method in sorted(a.methods, key=lambda m: m != "brute"):
                self.run_ladder(case, method)
            self.write_outputs(time.time() - t_start)   # after every case: a killed run keeps its cases
        self.write_outputs(time.time() - t_start, final=True)

    def cross_references(self, case):
        """How far the converged images of the models differ (relMSE, second against first)."""
        self.cross = getattr(self, "cross", {})
        r = {m: self.refs[(case, m)]["image"] for m in self.a.methods}
        out = {}
        if "glint" in r and "brute" in r:
            out["glint_ref_vs_brute_ref"] = renderers.relmse(r["glint"], r["brute"])
        if "mitsuba" in r and "brute" in r:
            out["mitsuba_ref_vs_brute_ref"] = renderers.relmse(r["mitsuba"], r["brute"])
        if "mitsuba" in r and "glint" in r:
            out["glint_ref_vs_mitsuba_ref"] = renderers.relmse(r["glint"], r["mitsuba"])
        self.cross[case] = out
        for k, v in out.items():
            print(f"  {k}: relMSE {v:.4g}")

    # -- analysis ---------------------------------------------------------------------------------

    @staticmethod
    def time_to_reach(rows, target):
        """First time the curve reaches `target`, log-log interpolated between ladder points.
        Past the last point: extrapolated at relMSE ~ 1/t (flagged)."""
        pts = [(max(r["seconds"], 1e-3), r["relmse"]) for r in rows]   # kettle prints 10 ms steps
        for i, (t, e) in enumerate(pts):
            if e <= target:
                if i == 0:
                    return t, "at first point"
                t0, e0 = pts[i - 1]
                if e0 <= e or e0 <= 0 or e <= 0:
                    return t, ""
                f = (math.log(e0) - math.log(target)) / (math.log(e0) - math.log(e))
                return math.exp(math.log(t0) + f * (math.log(t) - math.log(t0))), ""
        t, e = pts[-1]
        return t * e / target, "extrapolated"

    @staticmethod
    def pooled_target(raw, floor, spp):
        """The brute force's expected relMSE at `spp`, from every one of its renders `raw`. With independent
        samples E[relMSE_N] = V / N + floor exactly, so each render's (relMSE - floor) N estimates V.
        Weighted by N (total squared error over total samples): under a point light the error is
        heavy-tailed at every level, and the renders with more samples have seen more of the rare bright
        paths that make up V. Steadier than the top level's mean of a few renders."""
        n = sum(r["spp"] for r in raw)
        v = sum((r["relmse"] - floor) * r["spp"] * r["spp"] for r in raw) / n
        return v / spp + floor

    @staticmethod
    def time_by_fit(rows, target, floor):
        """Cross-check of time_to_reach, robust to one noisy point: relMSE - floor = C / t fitted
        (geometric mean of C) over the top 4 ladder levels; None if they sit on the floor."""
        cs = [(r["relmse"] - floor) * max(r["seconds"], 1e-3) for r in rows[-4:] if r["relmse"] > 1.5 * floor]
        if not cs:
            return None
        return math.exp(float(np.mean(np.log(cs)))) / target

    def summary(self):
        out = []
        for case in self.a.cases:
            by = {m: self.curve(case, m) for m in self.a.methods}
            if not by.get("brute"):
                continue
            target = by["brute"][-1]["relmse"]
            t_brute = by["brute"][-1]["seconds"]
            s = {"case": case, "target": target, "brute_spp": by["brute"][-1]["spp"], "methods": {},
                 "cross": self.cross.get(case, {}),
                 "floors": {m: self.refs[(case, m)]["floor"] for m in self.a.methods if (case, m) in self.refs},
                 "ref_spp": {m: self.refs[(case, m)]["spp"] for m in self.a.methods if (case, m) in self.refs},
                 "ref_seconds": {m: self.refs[(case, m)]["seconds"] for m in self.a.methods if (case, m) in self.refs}}
            s["warnings"] = [f"{m}'s reference noise floor {fl:.2g} is above target/5: raise --ref-spp"
                             for m, fl in s["floors"].items() if fl > target / 5]
            for m, rows in by.items():
                if not rows:
                    continue
                t, note = (t_brute, "") if m == "brute" else self.time_to_reach(rows, target)
                fit = self.time_by_fit(rows, target, self.refs[(case, m)]["floor"])
                d = {"seconds_to_target": t, "note": note, "speedup_vs_brute": t_brute / t if t > 0 else float("inf"),
                     "seconds_to_target_fit": fit, "curve": rows}
                # By the medians of the repeats, target included: the brute force's error under a
                # point light is heavy-tailed (one render in eight can hold most of a level's mean).
                med = [r | {"relmse": r["relmse_median"]} for r in rows]
                target_med = by["brute"][-1]["relmse_median"]
                tm = t_brute if m == "brute" else self.time_to_reach(med, target_med)[0]
                d["seconds_to_target_median"] = tm
                d["speedup_vs_brute_median"] = t_brute / tm if tm > 0 else float("inf")
                s["target_median"] = target_med
                # By the pooled target (pooled_target): the glint's time to it against the brute
                # force's time at its top level, whose expected error it is.
                raw = [r for r in self.rows if r["case"] == case and r["method"] == "brute"]
                target_pool = self.pooled_target(raw, self.refs[(case, "brute")]["floor"], s["brute_spp"])
                tp = t_brute if m == "brute" else self.time_to_reach(rows, target_pool)[0]
                d["seconds_to_target_pooled"] = tp
                d["speedup_vs_brute_pooled"] = t_brute / tp if tp > 0 else float("inf")
                s["target_pooled"] = target_pool
                for thr in (0.01, 0.004):
                    tt, nn = self.time_to_reach(rows, thr)
                    d[f"seconds_to_{thr:g}"] = tt
                    d[f"note_{thr:g}"] = nn
                s["methods"][m] = d
            out.append(s)
        return out

    def machine(self):
        info = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "host": platform.node(),
                "cpus": os.cpu_count(), "loadavg_at_end": os.getloadavg(), "mitsuba_variant": self.mitsuba_variant,
                "resolution": [self.a.width, self.a.height], "ref_spp": self.a.ref, "max_spp": self.a.top,
                "glint_pixelsamples": self.a.glint_pixelsamples,
                "glint_footprint": self.a.glint_footprint, "repeats": self.a.repeats}
        try:
            import mitsuba
            info["mitsuba_version"] = mitsuba.__version__
        except Exception:  # noqa: BLE001
            pass
        try:
            d = subprocess.run([renderers.KETTLE, "devices"], capture_output=True, text=True).stdout.strip()
            info["kettle_devices"] = d
        except OSError:
            pass
        return info

    def write_outputs(self, elapsed, final=False):
        import csv
        a = self.a
        base = os.path.join(a.docs, a.name)
        if self.rows:
            with open(base + ".csv", "w", newline="") as f:
                w = csv.DictWriter(f, fieldnames=list(self.rows[0].keys()))
                w.writeheader()
                w.writerows(self.rows)
        summ = self.summary()
        info = self.machine() | {"elapsed_seconds": elapsed, "complete": final, "mitsuba_overheads": self.mi_overheads}
        with open(base + ".json", "w") as f:
            json.dump({"machine": info, "summary": summ}, f, indent=1)
        self.write_markdown(base + ".md", summ, info)
        self.plot(base + ".png", summ)
        if final:
            print(open(base + ".md").read())
            print(f"wrote {base}.csv, .png, .md, .json ({elapsed / 60:.1f} min)")

    def write_markdown(self, path, summ, info):
        L = [f"# Glints error vs time ({self.a.name})", "",
             f"{info['date']}, {info['host']}, {info['cpus']} CPUs, load average at the end "
             f"{' '.join(f'{x:.2f}' for x in info['loadavg_at_end'])}; {self.a.width}x{self.a.height}; "
             f"Mitsuba {info.get('mitsuba_version', '?')} variant {info['mitsuba_variant']}; "
             f"references {info['ref_spp']} spp; ladders to {info['max_spp']} spp; glint pixelsamples "
             f"{info['glint_pixelsamples']}; glint footprint {info.get('glint_footprint', 'full')}; repeats {info['repeats']} (up to 8 at cheap levels).", "",
             "Each method's relMSE (`kettle compare`'s) is against its own reference (so a footprint rule's "
             "own limit, e.g. pixel's Gaussian in place of the pixel filter, does not show). Target: kettle brute "
             "force's final error (its top spp). Time: kettle's own `render X s`; Mitsuba's mi.render "
             "without JIT compilation. Curves: the mean relMSE of the repeats at each spp. Time to the target: "
             "log-log interpolation at the first crossing ('extrapolated': not reached, extrapolated at relMSE ~ 1/t); "
             "'fit': relMSE - floor = C/t over the top 4 levels, a cross-check.", "",
             "| case | target relMSE | brute force | P-NDF glints | speedup | Mitsuba 3 | Mitsuba vs kettle brute |",
             "|---|---|---|---|---|---|---|"]
        for s in summ:
            m = s["methods"]

            def cell(k):
                if k not in m:
                    return "-"
                d = m[k]
                extra = [d["note"]] if d["note"] else []
                if k != "brute" and d["seconds_to_target_fit"] is not None:
                    extra.append(f"fit {d['seconds_to_target_fit']:.3g} s")
                return f"{d['seconds_to_target']:.3g} s" + (f" ({', '.join(extra)})" if extra else "")
            sp = f"{m['glint']['speedup_vs_brute']:.3g}x" if "glint" in m else "-"
            spm = f"{m['mitsuba']['speedup_vs_brute']:.3g}x" if "mitsuba" in m else "-"
            L.append(f"| {s['case']} | {s['target']:.3g} ({s['brute_spp']} spp) | {cell('brute')} | {cell('glint')} | "
                     f"{sp} | {cell('mitsuba')} | {spm} |")
        L += ["", "By the medians of the repeats (target: the brute force's median at its top spp): "
              + "; ".join(f"{s['case']} target {s['target_median']:.3g}, "
                          + ", ".join(f"{k} {d['seconds_to_target_median']:.3g} s"
                                      + (f" ({d['speedup_vs_brute_median']:.3g}x)" if k != "brute" else "")
                                      for k, d in s["methods"].items())
                          for s in summ if "target_median" in s) + "."]
        L += ["", "By the pooled target (the brute force's expected relMSE at its top spp estimated from all its "
              "renders: E[relMSE_N] = V/N + floor with independent samples, V from each render's (relMSE - floor) N, "
              "weighted by N): "
              + "; ".join(f"{s['case']} target {s['target_pooled']:.3g}, "
                          + ", ".join(f"{k} {d['seconds_to_target_pooled']:.3g} s"
                                      + (f" ({d['speedup_vs_brute_pooled']:.3g}x)" if k != "brute" else "")
                                      for k, d in s["methods"].items())
                          for s in summ if "target_pooled" in s) + "."]
        L += ["", "Time to relMSE 0.01 / 0.004 (each against its own reference):", "",
              "| case | " + " | ".join(self.a.methods) + " |", "|---|" + "---|" * len(self.a.methods)]
        for s in summ:
            cells = []
            for k in self.a.methods:
                d = s["methods"].get(k)
                if not d:
                    cells.append("-")
                    continue
                c = []
                for thr in ("0.01", "0.004"):
                    c.append(f"{d['seconds_to_' + thr]:.3g} s" + ("*" if d["note_" + thr] == "extrapolated" else ""))
                cells.append(" / ".join(c))
            L.append(f"| {s['case']} | " + " | ".join(cells) + " |")
        warn = [f"- {s['case']}: {w}" for s in summ for w in s.get("warnings", [])]
        if warn:
            L += ["", "Warnings:", ""] + warn
        L += ["", "(* extrapolated past the ladder.)", "",
              "References: converged-image differences between the models (relMSE, second as reference) and "
              "each reference's own noise floor (relMSE of its two halves / 4):", "",
              "| case | glint vs brute | Mitsuba vs kettle brute | floors | reference spp / seconds |", "|---|---|---|---|---|"]
        for s in summ:
            c = s["cross"]
            fl = ", ".join(f"{k} {v:.2g}" for k, v in s["floors"].items())
            rs = ", ".join(f"{k} {s['ref_spp'][k]} / {s['ref_seconds'][k]:.0f} s" for k in s["ref_spp"])
            L.append(f"| {s['case']} | {c.get('glint_ref_vs_brute_ref', float('nan')):.3g} | "
                     f"{c.get('mitsuba_ref_vs_brute_ref', float('nan')):.3g} | {fl} | {rs} |")
        if self.mi_overheads:
            L += ["", "Mitsuba's one-off costs, not in its curve: " + "; ".join(
                f"{c} scene load {v['scene_load_seconds']:.2f} s, first 1-spp render with JIT {v['first_render_with_jit_seconds']:.2f} s"
                for c, v in self.mi_overheads.items()) + ". Its per-render wall time with any JIT is in the CSV."]
        L.append("")
        with open(path, "w") as f:
            f.write("\n".join(L))

    def plot(self, path, summ):
        try:
            import matplotlib
            matplotlib.use("Agg")
            import matplotlib.pyplot as plt
        except ImportError:
            print("matplotlib missing: no chart")
            return
        cs = self.a.cases
        ncol = 2 if len(cs) > 1 else 1
        nrow = (len(cs) + ncol - 1) // ncol
        fig, axes = plt.subplots(nrow, ncol, figsize=(6.2 * ncol, 4.6 * nrow), squeeze=False)
        for ax, case in zip(axes.flat, cs):
            for m in self.a.methods:
                raw = [r for r in self.rows if r["case"] == case and r["method"] == m]
                rows = self.curve(case, m)
                if not rows:
                    continue
                if self.a.repeats > 1:
                    ax.loglog([max(r["seconds"], 1e-3) for r in raw], [r["relmse"] for r in raw], ".",
                              ms=2, color=COLORS[m], alpha=0.35)
                t = [max(r["seconds"], 1e-3) for r in rows]
                ax.loglog(t, [r["relmse"] for r in rows], "o-", ms=3, color=COLORS[m], label=LABELS[m])
                fl = self.refs.get((case, m), {}).get("floor")
                if fl:
                    ax.axhline(fl, color=COLORS[m], ls=":", lw=0.8)
            s = next((x for x in summ if x["case"] == case), None)
            if s:
                ax.axhline(s["target"], color="gray", ls="--", lw=0.8, label="brute force's final error")
                g = s["methods"].get("glint")
                if g:
                    ax.set_title(f"{case}: glints reach it {g['speedup_vs_brute']:.3g}x sooner")
                else:
                    ax.set_title(case)
            else:
                ax.set_title(case)
            ax.set_xlabel("render time (s, renderer's own clock)")
            ax.set_ylabel("relMSE vs own reference")
            ax.grid(True, which="both", alpha=0.3)
        for ax in list(axes.flat)[len(cs):]:
            ax.axis("off")
        axes.flat[0].legend(fontsize=7)
        fig.suptitle(f"Glints error vs time, {self.a.width}x{self.a.height}, {os.cpu_count()} CPUs "
                     f"(dotted: each reference's noise floor)", fontsize=10)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        plt.close(fig)


def reanalyse(a):
    """The tables and chart again from an earlier run's NAME.csv and NAME.json (its machine record kept)."""
    import csv
    base = os.path.join(a.docs, a.name)
    old = json.load(open(base + ".json"))
    b = Bench(a)
    for r in csv.DictReader(open(base + ".csv")):
        for k in ("spp", "repeat", "seed", "ref_spp", "width", "height"):
            r[k] = int(r[k])
        for k in ("seconds", "wall_seconds", "relmse", "ref_floor"):
            r[k] = float(r[k]) if r[k] else None
        b.rows.append(r)
    b.cross = {}
    for s in old["summary"]:
        b.cross[s["case"]] = s["cross"]
        for m in s["floors"]:
            b.refs[(s["case"], m)] = {"floor": s["floors"][m], "spp": s["ref_spp"][m], "seconds": s["ref_seconds"][m]}
    a.cases = [s["case"] for s in old["summary"]]
    info = old["machine"]
    a.width, a.height = info["resolution"]
    summ = b.summary()
    with open(base + ".json", "w") as f:
        json.dump({"machine": info, "summary": summ}, f, indent=1)
    b.write_markdown(base + ".md", summ, info)
    b.plot(base + ".png", summ)
    print(open(base + ".md").read())


def main(argv=None):
    a = parse_args(argv)
    if a.reanalyse:
        return reanalyse(a)
    print(f"glints error vs time: {a.width}x{a.height}, cases {a.cases}, methods {a.methods}, "
          f"references {a.ref}, ladders to {a.top}; work {a.work}")
    Bench(a).run()


if __name__ == "__main__":
    main()
