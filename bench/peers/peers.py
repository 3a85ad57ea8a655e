"""kettle vs Mitsuba 3 on the same cores: equal-time efficiency 1 / (relMSE x seconds) per scene.

Run under the Mitsuba venv (bench/peers/run.sh sets it up):
    build/mitsuba-venv/bin/python bench/peers/peers.py [--quick] [--scenes cornell,metals,glass,million]

Per scene (bench/peers/peer_scenes.py writes both renderers' versions from one table):
1. a converged reference per renderer, as two halves with different seeds; a quarter of the halves'
   relMSE is the reference's own error (its "floor");
2. the agreement check: kettle's reference against Mitsuba's (relMSE, and over 8x8-pixel block means,
   each divided by what the two floors predict: ~1 = same image within noise; per-channel mean
   difference in standard errors), with a negative control (Mitsuba's image not mirrored);
3. a ladder of spp levels, each rendered --repeats times, kettle and Mitsuba interleaved (kettle
   level, Mitsuba level, next level, ..., then the next repeat); relMSE against the renderer's own
   reference less that reference's floor; seconds by each renderer's clock (kettle's `render X s`,
   Mitsuba's render wall time less drjit's JIT compile time, after a warm-up render);
4. efficiency 1 / (relMSE x seconds) per level and renderer; the ratio kettle / Mitsuba at equal spp
   (relMSE x seconds is spp-independent once converging as 1/spp, so this is the equal-time ratio);
   the headline is the top level's ratio, with the other levels beside it.
Outputs: docs/peers/NAME.csv (every render), NAME-summary.csv, NAME.png, NAME-refs.png, NAME.md;
renders in build/peers/NAME/.
"""
import argparse
import csv
import datetime
import json
import os
import platform
import subprocess
import sys
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import peer_scenes as P   # noqa: E402  (puts bench/glints-peer on sys.path)
import renderers as R     # noqa: E402  bench/glints-peer/renderers.py: Mitsuba import, EXR I/O, kettle runner

ROOT = P.ROOT


def log(*a):
    print(time.strftime("%H:%M:%S"), *a, flush=True)


def relmse(x, ref):
    return R.relmse(x, ref)


