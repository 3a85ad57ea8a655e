#!/usr/bin/env python3
"""Participating media: error vs render time of kettle's --media-sampling delta / equiangular / mis,
with Blender 3.4 Cycles (DISTANCE / EQUIANGULAR / MULTIPLE_IMPORTANCE) as the peer on the plume with
a point light inside it (single scattering), and the biased ray marcher's bias vs step size.

    python3 -m venv --system-site-packages build/media-venv    # /usr/bin/python3: OpenImageIO
    build/media-venv/bin/pip install matplotlib numpy
    build/media-venv/bin/python bench/media/error_vs_time.py --smoke   # a few minutes
    build/media-venv/bin/python bench/media/error_vs_time.py           # the full run (~25 min, 2 cores)

Everything is interleaved in one run: at each spp level and repeat, every technique of every
renderer renders once before the next repeat, so machine noise hits them alike. Each technique of a
case is measured against the same converged reference (kettle mis at --ref-spp, two halves with
seeds 1 and 2; a quarter of the halves' relMSE is the reference's own noise floor); Cycles against
its own (MULTIPLE_IMPORTANCE, two halves). relMSE = mean((x - ref)^2 / (ref^2 + 0.01)) as `kettle
compare`. Time: kettle's own "render X s" clock; Cycles' own "Render time (without
synchronization)" (its log with --debug-cycles), which excludes Blender startup and scene sync.
Outputs docs/media/NAME.{csv,json,md,png} (+ NAME-march.png, NAME-cycles.png); renders in --work.
"""
import argparse
import datetime
import json
import math
import os
import platform
import re
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import numpy as np  # noqa: E402

import cases  # noqa: E402
import exr  # noqa: E402

ROOT = cases.ROOT
TECHS = ("delta", "equiangular", "mis")
CYCLES_TECHS = {"cycles-distance": "DISTANCE", "cycles-equiangular": "EQUIANGULAR",
                "cycles-mis": "MULTIPLE_IMPORTANCE"}
COLORS = {"delta": "tab:blue", "equiangular": "tab:orange", "mis": "tab:red",
          "cycles-distance": "tab:cyan", "cycles-equiangular": "gold", "cycles-mis": "tab:pink"}
