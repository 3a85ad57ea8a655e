"""The four cases of the glint error-vs-time benchmark, as one table that writes both renderers' scenes.

Each case has exactly one glinty object (the scratched plate or the brushed sphere of
scenes/glints.pbrt) and one kind of light (the studio environment map or the warm point light).
Each case comes in three methods:

- "glint":   kettle's P-NDF glint material (Material "glint"), parameters of scenes/glints.pbrt;
- "brute":   kettle's brute force, pbrt-v4's "normalmap" on a plain GGX conductor
             (scenes/glints-bruteforce.pbrt);
- "mitsuba": Mitsuba 3's brute force, `normalmap` over `roughconductor`, built here from the same
             numbers (mitsuba_scene()).

Deviations from scenes/glints*.pbrt, for the sake of a like-for-like peer comparison, stated once:
- PixelFilter "box" (radius 0.5) in both renderers, instead of pbrt's default Gaussian: Mitsuba's
  Gaussian is a different filter (stddev 0.5 but radius 2, not 1.5).
- The metals' eta/k and the point light's I are written as the RGB values kettle derives from
  "metal-Ag/Al-eta/k" (src/host/scene/spectrum.cpp) and from "blackbody I" [3000] "scale" 6
  (measured from kettle: (6, 2.90368, 0.92707)), so Mitsuba gets the very same numbers.
- Shapes are PLY files (meshes.py): the plate's 2 triangles, and kettle's own sphere tessellation.

`python3 bench/glints-peer/cases.py` rewrites bench/glints-peer/scenes/*.pbrt (320x180).
"""
import math
import os

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))

EYE, LOOK, UP = (0.0, -4.2, 2.2), (0.0, 0.0, 0.45), (0.0, 0.0, 1.0)
FOV = 30.0
MAXDEPTH = 5          # pbrt's maxdepth (scattering events); Mitsuba's max_depth is this + 1
PIXELSAMPLES = 16     # the Sampler's pixelsamples: kettle's glint footprint is 1/(12*16) pixel
ENVMAP = "data/envmaps/studio-512x256.exr"
ENV_SCALE = 0.6
POINT_FROM = (1.2, -1.0, 2.0)   # scenes/glints.pbrt's light; the sphere keeps it
# ... but it leaves the plate black: its mirror point off the plate is at y = -2.5, beyond what the
# scratches' slopes (at most 0.28) reach (kettle brute force, 512 spp: max 2e-4). The plate's light
# sits behind it instead, its mirror point at (0.3, 0.2, 0) on the plate, 2.5 units away.
PLANE_POINT_FROM = (0.452, 2.432, 1.116)
POINT_I = (6.0, 2.90368, 0.92707)   # kettle's blackbodyRGB(3000) * 6

METALS = {  # kettle's linear-sRGB values of pbrt-v4's named spectra (src/host/scene/spectrum.cpp)
    "Ag": {"eta": (0.155265, 0.116723, 0.138342), "k": (4.82835, 3.12225, 2.14696)},
    "Al": {"eta": (1.65746, 0.880369, 0.521229), "k": (9.22387, 6.26952, 4.837)},
}

OBJECTS = {
    # The plate: 2.4 x 2.4 units at z = 0, one 1024^2 map across it.
    "plane": {"mesh": "plane.ply", "translate": (0.0, 0.0, 0.0), "scale": 1.0,
              "normalmap": "data/normalmaps/scratched-1024.png", "metal": "Ag",
              "alpha": 0.0057, "sigma_r": 0.004, "glint_roughness": 0.0057, "point": PLANE_POINT_FROM},
    # The sphere: radius 0.5 at (0, 0.2, 0.5); u runs around it, so the brushing follows latitudes.
    "sphere": {"mesh": "sphere.ply", "translate": (0.0, 0.2, 0.5), "scale": 0.5,
               "normalmap": "data/normalmaps/brushed-1024.png", "metal": "Al",
               "alpha": 0.0057, "sigma_r": 0.004, "glint_roughness": None,  # Smith alphas from the map
               "point": POINT_FROM},
}
LIGHTS = ("env", "point")
CASES = [f"{o}-{l}" for o in OBJECTS for l in LIGHTS]   # plane-env, plane-point, sphere-env, sphere-point
KETTLE_METHODS = ("glint", "brute")


def split_case(case):
    obj, light = case.split("-")
    return OBJECTS[obj], obj, light


def _v(t):
    return " ".join(f"{x:g}" for x in t)