def blocks(img, b=8):
    h, w = (img.shape[0] // b) * b, (img.shape[1] // b) * b
    return img[:h, :w].reshape(h // b, b, w // b, b, 3).mean(axis=(1, 3))


class Mitsuba:
    """One scene loaded once; render() -> (image in kettle's orientation, seconds less JIT, wall)."""

    def __init__(self, scene, width, height, mesh_dir, chunk, samplers):
        self.mi = R.mitsuba()
        import drjit as dr
        self.dr = dr
        self.llvm = self.mi.variant().startswith("llvm")
        t0 = time.perf_counter()
        self.scene = self.mi.load_dict(P.mitsuba_dict(scene, width, height, mesh_dir, samplers))
        self.load_seconds = time.perf_counter() - t0
        self.chunk = chunk
        if self.llvm:
            dr.set_flag(dr.JitFlag.KernelHistory, True)
        t0 = time.perf_counter()
        self.render(4, 999999, flip=False)   # warm-up: the kernel is compiled (and cached) here
        self.warmup_seconds = time.perf_counter() - t0

    def _jit_seconds(self):
        if not self.llvm:
            return 0.0
        s = 0.0
        for h in self.dr.kernel_history():   # returns and clears the history
            s += float(h.get("codegen_time", 0.0)) + float(h.get("backend_time", 0.0))
        return s / 1000.0

    def render(self, spp, seed, flip=True):
        mi = self.mi
        self._jit_seconds()
        acc, done, k = None, 0, 0
        t0 = time.perf_counter()
        while done < spp:
            n = min(self.chunk, spp - done)
            a = np.array(mi.render(self.scene, spp=n, seed=(seed * 7919 + k) % 2**32), dtype=np.float64)[..., :3]
            acc = a * n if acc is None else acc + a * n
            done += n
            k += 1
        wall = time.perf_counter() - t0
        jit = self._jit_seconds()
        img = (acc / spp).astype(np.float32)
        if flip:
            img = np.fliplr(img)   # Mitsuba's look_at is right-handed: its image is pbrt's mirrored
        return np.ascontiguousarray(img), max(wall - jit, 0.0), wall


def kettle(scene_file, spp, seed, out):
    img, secs, wall = R.kettle_render(scene_file, spp, seed, out)
    return img, secs, wall


def reference(name, render, spp, workdir, tag):
    """Two halves (seeds 1, 2). Returns (mean image, floor, halves, seconds)."""
    cache = os.path.join(workdir, f"ref-{tag}.npz")
    if os.path.exists(cache):
        z = np.load(cache)
        if int(z["spp"]) == spp:
            log(f"{name} {tag}: reference reused from {cache}")
            return z["ref"], float(z["floor"]), (z["a"], z["b"]), float(z["secs"])
    half = max(spp // 2, 1)
    a, sa, _ = render(half, 1)
    b, sb, _ = render(half, 2)
    ref = 0.5 * (a + b)
    floor = relmse(a, b) / 4.0
    np.savez_compressed(cache, ref=ref, a=a, b=b, floor=floor, secs=sa + sb, spp=spp)
    R.write_exr(os.path.join(workdir, f"ref-{tag}.exr"), ref)
    log(f"{name} {tag}: reference {spp} spp in {sa + sb:.1f} s, floor {floor:.3g}")
    return ref, floor, (a, b), sa + sb


def agreement(refk, fk, hk, refm, fm, hm, refm_unflipped, hm_unflipped):
    out = {"relmse_k_m": relmse(refk, refm), "expected": fk + fm}
    out["excess"] = out["relmse_k_m"] / out["expected"]
    bk, bm = blocks(refk), blocks(refm)
    fbk = relmse(blocks(hk[0]), blocks(hk[1])) / 4.0
    fbm = relmse(blocks(hm[0]), blocks(hm[1])) / 4.0
    out["block_excess"] = relmse(bk, bm) / (fbk + fbm)
    bmu = blocks(refm_unflipped)
    out["control_block_excess_unmirrored"] = relmse(bk, bmu) / (fbk + fbm)
    n = refk.shape[0] * refk.shape[1]
    sek = np.sqrt(np.sum((hk[0].astype(np.float64) - hk[1]) ** 2 / 4.0, axis=(0, 1))) / n
    sem = np.sqrt(np.sum((hm[0].astype(np.float64) - hm[1]) ** 2 / 4.0, axis=(0, 1))) / n
    mk, mm = refk.mean(axis=(0, 1), dtype=np.float64), refm.mean(axis=(0, 1), dtype=np.float64)
    out["mean_kettle"] = mk.tolist()
    out["mean_mitsuba"] = mm.tolist()
    out["mean_rel_diff"] = (mk / mm - 1.0).tolist()
    out["mean_z"] = ((mk - mm) / np.sqrt(sek ** 2 + sem ** 2)).tolist()
    return out


def tonemap(img):
    x = np.clip(img, 0, None)
    x = x / (1.0 + x)
    return np.clip(x ** (1 / 2.2), 0, 1)


def device_info(kettle_bin):
    info = {}
    try:
        p = subprocess.run([kettle_bin, "devices"], capture_output=True, text=True, timeout=60)
        info["kettle_devices"] = (p.stdout + p.stderr).strip().splitlines()[:6]
    except Exception as e:  # noqa: BLE001
        info["kettle_devices"] = [str(e)]
    try:
        p = subprocess.run([kettle_bin, "--version"], capture_output=True, text=True, timeout=60)
        info["kettle_version"] = (p.stdout + p.stderr).strip()
    except Exception as e:  # noqa: BLE001
        info["kettle_version"] = str(e)
    cpu = "?"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    info["cpu"] = cpu
    info["cores"] = os.cpu_count()
    info["os"] = platform.platform()
    return info


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="128x128, references 256 spp, ladder 4,16 x 2 (a few minutes)")
    ap.add_argument("--scenes", default=",".join(P.SCENES))
    ap.add_argument("--width", type=int)
    ap.add_argument("--height", type=int)
    ap.add_argument("--ref-spp", type=int, help="per renderer (default 2048; quick 256)")
    ap.add_argument("--ladder", help="spp levels, comma-separated (default 4,16,64; quick 4,16)")
    ap.add_argument("--repeats", type=int, help="default 2")
    ap.add_argument("--kettle", default=os.environ.get("KETTLE", os.path.join(ROOT, "build", "kettle")))
    ap.add_argument("--chunk", type=int, default=64, help="Mitsuba spp per mi.render call")
    ap.add_argument("--samplers", choices=sorted(P.SAMPLERS), default="independent",
                    help="independent (both, the default), stratified (kettle's Sobol, Mitsuba's ldsampler) or "
                         "defaults (what each does unasked: kettle's Sobol, Mitsuba's independent)")
    ap.add_argument("--name", help="output name (default peers or peers-quick)")
    ap.add_argument("--out", default=os.path.join(ROOT, "docs", "peers"))
    ap.add_argument("--work", default=os.path.join(ROOT, "build", "peers"))
    ap.add_argument("--reuse-references", action="store_true", help="keep build/peers/NAME/ref-*.npz of the same spp")
    ap.add_argument("--allow-scalar", action="store_true", help="run even if Mitsuba falls back to scalar_rgb (not a fair peer)")
    args = ap.parse_args()
    q = args.quick
    W = args.width or (128 if q else 256)
    H = args.height or (128 if q else 256)
    ref_spp = args.ref_spp or (256 if q else 2048)
    ladder = [int(x) for x in (args.ladder or ("4,16" if q else "4,16,64")).split(",")]
    repeats = args.repeats or 2
    name = args.name or (("peers-quick" if q else "peers") +
                         ("" if args.samplers == "independent" else "-" + args.samplers))
    scenes = args.scenes.split(",")
    R.KETTLE = os.path.abspath(args.kettle)
    workdir = os.path.join(args.work, name)
    mesh_dir = os.path.join(args.work, "meshes")
    os.makedirs(workdir, exist_ok=True)
    os.makedirs(args.out, exist_ok=True)
    if not args.reuse_references:
        for f in os.listdir(workdir):
            if f.startswith("ref-") and f.endswith(".npz"):
                os.remove(os.path.join(workdir, f))

    mi = R.mitsuba()
    import drjit as dr
    if not mi.variant().startswith("llvm") and not args.allow_scalar:
        sys.exit(f"Mitsuba runs {mi.variant()}, not llvm_ad_rgb (install libllvm19 or set DRJIT_LIBLLVM_PATH); "
                 "--allow-scalar to go on anyway")
    meta = {"name": name, "command": " ".join(["bench/peers/peers.py"] + sys.argv[1:]),
            "date": datetime.datetime.now().isoformat(timespec="seconds"), "width": W, "height": H,
            "ref_spp": ref_spp, "ladder": ladder, "repeats": repeats, "kettle": R.KETTLE, "samplers": args.samplers,
            "mitsuba": mi.__version__, "drjit": dr.__version__, "variant": mi.variant(),
            "drjit_threads": dr.thread_count() if hasattr(dr, "thread_count") else None,
            "load_start": os.getloadavg(), **device_info(R.KETTLE)}
    log(f"{name}: {W}x{H}, references {ref_spp} spp, ladder {ladder} x {repeats}, Mitsuba {mi.variant()}")

    rows, summary, agree = [], [], {}
    # Phase 1: references and the agreement check, every scene (untimed for the efficiency).
    state = {}
    for sname in scenes:
        sc = P.SCENES[sname]
        sfile = P.write_kettle_scene(sc, W, H, os.path.join(workdir, sname + ".pbrt"), mesh_dir, args.samplers)
        tris = P.triangles(sc, mesh_dir)
        m = Mitsuba(sc, W, H, mesh_dir, args.chunk, args.samplers)
        log(f"{sname}: {tris} triangles; Mitsuba load {m.load_seconds:.2f} s, warm-up {m.warmup_seconds:.2f} s")
        kr = (lambda f, o: (lambda spp, seed: kettle(f, spp, seed, o)))(sfile, os.path.join(workdir, f"{sname}-k.exr"))
        refk, fk, hk, tk = reference(sname, kr, ref_spp, workdir, f"{sname}-kettle")
        refm, fm, hm, tm = reference(sname, m.render, ref_spp, workdir, f"{sname}-mitsuba")
        a = agreement(refk, fk, hk, refm, fm, hm, np.fliplr(refm), (np.fliplr(hm[0]), np.fliplr(hm[1])))
        a.update({"floor_kettle": fk, "floor_mitsuba": fm, "ref_seconds_kettle": tk, "ref_seconds_mitsuba": tm,
                  "triangles": tris, "mitsuba_load_s": m.load_seconds, "mitsuba_warmup_s": m.warmup_seconds})
        agree[sname] = a
        log(f"{sname}: agreement excess {a['excess']:.2f}, blocks {a['block_excess']:.2f} "
            f"(unmirrored control {a['control_block_excess_unmirrored']:.3g}), mean diff "
            + ", ".join(f"{d * 100:+.2f}% ({z:+.1f} se)" for d, z in zip(a["mean_rel_diff"], a["mean_z"])))
        refs_png(args.out, name, sname, refk, refm)
        state[sname] = (kr, m, refk, fk, refm, fm)
        write_outputs(args.out, name, meta, rows, summary, agree, ladder)
    # Phase 2: the timed ladders: repeat by repeat, scene by scene, level by level, kettle then Mitsuba.
    meta["load_ladder_start"] = os.getloadavg()
    for rep in range(repeats):
        for sname in scenes:
            kr, m, refk, fk, refm, fm = state[sname]
            for li, spp in enumerate(ladder):
                seed = 1000 + 100 * rep + li
                img, s, wall = kr(spp, seed)
                rows.append({"scene": sname, "renderer": "kettle", "spp": spp, "repeat": rep, "seed": seed,
                             "seconds": s, "wall": wall, "relmse": relmse(img, refk), "floor": fk,
                             "relmse_vs_other_ref": relmse(img, refm), "load1": os.getloadavg()[0]})
                img, s, wall = m.render(spp, seed)
                rows.append({"scene": sname, "renderer": "mitsuba", "spp": spp, "repeat": rep, "seed": seed,
                             "seconds": s, "wall": wall, "relmse": relmse(img, refm), "floor": fm,
                             "relmse_vs_other_ref": relmse(img, refk), "load1": os.getloadavg()[0]})
                log(f"{sname} rep {rep} {spp:4d} spp: kettle {rows[-2]['seconds']:.2f} s relMSE {rows[-2]['relmse']:.3g}; "
                    f"mitsuba {rows[-1]['seconds']:.2f} s relMSE {rows[-1]['relmse']:.3g}")
        # per level: means over the repeats so far, floor-corrected relMSE, efficiency
        summary = []
        for sname in scenes:
            kr, m, refk, fk, refm, fm = state[sname]
            levels = []
            for spp in ladder:
                lv = {"scene": sname, "spp": spp, "repeats": rep + 1}
                for r in ("kettle", "mitsuba"):
                    sel = [x for x in rows if x["scene"] == sname and x["renderer"] == r and x["spp"] == spp]
                    t = float(np.mean([x["seconds"] for x in sel]))
                    e = float(np.mean([x["relmse"] for x in sel])) - (fk if r == "kettle" else fm)
                    lv[f"{r}_seconds"] = t
                    lv[f"{r}_relmse"] = e
                    lv[f"{r}_msamples_per_s"] = W * H * spp / t / 1e6 if t > 0 else float("nan")
                    lv[f"{r}_efficiency"] = 1.0 / (e * t) if e > 0 and t > 0 else float("nan")
                lv["ratio"] = lv["kettle_efficiency"] / lv["mitsuba_efficiency"]
                lv["time_ratio"] = lv["kettle_seconds"] / lv["mitsuba_seconds"]
                lv["relmse_ratio"] = lv["kettle_relmse"] / lv["mitsuba_relmse"]
                levels.append(lv)
            summary += levels
            log(f"{sname} after {rep + 1} repeat(s): efficiency ratio kettle/Mitsuba by level: "
                + ", ".join(f"{lv['spp']} spp {lv['ratio']:.3f}" for lv in levels))
        write_outputs(args.out, name, meta, rows, summary, agree, ladder)
    meta["load_end"] = os.getloadavg()
    write_outputs(args.out, name, meta, rows, summary, agree, ladder)
    log("done")


def refs_png(out, name, sname, refk, refm):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 3, figsize=(9, 3.3))
    d = np.abs(refk.astype(np.float64) - refm).mean(axis=2) / (refk.mean(axis=2) + 0.1)
    for a, im, t in ((ax[0], tonemap(refk), "kettle"), (ax[1], tonemap(refm), "Mitsuba 3 (mirrored back)")):
        a.imshow(im)
        a.set_title(t, fontsize=9)
        a.axis("off")
    h = ax[2].imshow(d, cmap="magma", vmin=0, vmax=max(float(np.percentile(d, 99)), 1e-6))
    ax[2].set_title("|k - m| / (k + 0.1)", fontsize=9)
    ax[2].axis("off")
    fig.colorbar(h, ax=ax[2], fraction=0.046)
    fig.suptitle(f"{sname}: the two converged references", fontsize=10)
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"{name}-refs-{sname}.png"), dpi=90)
    plt.close(fig)


