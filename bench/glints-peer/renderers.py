"""Running kettle and Mitsuba 3 for the glint benchmark, EXR I/O, and the error metric.

Run under the Mitsuba venv (build/mitsuba-venv/bin/python): Mitsuba's Bitmap does the EXR I/O for
both renderers, so numpy and mitsuba are the only dependencies.
"""
import os
import re
import subprocess
import time

import numpy as np

import cases

# The kettle binary: build/kettle, or $KETTLE_BIN (a copy, so the tree can be rebuilt during a run).
KETTLE = os.environ.get("KETTLE_BIN") or os.path.join(cases.ROOT, "build", "kettle")
LLVM_CANDIDATES = ["/usr/lib/llvm-19/lib/libLLVM-19.so", "/usr/lib/x86_64-linux-gnu/libLLVM-19.so",
                   "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1", "/usr/lib/llvm-18/lib/libLLVM-18.so",
                   "/usr/lib/x86_64-linux-gnu/libLLVM-18.so", "/usr/lib/llvm-17/lib/libLLVM-17.so",
                   "/usr/lib/x86_64-linux-gnu/libLLVM-17.so", "/usr/lib/llvm-16/lib/libLLVM-16.so",
                   "/usr/lib/x86_64-linux-gnu/libLLVM-16.so"]


def relmse(x, ref):
    """kettle compare's relMSE: mean over pixels and channels of (x - ref)^2 / (ref^2 + 0.01)."""
    x = x.astype(np.float64)
    ref = ref.astype(np.float64)
    return float(np.mean((x - ref) ** 2 / (ref ** 2 + 0.01)))


_mi = None


def mitsuba(variant=None):
    """Import Mitsuba once. variant None: llvm_ad_rgb if an LLVM >= 16 is found, else scalar_rgb."""
    global _mi
    if _mi is not None:
        return _mi
    if "DRJIT_LIBLLVM_PATH" not in os.environ:
        for p in LLVM_CANDIDATES:
            if os.path.exists(p):
                os.environ["DRJIT_LIBLLVM_PATH"] = p
                break
    import mitsuba as mi
    chosen = None
    for v in ([variant] if variant else ["llvm_ad_rgb", "scalar_rgb"]):
        try:
            mi.set_variant(v)
            if v.startswith("llvm"):
                import drjit as dr
                dr.eval(dr.arange(mi.Float, 4) + 1)   # fails here when libLLVM cannot be loaded
            chosen = v
            break
        except Exception as e:   # noqa: BLE001 - report and fall back
            print(f"mitsuba: variant {v} unavailable ({e}); falling back")
    if chosen is None:
        raise RuntimeError("no usable Mitsuba variant")
    _mi = mi
    return mi


def read_exr(path):
    mi = mitsuba()
    a = np.array(mi.Bitmap(path), dtype=np.float32)
    return a[..., :3].copy()


def write_exr(path, rgb):
    mi = mitsuba()
    mi.Bitmap(np.ascontiguousarray(rgb.astype(np.float32)), mi.Bitmap.PixelFormat.RGB).write(path)


_RENDER_RE = re.compile(r"render ([0-9.]+) s")


def kettle_render(scene, spp, seed, outfile, nice=0, retries=30, extra=()):
    """One kettle process (`extra`: more `kettle render` options). Returns (image, kettle's
    reported render seconds, process wall seconds). kettle prints the render time with 2 decimals
    (10 ms resolution). While ./build/kettle is being rebuilt (missing or failing to start), wait
    and retry."""
    cmd = ([] if not nice else ["nice", "-n", str(nice)]) + [KETTLE, "render", scene, "--spp", str(spp),
                                                              "--seed", str(seed), "--outfile", outfile, "--quiet",
                                                              *extra]
    for attempt in range(retries):
        t0 = time.perf_counter()
        try:
            p = subprocess.run(cmd, capture_output=True, text=True)
        except OSError as e:
            p = None
            err = str(e)
        wall = time.perf_counter() - t0
        if p is not None and p.returncode == 0:
            m = _RENDER_RE.search(p.stderr)
            if not m:
                raise RuntimeError(f"no 'render X s' in kettle's output:\n{p.stderr}")
            return read_exr(outfile), float(m.group(1)), wall
        err = p.stderr if p is not None else err
        if p is not None and re.search(r"\.pbrt:\d+:\d+: ", p.stderr):
            break   # an error in the scene will not go away by waiting
        print(f"kettle failed (attempt {attempt + 1}, maybe mid-rebuild), retrying in 20 s:\n{err.strip()[-400:]}")
        time.sleep(20)
    raise RuntimeError(f"kettle failed: {' '.join(cmd)}\n{err}")


def kettle_compare(a, b):
    p = subprocess.run([KETTLE, "compare", a, b], capture_output=True, text=True)
    m = re.search(r"relMSE ([0-9.eE+-]+)", p.stdout + p.stderr)
    return float(m.group(1)) if m else None


class MitsubaCase:
    """One case's Mitsuba scene, loaded once. render() returns (image in kettle's orientation,
    seconds excluding JIT compilation, wall seconds including it)."""

    def __init__(self, case, width, height, cache=None, chunk_spp=16):
        self.mi = mitsuba()
        import drjit as dr
        self.dr = dr
        self.case = case
        self.llvm = self.mi.variant().startswith("llvm")
        t0 = time.perf_counter()
        self.scene = self.mi.load_dict(cases.mitsuba_scene_dict(case, width, height, cache))
        self.load_seconds = time.perf_counter() - t0
        self.chunk = chunk_spp
        if self.llvm:
            dr.set_flag(dr.JitFlag.KernelHistory, True)

    def _jit_seconds(self):
        if not self.llvm:
            return 0.0
        hist = self.dr.kernel_history()
        s = 0.0
        for h in hist:
            s += float(h.get("codegen_time", 0.0)) + float(h.get("backend_time", 0.0))
        return s / 1000.0   # drjit reports milliseconds

    def render(self, spp, seed):
        """spp samples as ceil(spp / chunk) calls of at most `chunk` spp with seeds derived from
        `seed` (one wavefront of width*height*spp lanes per call keeps memory bounded)."""
        mi, dr = self.mi, self.dr
        self._jit_seconds()   # clear the history
        acc = None
        done = 0
        k = 0
        t0 = time.perf_counter()
        while done < spp:
            n = min(self.chunk, spp - done)
            img = mi.render(self.scene, spp=n, seed=seed * 7919 + k)
            a = np.array(img, dtype=np.float64)[..., :3]   # forces evaluation
            acc = a * n if acc is None else acc + a * n
            done += n
            k += 1
        wall = time.perf_counter() - t0
        jit = self._jit_seconds()
        img = np.fliplr(acc / spp).astype(np.float32)   # Mitsuba's camera is mirrored (right-handed)
        return np.ascontiguousarray(img), max(wall - jit, 0.0), wall