def kettle_scene_text(case, method, width=320, height=180, root=None, mesh_dir=None, pixelsamples=PIXELSAMPLES):
    """pbrt-v4 text of one case and kettle method. `root`/`mesh_dir`: how the data and mesh paths
    are written (relative to the scene file for the committed scenes, absolute for run copies)."""
    o, obj, light = split_case(case)
    root = root if root is not None else "../../.."
    mesh_dir = mesh_dir if mesh_dir is not None else "../meshes"
    m = METALS[o["metal"]]
    lines = [
        f"# bench/glints-peer: {case}, {method} ({'P-NDF glint material' if method == 'glint' else 'brute force: pbrt-v4 normalmap on a GGX conductor'}).",
        "# Written by bench/glints-peer/cases.py; see that file for the deviations from scenes/glints*.pbrt.",
        f"LookAt {_v(EYE)}   {_v(LOOK)}   {_v(UP)}",
        f'Camera "perspective" "float fov" [ {FOV:g} ]',
        f'Film "rgb" "integer xresolution" [ {width} ] "integer yresolution" [ {height} ]',
        f'Sampler "independent" "integer pixelsamples" [ {pixelsamples} ]',
        f'Integrator "volpath" "integer maxdepth" [ {MAXDEPTH} ]',
        'PixelFilter "box"',
        "",
        "WorldBegin",
        "AttributeBegin",
    ]
    if light == "env":
        lines.append(f'  LightSource "infinite" "string filename" [ "{root}/{ENVMAP}" ] "float scale" [ {ENV_SCALE:g} ]')
    else:
        lines.append(f'  LightSource "point" "point3 from" [ {_v(o["point"])} ] "rgb I" [ {_v(POINT_I)} ]')
    lines += ["AttributeEnd", "AttributeBegin"]
    if o["translate"] != (0.0, 0.0, 0.0):
        lines.append(f"  Translate {_v(o['translate'])}")
    if o["scale"] != 1.0:
        s = o["scale"]
        lines.append(f"  Scale {s:g} {s:g} {s:g}")
    fresnel = f'"rgb eta" [ {_v(m["eta"])} ] "rgb k" [ {_v(m["k"])} ]'
    nmap = f'"string normalmap" "{root}/{o["normalmap"]}"'
    if method == "glint":
        rough = (f' "float roughness" {o["glint_roughness"]:g} "bool remaproughness" false'
                 if o["glint_roughness"] is not None else "")
        lines.append(f'  Material "glint" {nmap}\n      {fresnel} "float sigma_r" {o["sigma_r"]:g}{rough}')
    elif method == "brute":
        lines.append(f'  Material "conductor" {nmap}\n      {fresnel} "float roughness" {o["alpha"]:g} "bool remaproughness" false')
    else:
        raise ValueError(method)
    lines.append(f'  Shape "plymesh" "string filename" "{mesh_dir}/{o["mesh"]}"')
    lines += ["AttributeEnd", ""]
    return "\n".join(lines)


def write_kettle_scene(path, case, method, width, height, pixelsamples=PIXELSAMPLES):
    """A run copy with absolute paths (it may live anywhere)."""
    text = kettle_scene_text(case, method, width, height, root=ROOT, mesh_dir=os.path.join(HERE, "meshes"),
                             pixelsamples=pixelsamples)
    with open(path, "w") as f:
        f.write(text)
    return path


# --- Mitsuba 3 ----------------------------------------------------------------------------------

def read_png16_normals(path):
    """kettle's reading of a normal map (src/host/scene/normal_map.cpp): linear 16-bit, n = 2 rgb - 1,
    normalised per texel (rows as in the file: row 0 is the top, v = 1)."""
    import mitsuba as mi
    b = mi.Bitmap(path)
    a = np.array(b)
    if a.dtype == np.uint16:
        rgb = a[..., :3].astype(np.float64) / 65535.0
    elif a.dtype == np.uint8:
        rgb = a[..., :3].astype(np.float64) / 255.0
    else:
        rgb = a[..., :3].astype(np.float64)
    n = 2.0 * rgb - 1.0
    n /= np.linalg.norm(n, axis=-1, keepdims=True)
    return n


def mitsuba_normalmap_data(path):
    """The texture Mitsuba's normalmap BSDF expects: raw (x + 1) / 2, and rows flipped because
    Mitsuba's bitmap puts v = 0 at the first row where pbrt/kettle put v = 1 there."""
    n = read_png16_normals(path)
    return np.ascontiguousarray(np.flipud((n + 1.0) * 0.5).astype(np.float32))