def write_outputs(out, name, meta, rows, summary, agree, ladder):
    with open(os.path.join(out, f"{name}.csv"), "w", newline="") as f:
        if rows:
            w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
            w.writeheader()
            w.writerows(rows)
    with open(os.path.join(out, f"{name}-summary.csv"), "w", newline="") as f:
        if summary:
            w = csv.DictWriter(f, fieldnames=list(summary[0].keys()))
            w.writeheader()
            w.writerows(summary)
    with open(os.path.join(out, f"{name}.json"), "w") as f:
        json.dump({"meta": meta, "agreement": agree, "summary": summary}, f, indent=1, default=float)
    chart(out, name, rows, summary, ladder)
    table_md(out, name, meta, summary, agree)


def chart(out, name, rows, summary, ladder):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    scenes = list(dict.fromkeys(s["scene"] for s in summary))
    if not scenes:
        return
    fig, axes = plt.subplots(1, len(scenes) + 1, figsize=(3.6 * (len(scenes) + 1), 3.4))
    top = max(ladder)
    ratios = [next(s["ratio"] for s in summary if s["scene"] == sc and s["spp"] == top) for sc in scenes]
    ax = axes[0]
    ax.bar(scenes, ratios, color=["tab:green" if r >= 1 else "tab:red" for r in ratios])
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_yscale("log")
    ax.set_title(f"efficiency kettle / Mitsuba 3\n(equal time, {top} spp)", fontsize=9)
    for i, r in enumerate(ratios):
        ax.text(i, r, f"{r:.2f}", ha="center", va="bottom", fontsize=8)
    for ax, sc in zip(axes[1:], scenes):
        for r, c in (("kettle", "tab:blue"), ("mitsuba", "tab:orange")):
            sel = [x for x in rows if x["scene"] == sc and x["renderer"] == r]
            ax.scatter([max(x["seconds"], 1e-3) for x in sel], [max(x["relmse"] - x["floor"], 1e-9) for x in sel],
                       s=10, color=c, alpha=0.5)
            lv = [s for s in summary if s["scene"] == sc]
            ax.plot([s[f"{r}_seconds"] for s in lv], [s[f"{r}_relmse"] for s in lv], "-o", color=c, ms=3,
                    label="kettle" if r == "kettle" else "Mitsuba 3")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("render seconds")
        ax.set_ylabel("relMSE (less reference floor)")
        ax.set_title(sc, fontsize=9)
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"{name}.png"), dpi=100)
    plt.close(fig)