PEER_CASE = "plume-inside-ss"


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--kettle", default="/tmp/build-bench/kettle")
    p.add_argument("--blender", default="blender")
    p.add_argument("--cases", default=",".join(cases.CASES))
    p.add_argument("--width", type=int, default=cases.WIDTH)
    p.add_argument("--height", type=int, default=cases.HEIGHT)
    p.add_argument("--max-spp", type=int, default=256, help="top of kettle's ladders")
    p.add_argument("--ref-spp", type=int, default=2048, help="spp of each reference half (kettle mis)")
    p.add_argument("--cycles-max-spp", type=int, help="top of Cycles' ladders (default --max-spp)")
    p.add_argument("--cycles-ref-spp", type=int, help="spp of each Cycles reference half (default --ref-spp / 2: Cycles is slower per sample)")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--no-cycles", action="store_true")
    p.add_argument("--no-march", action="store_true")
    p.add_argument("--march-steps", default="2,1,0.5,0.25")
    p.add_argument("--march-spp", type=int, help="spp of each march render (default --ref-spp / 4)")
    p.add_argument("--name", default="error_vs_time")
    p.add_argument("--work", help="default /tmp/bench-media/NAME")
    p.add_argument("--docs", default=os.path.join(ROOT, "docs", "media"))
    p.add_argument("--smoke", action="store_true", help="60x80, ladders to 32, references 2 x 512, 2 repeats")
    p.add_argument("--reanalyse", action="store_true",
                   help="render nothing: re-read --docs/NAME.{csv,json} of an earlier run and rewrite its tables and charts")
    a = p.parse_args(argv)
    if a.smoke:
        a.width, a.height, a.max_spp, a.ref_spp, a.repeats = 60, 80, 32, 512, 2
        a.name = "smoke" if a.name == "error_vs_time" else a.name
    a.cycles_max_spp = a.cycles_max_spp or a.max_spp
    a.cycles_ref_spp = a.cycles_ref_spp or max(2, a.ref_spp // 2)
    a.march_spp = a.march_spp or max(2, a.ref_spp // 4)
    a.cases = [c for c in a.cases.split(",") if c]
    a.work = a.work or os.path.join("/tmp", "bench-media", a.name)
    return a


def ladder(top):
    out, s = [], 1
    while s <= top:
        out.append(s)
        s *= 2
    return out


RENDER_RE = re.compile(r"render ([0-9.]+) s")


def kettle_render(a, scene, tech, spp, seed, out, extra=()):
    cmd = [a.kettle, "render", scene, "--spp", str(spp), "--seed", str(seed), "-q", "-o", out,
           "--media-sampling", tech, *extra]
    env = dict(os.environ)
    env.pop("KETTLE_CL_DIR", None)
    r = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if r.returncode != 0:
        raise RuntimeError(" ".join(cmd) + "\n" + r.stderr)
    m = RENDER_RE.findall(r.stderr)
    if not m:
        raise RuntimeError("no render time in kettle's output:\n" + r.stderr)
    return float(m[-1])


class Cycles:
    """A Blender process that keeps the scene and renders on request (cycles_server.py)."""

    def __init__(self, a, desc_path, log_path):
        self.log = open(log_path, "w")
        cmd = [a.blender, "-b", "--factory-startup", "--python-exit-code", "1", "--debug-cycles",
               "-P", os.path.join(HERE, "cycles_server.py"), "--", desc_path]
        self.p = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                  text=True, bufsize=1)
        self.version = self._wait()["blender"]

    def _wait(self):
        render_time = None
        for line in self.p.stdout:
            self.log.write(line)
            m = re.search(r"Render time \(without synchronization\): ([0-9.e+-]+)", line)
            if m:
                render_time = float(m.group(1))
            if line.startswith("@@CYCLES "):
                d = json.loads(line[9:])
                if "error" in d:
                    raise RuntimeError(d["error"])
                d["render_time"] = render_time
                return d
        raise RuntimeError("Blender exited; see " + self.log.name)

    def render(self, method, spp, seed, out):
        self.p.stdin.write(f"render {spp} {seed} {method} {out}\n")
        self.p.stdin.flush()
        d = self._wait()
        if d["render_time"] is None:
            raise RuntimeError("no Cycles render time in the log")
        return d["render_time"], d["wall"]

    def close(self):
        try:
            self.p.stdin.write("quit\n")
            self.p.stdin.flush()
            self.p.wait(timeout=60)
        finally:
            self.log.close()


def cycles_desc(a):
    return {"kind": "plume", "vdb": cases.VDB, "sigma_s": cases.SIGMA_S, "sigma_a": cases.SIGMA_A, "g": cases.G,
            "bounces": 0, "width": a.width, "height": a.height, "fov": cases.FOV, "eye": list(cases.EYE),
            "target": list(cases.TARGET), "threads": 2,
            # Cycles puts OpenVDB voxel i at (i + 1/2) / 32, half a voxel off OpenVDB's (and kettle's) i / 32:
            # moving the object by -1/64 makes the two converged images agree to the noise (README).
            "offset": [-1.0 / 64.0] * 3,
            # radiant intensity I W/sr <-> Cycles point lamp power 4 pi I W (checked: calibrate.py)
            "lights": [{"position": list(cases.LIGHT_INSIDE), "watts": 4.0 * math.pi * cases.I_INSIDE}]}


def read_cycles(path):
    # Cycles' camera is right-handed, pbrt's LookAt left-handed: the same view, mirrored in x.
    return exr.read_rgb(path)[:, ::-1, :]


def reanalyse(a):
    """The tables and charts again from an earlier run's CSV and JSON (its settings, not argv's)."""
    base = os.path.join(a.docs, a.name)
    meta = json.load(open(base + ".json"))
    for k, v in meta["args"].items():
        if k not in ("docs", "name", "reanalyse"):
            setattr(a, k, v)
    import csv
    rows = []
    for r in csv.DictReader(open(base + ".csv")):
        r["spp"], r["seed"] = int(r["spp"]), int(r["seed"])
        r["time_s"], r["relmse"] = float(r["time_s"]), float(r["relmse"])
        r["relmae"] = float(r["relmae"]) if r.get("relmae") else None
        r["wall_s"] = float(r["wall_s"]) if r["wall_s"] else None
        rows.append(r)
    floors = {c: v["ref_floor"] for c, v in meta["cases"].items()}
    if "cycles" in meta and "ref_floor" in meta["cycles"]:
        floors["cycles"] = meta["cycles"]["ref_floor"]
    write_outputs(a, rows, meta, analyse(rows, a, floors, meta), floors)


def main(argv=None):
    a = parse_args(argv)
    if a.reanalyse:
        return reanalyse(a)
    os.makedirs(a.work, exist_ok=True)
    os.makedirs(a.docs, exist_ok=True)
    scenes = cases.write_all(a.width, a.height, a.cases)
    t_start = time.time()
    rows = []
    meta = {"date": datetime.datetime.now().isoformat(timespec="seconds"), "args": vars(a).copy(),
            "machine": cpu_model(), "nproc": os.cpu_count(), "kettle_git": git_rev(), "cases": {}}
    use_cycles = (not a.no_cycles) and PEER_CASE in a.cases

    cyc = None
    if use_cycles:
        dp = os.path.join(a.work, "cycles-plume.json")
        json.dump(cycles_desc(a), open(dp, "w"), indent=1)
        cyc = Cycles(a, dp, os.path.join(a.work, "cycles.log"))
        meta["cycles"] = {"blender": cyc.version}

    # 1. References (kettle mis; Cycles MIS for the peer case), two halves each.
    refs, floors = {}, {}
    for c in a.cases:
        halves = []
        for s in (1, 2):
            out = os.path.join(a.work, f"ref-{c}-{s}.exr")
            t = kettle_render(a, scenes[c], "mis", a.ref_spp, s, out)
            halves.append(exr.read_rgb(out))
            print(f"reference {c} half {s}: {a.ref_spp} spp, {t:.2f} s", flush=True)
        refs[c] = 0.5 * (halves[0] + halves[1])
        floors[c] = exr.relmse(halves[0], halves[1]) / 4.0
        exr.write_rgb(os.path.join(a.work, f"ref-{c}.exr"), refs[c])
        meta["cases"][c] = {"ref_floor": floors[c], "ref_mean": float(refs[c].mean())}
    if cyc:
        halves = []
        for s in (1, 2):
            out = os.path.join(a.work, f"ref-cycles-{s}.exr")
            t, w = cyc.render("MULTIPLE_IMPORTANCE", a.cycles_ref_spp, s, out)
            halves.append(read_cycles(out))
            print(f"Cycles reference half {s}: {a.cycles_ref_spp} spp, {t:.2f} s", flush=True)
        refs["cycles"] = 0.5 * (halves[0] + halves[1])
        floors["cycles"] = exr.relmse(halves[0], halves[1]) / 4.0
        exr.write_rgb(os.path.join(a.work, "ref-cycles.exr"), refs["cycles"])
        kref = refs[PEER_CASE]
        cref = refs["cycles"]
        meta["cycles"].update({
            "ref_floor": floors["cycles"],
            "relmse_cycles_vs_kettle": exr.relmse(cref, kref),
            "relmse_kettle_vs_cycles": exr.relmse(kref, cref),
            "mean_kettle": float(kref.mean()), "mean_cycles": float(cref.mean()),
            "median_ratio_where_ref_gt_0.01": float(np.median((cref / np.maximum(kref, 1e-9))[kref > 0.01])),
            "mean_kettle_excluding_top1pct": trimmed_mean(kref, kref), "mean_cycles_excluding_top1pct": trimmed_mean(cref, kref),
        })
        print("Cycles vs kettle converged:", json.dumps(meta["cycles"]), flush=True)

    # 2. Ladders, interleaved: per level, per repeat, every (case, technique) once.
    klevels = ladder(a.max_spp)
    clevels = ladder(a.cycles_max_spp)
    tmp = os.path.join(a.work, "ladder.exr")
    for li, spp_c in enumerate(clevels):
        for rep in range(a.repeats):
            seed = 1000 + 100 * rep + li
            jobs = []
            if li < len(klevels):
                for c in a.cases:
                    for k, tech in enumerate(TECHS):
                        jobs.append((c, tech, klevels[li]))
            if cyc:
                for tech in CYCLES_TECHS:
                    jobs.append((PEER_CASE, tech, spp_c))
            # rotate the order per repeat so no technique always runs first
            r = (rep + li) % max(1, len(jobs))
            jobs = jobs[r:] + jobs[:r]
            for c, tech, spp in jobs:
                if tech in CYCLES_TECHS:
                    t, wall = cyc.render(CYCLES_TECHS[tech], spp, seed, tmp)
                    img, ref, renderer = read_cycles(tmp), refs["cycles"], "cycles"
                else:
                    t = kettle_render(a, scenes[c], tech, spp, seed, tmp)
                    wall = None
                    img, ref, renderer = exr.read_rgb(tmp), refs[c], "kettle"
                rows.append({"case": c, "renderer": renderer, "technique": tech, "spp": spp, "seed": seed,
                             "time_s": t, "wall_s": wall, "relmse": exr.relmse(img, ref),
                             "relmae": exr.relmae(img, ref)})
        print(f"level {li}: kettle {klevels[li] if li < len(klevels) else '-'} spp, Cycles {spp_c if cyc else '-'}"
              f" spp, elapsed {time.time() - t_start:.0f} s", flush=True)
    if cyc:
        cyc.close()

    # 3. The ray marcher's bias vs step (if kettle has it).
    march = None
    if not a.no_march and has_march(a) and PEER_CASE in a.cases:
        march = []
        steps = [float(s) for s in a.march_steps.split(",")]
        ref = refs[PEER_CASE]
        for rep in range(2):
            for st in steps + ["unbiased"]:   # interleaved, the unbiased mis as the control
                out = os.path.join(a.work, "march.exr")
                seed = 5000 + rep
                if st == "unbiased":
                    t = kettle_render(a, scenes[PEER_CASE], "mis", a.march_spp, seed, out)
                else:
                    t = kettle_render(a, scenes[PEER_CASE], "march", a.march_spp, seed, out, ["--march-step", str(st)])
                img = exr.read_rgb(out)
                d = img - ref
                lum = ref.mean(axis=2)
                bulk = lum <= np.quantile(lum, 0.99)     # without the 1% brightest pixels (round the light)
                db = d[bulk]
                march.append({"step": st, "rep": rep, "spp": a.march_spp, "time_s": t,
                              "mean_diff": float(d.mean()), "rel_mean_diff": float(d.mean() / ref.mean()),
                              "rel_mean_diff_bulk": float(db.mean() / ref[bulk].mean()),
                              "rel_stderr_bulk": float(db.std() / math.sqrt(db.size) / ref[bulk].mean()),
                              "relmse": exr.relmse(img, ref),
                              "stderr_mean_diff": float(d.std() / math.sqrt(d.size))})
                print("march", march[-1], flush=True)
        meta["march"] = march

    meta["elapsed_s"] = time.time() - t_start
    summary = analyse(rows, a, floors, meta)
    write_outputs(a, rows, meta, summary, floors)


def trimmed_mean(img, ref):
    lum = ref.mean(axis=2)
    keep = lum <= np.quantile(lum, 0.99)
    return float(img[keep].mean())


def has_march(a):
    r = subprocess.run([a.kettle, "render", "--help"], capture_output=True, text=True)
    return "march" in r.stdout


def cpu_model():
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        for line in out.splitlines():
            if line.startswith("Model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


def git_rev():
    r = subprocess.run(["git", "-C", ROOT, "describe", "--always", "--dirty"], capture_output=True, text=True)
    return r.stdout.strip()


def curve(rows, case, tech, stat=np.mean, metric="relmse"):
    """Mean time and error (`metric`, mean over the repeats, or `stat`) per spp level."""
    by = {}
    for r in rows:
        if r["case"] == case and r["technique"] == tech:
            by.setdefault(r["spp"], []).append(r)
    spp = sorted(by)
    t = np.array([np.mean([r["time_s"] for r in by[s]]) for s in spp])
    e = np.array([stat([r[metric] for r in by[s]]) for s in spp])
    return np.array(spp), t, e


# How each metric falls with time for a finite-variance estimator: error^POWER ~ C / t.
POWER = {"relmse": 1.0, "relmae": 2.0}


def time_to(t, e, target, power=1.0):
    """Time at which the curve (of means or medians) first reaches `target` (log-log interpolation); outside the
    measured range, extrapolated with error^power ~ 1/t from the nearest end. Returns (time, how)."""
    if len(t) == 0:
        return None, "none"
    if e[0] <= target:
        return float(t[0] * (e[0] / target) ** power), "extrapolated below the first level"
    for i in range(1, len(e)):
        if e[i] <= target:
            lt0, lt1, le0, le1 = map(math.log, (max(t[i - 1], 1e-3), max(t[i], 1e-3), e[i - 1], e[i]))
            f = (math.log(target) - le0) / (le1 - le0)
            return float(math.exp(lt0 + f * (lt1 - lt0))), "interpolated"
    return float(t[-1] * (e[-1] / target) ** power), "extrapolated beyond the last level"


def efficiency(t, e, n=3, power=1.0):
    """C of error^power ~ C / t, from the top n levels (median of e^power * t)."""
    return float(np.median((e ** power * t)[-n:]))


# The summaries by two statistics of each level's repeats. The mean is relMSE's expectation, but
# with a point light inside a scattering medium every collision estimator's variance is infinite
# (next-event estimation at a collision r from the light weighs 1 / r^2): a level's mean over a
# few repeats then swings by orders of magnitude with the one render that drew a collision near the
# light (delta tracking at 128 spp in run 12: 0.68, 1.7, 578). The median over the repeats is the
# error a render typically has; it is kinder to the heavier-tailed technique. The third summary is
# by relMAE, mean over the repeats: where the variance is infinite but the mean finite, the absolute
# error still has a finite expectation, so its mean over repeats settles where relMSE's cannot.
# (Delta tracking's relMAE then falls slower than t^-1/2: a sum of N draws with tail P(X > x) ~
# x^-1.5 strays from its mean by ~ N^(2/3), so the error of the average falls like N^-1/3.)

def analyse_stat(rows, a, floors, stat, metric="relmse"):
    summary = {}
    power = POWER[metric]
    for c in a.cases:
        techs = list(TECHS) + (list(CYCLES_TECHS) if c == PEER_CASE and any(r["renderer"] == "cycles" for r in rows) else [])
        _, td, ed = curve(rows, c, "delta", stat, metric)
        target = float(ed[-1])
        s = {"metric": metric, "target_relmse": target, "ref_floor": floors[c] if metric == "relmse" else None,
             "techniques": {}}
        for tech in techs:
            spp, t, e = curve(rows, c, tech, stat, metric)
            tt, how = time_to(t, e, target, power)
            if tech == "delta":
                tt, how = float(t[-1]), "its final level (the target's definition)"
            C = efficiency(t, e, power=power)
            s["techniques"][tech] = {"time_to_target_s": tt, "how": how, "C_fit": C,
                                     "time_to_target_fit_s": C / target ** power,
                                     "final_spp": int(spp[-1]), "final_time_s": float(t[-1]),
                                     "final_relmse": float(e[-1])}
        T = s["techniques"]
        best_single = min(T["delta"]["C_fit"], T["equiangular"]["C_fit"])
        s["mis_over_best_single_fit"] = T["mis"]["C_fit"] / best_single
        best_single_i = min(T["delta"]["time_to_target_s"], T["equiangular"]["time_to_target_s"])
        s["mis_over_best_single_interp"] = T["mis"]["time_to_target_s"] / best_single_i
        s["delta_over_mis_fit"] = T["delta"]["C_fit"] / T["mis"]["C_fit"]
        s["delta_over_mis_interp"] = T["delta"]["time_to_target_s"] / T["mis"]["time_to_target_s"]
        if "cycles-mis" in T and metric == "relmse":
            kb = min(T[x]["C_fit"] for x in TECHS)
            cb = min(T[x]["C_fit"] for x in CYCLES_TECHS)
            s["kettle_best_over_cycles_best_equal_time_relmse"] = kb / cb
            s["cycles_ref_floor"] = floors.get("cycles")
        summary[c] = s
    return summary


def analyse(rows, a, floors, meta):
    """The mean's summary, with the median's under each case's "median" and relMAE's under "relmae"."""
    summary = analyse_stat(rows, a, floors, np.mean)
    by_median = analyse_stat(rows, a, floors, np.median)
    has_mae = all(r.get("relmae") is not None for r in rows)
    by_mae = analyse_stat(rows, a, floors, np.mean, "relmae") if has_mae else {}
    for c in summary:
        summary[c]["median"] = by_median[c]
        if c in by_mae:
            summary[c]["relmae"] = by_mae[c]
    return summary


def fmt(x, d=3):
    return "-" if x is None else (f"{x:.{d}g}")


def write_outputs(a, rows, meta, summary, floors):
    import csv
    base = os.path.join(a.docs, a.name)
    with open(base + ".csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    meta["summary"] = summary
    with open(base + ".json", "w") as f:
        json.dump(meta, f, indent=1)
    # tables
    L = [f"# Media error vs time ({a.name})", "",
         f"{meta['date']}, {meta['machine']} ({meta['nproc']} cores), kettle {meta['kettle_git']}, "
         f"{a.width}x{a.height}, kettle ladders 1..{a.max_spp} spp, {a.repeats} repeats, references 2 x {a.ref_spp} spp"
         + (f"; Cycles ({meta['cycles']['blender']}) ladders 1..{a.cycles_max_spp}, reference 2 x {a.cycles_ref_spp}" if "cycles" in meta else "")
         + f"; run took {meta['elapsed_s'] / 60:.1f} min.", ""]
    for c, s in summary.items():
        L += [f"## {c}", "",
              f"Target: delta's final relMSE {fmt(s['target_relmse'])} (reference noise floor {fmt(s['ref_floor'])}).", "",
              "| technique | time to target, interpolated (s) | how | time to target, C/t fit (s) | final spp | final time (s) | final relMSE |",
              "|---|---|---|---|---|---|---|"]
        for tech, v in s["techniques"].items():
            L.append(f"| {tech} | {fmt(v['time_to_target_s'])} | {v['how']} | {fmt(v['time_to_target_fit_s'])} | "
                     f"{v['final_spp']} | {fmt(v['final_time_s'])} | {fmt(v['final_relmse'])} |")
        stats = [("mean", s), ("median", s["median"])] + ([("relMAE mean (fits: relMAE^2 ~ C/t, which delta tracking's relMAE does not follow)", s["relmae"])] if "relmae" in s else [])
        for name, v in stats:
            L += ["", f"By the {name} of the repeats (target {fmt(v['target_relmse'])}): delta / mis time to target {fmt(v['delta_over_mis_interp'])} "
                  f"(interpolated), {fmt(v['delta_over_mis_fit'])} (fit); mis / best single technique "
                  f"{fmt(v['mis_over_best_single_interp'])} (interpolated), {fmt(v['mis_over_best_single_fit'])} (fit)."]
        if "kettle_best_over_cycles_best_equal_time_relmse" in s:
            L += ["", f"kettle's best / Cycles' best relMSE at equal time (C/t fits): "
                  f"{fmt(s['kettle_best_over_cycles_best_equal_time_relmse'])} by the mean, "
                  f"{fmt(s['median']['kettle_best_over_cycles_best_equal_time_relmse'])} by the median "
                  f"(Cycles reference floor {fmt(s['cycles_ref_floor'])})."]
        L.append("")
    if "cycles" in meta:
        L += ["## Cycles' and kettle's converged images", "", "```", json.dumps({k: v for k, v in meta["cycles"].items()}, indent=1), "```", ""]
    if meta.get("march"):
        L += ["## Ray marcher (biased) on plume-inside-ss", "",
              "Bias = (mean of the render - mean of the reference) / mean of the reference; 'bulk': without the 1% "
              "brightest reference pixels (round the light), whose noise swamps the whole-image mean.", "",
              "| step (voxels) | rep | spp | time (s) | bias, whole image | bias, bulk | bulk std. error | relMSE |",
              "|---|---|---|---|---|---|---|---|"]
        for m in meta["march"]:
            L.append(f"| {m['step']} | {m['rep']} | {m['spp']} | {m['time_s']:.2f} | {m['rel_mean_diff']:+.4f} | "
                     f"{m['rel_mean_diff_bulk']:+.4f} | {m['rel_stderr_bulk']:.4f} | {fmt(m['relmse'])} |")
        L.append("")
    open(base + ".md", "w").write("\n".join(L))
    plot(a, rows, summary, floors, meta, base)
    print("\n".join(L))


def plot(a, rows, summary, floors, meta, base):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    titles = {"plume-inside-ss": "plume, point light inside, single scattering",
              "plume-inside-ms": "plume, point light inside, maxdepth 8",
              "fog-box": "homogeneous fog box, point light inside",
              "plume-far": "plume, far point light only",
              "plume-env": "plume, constant environment only"}
    n = len(a.cases)
    metrics = ["relmse"] + (["relmae"] if "relmae" in summary[a.cases[0]] else [])
    fig, axes = plt.subplots(len(metrics), n, figsize=(4.2 * n, 4.0 * len(metrics)), squeeze=False)
    for row, metric in zip(axes, metrics):
        for ax, c in zip(row, a.cases):
            s = summary[c] if metric == "relmse" else summary[c]["relmae"]
            for tech in TECHS:
                spp, t, e = curve(rows, c, tech, metric=metric)
                ax.loglog(t, e, "o-", color=COLORS[tech], label=f"kettle {tech}", ms=3)
            if metric == "relmse":
                ax.axhline(floors[c], color="gray", ls=":", lw=1, label="reference noise")
            ax.axhline(s["target_relmse"], color="tab:blue", ls="--", lw=0.7, alpha=0.5, label="delta's final error")
            ax.set_title(titles.get(c, c), fontsize=9)
            ax.set_xlabel("kettle render time (s)")
            ax.grid(True, which="both", alpha=0.3)
        row[0].set_ylabel(("relMSE" if metric == "relmse" else "relMAE") + " vs converged reference, mean of repeats")
    axes[0][0].legend(fontsize=7)
    fig.suptitle(f"kettle media sampling, error vs time, {a.width}x{a.height}, {meta['machine']}, 2 cores, interleaved", fontsize=9)
    fig.tight_layout()
    fig.savefig(base + ".png", dpi=110)
    plt.close(fig)
    if "cycles" in meta:
        fig, ax = plt.subplots(figsize=(5.5, 4.2))
        for tech in list(TECHS) + list(CYCLES_TECHS):
            spp, t, e = curve(rows, PEER_CASE, tech)
            lab = f"kettle {tech}" if tech in TECHS else f"Cycles {CYCLES_TECHS[tech]}"
            ax.loglog(t, e, ("o-" if tech in TECHS else "s--"), color=COLORS[tech], label=lab, ms=3)
        ax.axhline(floors[PEER_CASE], color="gray", ls=":", lw=1, label="kettle ref. noise")
        ax.axhline(floors["cycles"], color="tab:pink", ls=":", lw=1, label="Cycles ref. noise")
        ax.set_xlabel("render time (s), each renderer's own clock, 2 threads")
        ax.set_ylabel("relMSE, each against its own reference")
        ax.set_title(f"plume, point light inside, single scattering: kettle vs Blender {meta['cycles']['blender']} Cycles", fontsize=8)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(base + "-cycles.png", dpi=110)
        plt.close(fig)
    if meta.get("march"):
        fig, (a1, a2) = plt.subplots(1, 2, figsize=(8.5, 3.6))
        ms = [m for m in meta["march"] if m["step"] != "unbiased"]
        steps = sorted(set(m["step"] for m in ms))
        b = [np.mean([m["rel_mean_diff_bulk"] for m in ms if m["step"] == s]) for s in steps]
        t = [np.mean([m["time_s"] for m in ms if m["step"] == s]) for s in steps]
        ub = [m for m in meta["march"] if m["step"] == "unbiased"]
        refm = meta["cases"][PEER_CASE]["ref_mean"]
        se = np.mean([m["rel_stderr_bulk"] for m in ms]) / math.sqrt(len(set(m["rep"] for m in ms)))
        a1.loglog(steps, np.abs(b), "o-", label="|mean(march) - mean(ref)| / mean(ref), bulk")
        a1.axhline(abs(np.mean([m["rel_mean_diff_bulk"] for m in ub])), color="tab:red", ls="--", label="same for unbiased mis (control)")
        a1.axhline(se, color="gray", ls=":", label="std. error of the mean over repeats")
        for s_, b_ in zip(steps, b):
            a1.annotate(f"{b_:+.2%}", (s_, abs(b_)), fontsize=7)
        a1.set_xlabel("march step (voxels)")
        a1.set_ylabel("relative bias of the image mean")
        a1.legend(fontsize=6)
        a1.grid(True, which="both", alpha=0.3)
        a2.plot(steps, t, "o-", label="march")
        a2.axhline(np.mean([m["time_s"] for m in ub]), color="tab:red", ls="--", label="unbiased mis (delta tracking + equi-angular)")
        a2.set_xscale("log")
        a2.set_xlabel("march step (voxels)")
        a2.set_ylabel(f"render time (s) at {ms[0]['spp']} spp")
        a2.legend(fontsize=6)
        a2.grid(True, which="both", alpha=0.3)
        fig.suptitle("biased ray marcher (--media-sampling march) on the plume, single scattering", fontsize=9)
        fig.tight_layout()
        fig.savefig(base + "-march.png", dpi=110)
        plt.close(fig)


if __name__ == "__main__":
    main()