ENV_UPSAMPLE = 4


def mitsuba_envmap_data(path, upsample=ENV_UPSAMPLE):
    """kettle looks lat-long texels up as constants (no filtering); Mitsuba's envmap interpolates
    bilinearly. Replicating each texel upsample x upsample times makes the two agree except within
    half a fine texel of the original texel edges."""
    import mitsuba as mi
    a = np.array(mi.Bitmap(path)).astype(np.float32)[..., :3]
    a = np.where(np.isfinite(a) & (a > 0), a, 0.0).astype(np.float32)
    if upsample > 1:
        a = np.repeat(np.repeat(a, upsample, axis=0), upsample, axis=1)
    return np.ascontiguousarray(a)


# kettle's lat-long: +z up, u = atan2(y, x) / 2 pi, v = theta / pi from +z (environment.cl).
# Mitsuba's envmap (probed): local +y up, u = atan2(x, -z) / 2 pi, v = acos(y) / pi.
# Local L = (w.y, w.z, -w.x) gives the same (u, v); to_world maps L back to w.
ENV_TO_WORLD = [[0, 0, -1, 0],
                [1, 0, 0, 0],
                [0, 1, 0, 0],
                [0, 0, 0, 1]]


def mitsuba_scene_dict(case, width, height, cache=None, distribution="ggx"):
    """Mitsuba 3 brute force of `case`. The image comes out mirrored left-right against kettle's
    (pbrt's LookAt is left-handed, Mitsuba's right-handed): flip it with np.fliplr.
    distribution "beckmann": the microfacet lobe of the glint model instead of kettle's GGX, a
    Gaussian in slopes with alpha = sqrt(2) sigma_r (the sanity checks' like-for-like brute force)."""
    import mitsuba as mi
    T = mi.ScalarTransform4f
    cache = cache if cache is not None else {}
    o, obj, light = split_case(case)
    m = METALS[o["metal"]]
    key = ("nmap", o["normalmap"])
    if key not in cache:
        cache[key] = mitsuba_normalmap_data(os.path.join(ROOT, o["normalmap"]))   # numpy (H, W, 3)
    to_world = T().translate(list(o["translate"])) @ T().scale(o["scale"])
    scene = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": MAXDEPTH + 1, "hide_emitters": False},
        "sensor": {
            "type": "perspective", "fov": FOV, "fov_axis": "smaller",
            "to_world": T().look_at(origin=list(EYE), target=list(LOOK), up=list(UP)),
            "film": {"type": "hdrfilm", "width": width, "height": height, "rfilter": {"type": "box"},
                     "pixel_format": "rgb", "component_format": "float32"},
            "sampler": {"type": "independent", "sample_count": 1},
        },
        "object": {
            "type": "ply", "filename": os.path.join(HERE, "meshes", o["mesh"]), "to_world": to_world,
            "bsdf": {
                "type": "normalmap",
                "normalmap": {"type": "bitmap", "data": mi.TensorXf(cache[key]), "raw": True,
                              "filter_type": "bilinear", "wrap_mode": "repeat"},
                "bsdf": {"type": "roughconductor", "distribution": distribution,
                         "alpha": o["alpha"] if distribution == "ggx" else math.sqrt(2.0) * o["sigma_r"],
                         "sample_visible": True,
                         "eta": {"type": "rgb", "value": list(m["eta"])},
                         "k": {"type": "rgb", "value": list(m["k"])}},
            },
        },
    }
    if light == "env":
        if "env" not in cache:
            cache["env"] = mitsuba_envmap_data(os.path.join(ROOT, ENVMAP))   # numpy (H, W, 3)
        scene["light"] = {"type": "envmap", "bitmap": mi.Bitmap(cache["env"]), "scale": ENV_SCALE,
                          "to_world": T(ENV_TO_WORLD)}
    else:
        scene["light"] = {"type": "point", "position": list(o["point"]),
                          "intensity": {"type": "rgb", "value": list(POINT_I)}}
    return scene


def write_committed_scenes():
    d = os.path.join(HERE, "scenes")
    os.makedirs(d, exist_ok=True)
    out = []
    for case in CASES:
        for method in KETTLE_METHODS:
            p = os.path.join(d, f"{case}-{method}.pbrt")
            with open(p, "w") as f:
                f.write(kettle_scene_text(case, method))
            out.append(p)
    return out


if __name__ == "__main__":
    import meshes
    meshes.write_all(os.path.join(HERE, "meshes"))
    for p in write_committed_scenes():
        print(p)