def table_md(out, name, meta, summary, agree):
    L = [f"# {name}: kettle vs Mitsuba 3 ({meta['date']})", "",
         f"Command: `{meta['command']}`; {meta['width']}x{meta['height']}, references {meta['ref_spp']} spp per "
         f"renderer (two halves), ladder {meta['ladder']} spp x {meta['repeats']}, interleaved.",
         f"CPU: {meta['cpu']} ({meta['cores']} cores); kettle `{meta['kettle']}` ({meta.get('kettle_version', '?')}) on "
         f"{'; '.join(meta['kettle_devices'][:3])}; Mitsuba {meta['mitsuba']} (drjit {meta['drjit']}) `{meta['variant']}`. "
         f"Load average at start {tuple(round(x, 2) for x in meta['load_start'])}"
         + (f", at the ladders' start {tuple(round(x, 2) for x in meta['load_ladder_start'])}" if "load_ladder_start" in meta else "")
         + (f", at end {tuple(round(x, 2) for x in meta['load_end'])}" if "load_end" in meta else "") + ".", "",
         "| scene | spp | kettle s | Mitsuba s | kettle Msamples/s | Mitsuba Msamples/s | kettle relMSE | Mitsuba relMSE | time k/m | relMSE k/m | efficiency kettle / Mitsuba |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for s in summary:
        L.append(f"| {s['scene']} | {s['spp']} | {s['kettle_seconds']:.2f} | {s['mitsuba_seconds']:.2f} | "
                 f"{s['kettle_msamples_per_s']:.2f} | {s['mitsuba_msamples_per_s']:.2f} | {s['kettle_relmse']:.3g} | "
                 f"{s['mitsuba_relmse']:.3g} | {s['time_ratio']:.2f} | {s['relmse_ratio']:.2f} | **{s['ratio']:.3f}** |")
    L += ["", "Agreement of the converged references (excess ~1: the same image within noise):", "",
          "| scene | triangles | relMSE(kettle ref, Mitsuba ref) | excess (pixels) | excess (8x8 blocks) | unmirrored control (blocks) | mean difference R, G, B (kettle / Mitsuba - 1, in standard errors) |",
          "|---|---|---|---|---|---|---|"]
    for sc, a in agree.items():
        md = ", ".join(f"{d * 100:+.2f}% ({z:+.1f})" for d, z in zip(a["mean_rel_diff"], a["mean_z"]))
        L.append(f"| {sc} | {a['triangles']} | {a['relmse_k_m']:.3g} | {a['excess']:.2f} | {a['block_excess']:.2f} | "
                 f"{a['control_block_excess_unmirrored']:.3g} | {md} |")
    with open(os.path.join(out, f"{name}.md"), "w") as f:
        f.write("\n".join(L) + "\n")


if __name__ == "__main__":
    main()
