"""The peer benchmark's four scenes, each one table that writes both kettle's pbrt-v4 text and
Mitsuba 3's scene dict, so the content is the same by construction.

Every shape is a binary PLY file that both renderers read (vertices already in world space: no
transform can differ), written by `write_meshes()` into the run's mesh folder:
- spheres are kettle's own tessellation of `Shape "sphere"` (90 x 180, 32,040 triangles,
  bench/glints-peer/meshes.py), scaled and translated here, with per-vertex unit normals;
- quads and boxes are flat (no normals), wound counter-clockwise seen from the side they face:
  Mitsuba's diffuse and conductor BSDFs are one-sided (black from behind), kettle's are not, and
  both renderers' area lights emit on the side of cross(p1 - p0, p2 - p0).

Scenes (pbrt's maxdepth D; Mitsuba gets max_depth D + 1, it counts the camera segment):
- cornell:  closed room 2 x 2 x 2 (white, red, green walls, front wall behind the camera), two
            diffuse boxes, a 0.5 x 0.5 area light under the ceiling, maxdepth 16;
- metals:   gold, aluminium and copper GGX spheres (alpha 0.05, 0.2, 0.1) on a grey floor under
            the studio environment map (lat-long 2:1), maxdepth 8;
- glass:    three smooth dielectric spheres (IOR 1.5) and a red diffuse one on a grey floor under
            a constant sky and a point light, maxdepth 12 (why not the map: see scene_glass);
- million:  36 spheres in one PLY pair (18 diffuse + 18 copper alpha 0.15: 1,153,440 triangles)
            and the floor, under a constant sky and a point light, maxdepth 8.

Materials: diffuse = Lambert (`diffuse` / `diffuse`); conductor = GGX with the alpha given
directly (`roughness` with `"bool remaproughness" false` / `roughconductor` `alpha`,
`sample_visible`), eta and k as the RGB values kettle derives from pbrt's named metal spectra;
dielectric = smooth, `eta` 1.5 / `dielectric` `int_ior` 1.5, `ext_ior` 1.
Pixel filter: box (radius 0.5) in both. Camera: the same LookAt; Mitsuba's image is mirrored
left-right (its look_at is right-handed, pbrt's left-handed) and is flipped back after rendering.
"""
import math
import os
import struct
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
GLINTS = os.path.join(ROOT, "bench", "glints-peer")
if GLINTS not in sys.path:
    sys.path.insert(0, GLINTS)

import meshes as gmeshes   # noqa: E402  kettle's sphere tessellation, the PLY writer

ENVMAP = "data/envmaps/studio-512x256.exr"

METALS = {  # kettle's linear-sRGB values of pbrt-v4's named spectra (src/host/scene/spectrum.cpp)
    "Ag": {"eta": (0.155265, 0.116723, 0.138342), "k": (4.82835, 3.12225, 2.14696)},
    "Al": {"eta": (1.65746, 0.880369, 0.521229), "k": (9.22387, 6.26952, 4.837)},
    "Au": {"eta": (0.143119, 0.374957, 1.44248), "k": (3.98316, 2.38572, 1.60322)},
    "Cu": {"eta": (0.200438, 0.924033, 1.10221), "k": (3.91295, 2.45285, 2.14219)},
}


def diffuse(r):
    return {"type": "diffuse", "reflectance": tuple(r)}


def conductor(metal, alpha):
    return {"type": "conductor", "metal": metal, "alpha": alpha}


def dielectric(eta=1.5):
    return {"type": "dielectric", "eta": eta}


# --- geometry -----------------------------------------------------------------------------------

def quad(p0, p1, p2, p3):
    """Two triangles (p0 p1 p2), (p0 p2 p3); faces the side from which p0..p3 run counter-clockwise."""
    return np.array([p0, p1, p2, p3], np.float32), np.array([[0, 1, 2], [0, 2, 3]], np.uint32)


def merge(parts):
    pos, idx, off = [], [], 0
    for p, i in parts:
        pos.append(p)
        idx.append(i + off)
        off += len(p)
    return np.concatenate(pos), np.concatenate(idx)


def box(center, size, angle_deg=0.0, inward=False):
    """An axis-aligned box rotated about z, 12 triangles, facing outward (inward=True: inside)."""
    cx, cy, cz = center
    sx, sy, sz = (s * 0.5 for s in size)
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))

    def P(x, y, z):
        x, y = x * sx, y * sy
        return (cx + c * x - s * y, cy + s * x + c * y, cz + z * sz)
    faces = [  # each counter-clockwise seen from outside
        (P(-1, -1, -1), P(-1, 1, -1), P(1, 1, -1), P(1, -1, -1)),   # bottom (-z)
        (P(-1, -1, 1), P(1, -1, 1), P(1, 1, 1), P(-1, 1, 1)),       # top (+z)
        (P(-1, -1, -1), P(1, -1, -1), P(1, -1, 1), P(-1, -1, 1)),   # -y
        (P(1, 1, -1), P(-1, 1, -1), P(-1, 1, 1), P(1, 1, 1)),       # +y
        (P(-1, 1, -1), P(-1, -1, -1), P(-1, -1, 1), P(-1, 1, 1)),   # -x
        (P(1, -1, -1), P(1, 1, -1), P(1, 1, 1), P(1, -1, 1)),       # +x
    ]
    parts = [quad(*(f[::-1] if inward else f)) for f in faces]
    return merge(parts)


_SPHERE = None


def sphere(center, radius):
    global _SPHERE
    if _SPHERE is None:
        _SPHERE = gmeshes.sphere_mesh(1.0)
    pos, nrm, uv, idx = _SPHERE
    return (pos * np.float32(radius) + np.array(center, np.float32)).astype(np.float32), nrm.copy(), uv.copy(), idx.copy()


def spheres(list_of_center_radius):
    P, N, U, I, off = [], [], [], [], 0
    for c, r in list_of_center_radius:
        p, n, u, i = sphere(c, r)
        P.append(p)
        N.append(n)
        U.append(u)
        I.append(i + off)
        off += len(p)
    return np.concatenate(P), np.concatenate(N), np.concatenate(U), np.concatenate(I)


def floor(half=10.0, z=0.0):
    return quad((-half, -half, z), (half, -half, z), (half, half, z), (-half, half, z))


# --- the scenes ---------------------------------------------------------------------------------
# A scene: camera, maxdepth, lights, objects [(name, mesh builder, material, emission or None)].

def scene_cornell():
    w = (0.73, 0.73, 0.73)
    # Walls face inward: counter-clockwise seen from inside the room [-1,1] x [-1,1] x [0,2].
    walls = [
        ("floor", lambda: quad((-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)), diffuse(w)),
        ("ceiling", lambda: quad((-1, -1, 2), (-1, 1, 2), (1, 1, 2), (1, -1, 2)), diffuse(w)),
        ("back", lambda: quad((-1, 1, 0), (1, 1, 0), (1, 1, 2), (-1, 1, 2)), diffuse(w)),
        ("front", lambda: quad((-1, -1, 0), (-1, -1, 2), (1, -1, 2), (1, -1, 0)), diffuse(w)),
        ("left", lambda: quad((-1, -1, 0), (-1, 1, 0), (-1, 1, 2), (-1, -1, 2)), diffuse((0.63, 0.065, 0.05))),
        ("right", lambda: quad((1, -1, 0), (1, -1, 2), (1, 1, 2), (1, 1, 0)), diffuse((0.14, 0.45, 0.091))),
        ("tallbox", lambda: box((-0.35, 0.35, 0.6), (0.6, 0.6, 1.2), 17.0), diffuse(w)),
        ("shortbox", lambda: box((0.38, -0.15, 0.3), (0.6, 0.6, 0.6), -17.0), diffuse(w)),
        # The light: 0.5 x 0.5, 2 cm under the ceiling, facing down; black on its back.
        ("light", lambda: quad((-0.25, -0.25, 1.98), (-0.25, 0.25, 1.98), (0.25, 0.25, 1.98), (0.25, -0.25, 1.98)),
         diffuse((0, 0, 0)), (17.0, 12.0, 4.0)),
    ]
    return {"name": "cornell", "title": "diffuse room, area light, maxdepth 16",
            "eye": (0, -0.97, 1.0), "look": (0, 1, 1.0), "up": (0, 0, 1), "fov": 62.0, "maxdepth": 16,
            "lights": [], "objects": walls}


def scene_metals():
    objs = [
        ("floor", floor, diffuse((0.4, 0.4, 0.4))),
        ("gold", lambda: sphere((-1.5, 0, 0.7), 0.7), conductor("Au", 0.05)),
        ("aluminium", lambda: sphere((0, 0.3, 0.7), 0.7), conductor("Al", 0.2)),
        ("copper", lambda: sphere((1.5, 0, 0.7), 0.7), conductor("Cu", 0.1)),
    ]
    return {"name": "metals", "title": "GGX metals under the environment map, maxdepth 8",
            "eye": (0, -6, 2), "look": (0, 0, 0.7), "up": (0, 0, 1), "fov": 36.0, "maxdepth": 8,
            "lights": [{"type": "envmap", "filename": ENVMAP, "scale": 1.0}], "objects": objs}


def scene_glass():
    objs = [
        ("floor", floor, diffuse((0.5, 0.5, 0.5))),
        ("glass1", lambda: sphere((-1.3, 0, 0.6), 0.6), dielectric(1.5)),
        ("glass2", lambda: sphere((0.2, -0.4, 0.5), 0.5), dielectric(1.5)),
        ("glass3", lambda: sphere((1.4, 0.2, 0.7), 0.7), dielectric(1.5)),
        ("red", lambda: sphere((0.0, 1.4, 0.6), 0.6), diffuse((0.7, 0.12, 0.08))),
    ]
    # A constant sky and a point light, not the studio map: its small bright softboxes make
    # caustics through the glass onto the floor that only BSDF sampling finds, fireflies whose
    # heavy tail leaves relMSE estimates at a few repeats meaningless (64x64 smoke test: relMSE
    # 6 and 22 at the same 4 spp). Light through glass to the point light is blocked in both
    # renderers (no caustics from delta lights): the glass spheres' shadows are lit by the sky only.
    return {"name": "glass", "title": "smooth glass spheres, sky + point light, maxdepth 12",
            "eye": (0, -6, 2), "look": (0, 0, 0.6), "up": (0, 0, 1), "fov": 36.0, "maxdepth": 12,
            "lights": [{"type": "constant", "L": (0.55, 0.6, 0.7)},
                       {"type": "point", "from": (-2.0, -2.5, 4.0), "I": (20.0, 18.0, 15.0)}],
            "objects": objs}


def _grid(k):
    out = []
    for i in range(6):
        for j in range(6):
            if (i + j) % 2 == k:
                out.append(((-2.25 + 0.9 * i, -2.25 + 0.9 * j, 0.38), 0.38))
    return out


def scene_million():
    objs = [
        ("floor", floor, diffuse((0.5, 0.5, 0.5))),
        ("diffuse-spheres", lambda: spheres(_grid(0)), diffuse((0.65, 0.55, 0.4))),
        ("copper-spheres", lambda: spheres(_grid(1)), conductor("Cu", 0.15)),
    ]
    return {"name": "million", "title": "1.15 M triangles (36 spheres), sky + point light, maxdepth 8",
            "eye": (0, -6.5, 4.0), "look": (0, 0, 0.2), "up": (0, 0, 1), "fov": 40.0, "maxdepth": 8,
            "lights": [{"type": "constant", "L": (0.25, 0.3, 0.4)},
                       {"type": "point", "from": (2.0, -3.0, 5.0), "I": (30.0, 27.0, 22.0)}],
            "objects": objs}


SCENES = {s["name"]: s for s in (scene_cornell(), scene_metals(), scene_glass(), scene_million())}


# --- files ---------------------------------------------------------------------------------------

def _mesh_of(obj):
    m = obj[1]()
    if len(m) == 2:   # (pos, idx): flat
        return m[0], None, None, m[1]
    return m


def write_meshes(scene, mesh_dir):
    """Write each object's PLY (once: kept if it exists). Returns {name: (path, triangles)}."""
    os.makedirs(mesh_dir, exist_ok=True)
    out = {}
    for obj in scene["objects"]:
        path = os.path.join(mesh_dir, f"{scene['name']}-{obj[0]}.ply")
        if not os.path.exists(path):
            pos, nrm, uv, idx = _mesh_of(obj)
            if uv is None:
                _write_ply_nouv(path, pos, idx)
            else:
                gmeshes.write_ply(path, pos, nrm, uv, idx)
        with open(path, "rb") as f:
            head = f.read(600).decode("ascii", "replace")
        tri = int(head.split("element face ")[1].split()[0])
        out[obj[0]] = (path, tri)
    return out


def _write_ply_nouv(path, pos, idx):
    header = ["ply", "format binary_little_endian 1.0", "comment kettle bench/peers/peer_scenes.py",
              f"element vertex {len(pos)}", "property float x", "property float y", "property float z",
              f"element face {len(idx)}", "property list uchar int vertex_indices", "end_header"]
    faces = np.zeros(len(idx), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    faces["n"] = 3
    faces["i"] = idx.astype(np.int32)
    with open(path, "wb") as f:
        f.write(("\n".join(header) + "\n").encode("ascii"))
        f.write(np.ascontiguousarray(pos.astype("<f4")).tobytes())
        f.write(faces.tobytes())


def _v(t):
    return " ".join(f"{x:.9g}" for x in t)


# --samplers of bench/peers/peers.py: (kettle's Sampler, Mitsuba's sampler plugin) for each choice.
# "stratified": each renderer's (0,2)-sequence sampler, kettle's padded Owen-scrambled Sobol and
# Mitsuba 3's ldsampler (padded (0,2)-sequences too); "defaults": what each does unasked, pbrt-v4's
# zsobol (kettle's Sobol) and Mitsuba's independent.
SAMPLERS = {"independent": ("independent", "independent"), "stratified": ("zsobol", "ldsampler"),
            "defaults": ("zsobol", "independent")}


def kettle_text(scene, width, height, mesh_dir, samplers="independent"):
    paths = write_meshes(scene, mesh_dir)
    L = [f"# bench/peers: {scene['name']} ({scene['title']}). Written by bench/peers/peer_scenes.py.",
         f"LookAt {_v(scene['eye'])}   {_v(scene['look'])}   {_v(scene['up'])}",
         f'Camera "perspective" "float fov" [ {scene["fov"]:g} ]',
         f'Film "rgb" "integer xresolution" [ {width} ] "integer yresolution" [ {height} ]',
         f'Sampler "{SAMPLERS[samplers][0]}" "integer pixelsamples" [ 16 ]',
         f'Integrator "path" "integer maxdepth" [ {scene["maxdepth"]} ]',
         'PixelFilter "box"', "", "WorldBegin"]
    for l in scene["lights"]:
        if l["type"] == "envmap":
            L.append(f'LightSource "infinite" "string filename" [ "{os.path.join(ROOT, l["filename"])}" ] "float scale" [ {l["scale"]:g} ]')
        elif l["type"] == "constant":
            L.append(f'LightSource "infinite" "rgb L" [ {_v(l["L"])} ]')
        elif l["type"] == "point":
            L.append(f'LightSource "point" "point3 from" [ {_v(l["from"])} ] "rgb I" [ {_v(l["I"])} ]')
        else:
            raise ValueError(l)
    for obj in scene["objects"]:
        name, mat = obj[0], obj[2]
        emission = obj[3] if len(obj) > 3 else None
        L.append("AttributeBegin")
        if mat["type"] == "diffuse":
            L.append(f'  Material "diffuse" "rgb reflectance" [ {_v(mat["reflectance"])} ]')
        elif mat["type"] == "conductor":
            m = METALS[mat["metal"]]
            L.append(f'  Material "conductor" "rgb eta" [ {_v(m["eta"])} ] "rgb k" [ {_v(m["k"])} ]'
                     f' "float roughness" {mat["alpha"]:g} "bool remaproughness" false')
        elif mat["type"] == "dielectric":
            L.append(f'  Material "dielectric" "float eta" {mat["eta"]:g}')
        if emission is not None:
            L.append(f'  AreaLightSource "diffuse" "rgb L" [ {_v(emission)} ]')
        L.append(f'  Shape "plymesh" "string filename" "{paths[name][0]}"')
        L.append("AttributeEnd")
    return "\n".join(L) + "\n"


def write_kettle_scene(scene, width, height, path, mesh_dir, samplers="independent"):
    with open(path, "w") as f:
        f.write(kettle_text(scene, width, height, mesh_dir, samplers))
    return path


def triangles(scene, mesh_dir):
    return sum(t for _, t in write_meshes(scene, mesh_dir).values())


_ENV_CACHE = {}


def mitsuba_dict(scene, width, height, mesh_dir, samplers="independent"):
    """Mitsuba 3's version (call after mitsuba's variant is set). The image is mirrored left-right."""
    import mitsuba as mi
    import cases as gcases   # bench/glints-peer: the env map's orientation and texel replication
    T = mi.ScalarTransform4f
    paths = write_meshes(scene, mesh_dir)
    d = {
        "type": "scene",
        "integrator": {"type": "path", "max_depth": scene["maxdepth"] + 1, "hide_emitters": False},
        "sensor": {
            "type": "perspective", "fov": scene["fov"], "fov_axis": "smaller",
            "to_world": T().look_at(origin=list(scene["eye"]), target=list(scene["look"]), up=list(scene["up"])),
            "film": {"type": "hdrfilm", "width": width, "height": height, "rfilter": {"type": "box"},
                     "pixel_format": "rgb", "component_format": "float32"},
            "sampler": {"type": SAMPLERS[samplers][1], "sample_count": 1},
        },
    }
    for i, l in enumerate(scene["lights"]):
        if l["type"] == "envmap":
            if l["filename"] not in _ENV_CACHE:
                _ENV_CACHE[l["filename"]] = gcases.mitsuba_envmap_data(os.path.join(ROOT, l["filename"]))
            d[f"light{i}"] = {"type": "envmap", "bitmap": mi.Bitmap(_ENV_CACHE[l["filename"]]), "scale": l["scale"],
                              "to_world": T(gcases.ENV_TO_WORLD)}
        elif l["type"] == "constant":
            d[f"light{i}"] = {"type": "constant", "radiance": {"type": "rgb", "value": list(l["L"])}}
        elif l["type"] == "point":
            d[f"light{i}"] = {"type": "point", "position": list(l["from"]),
                              "intensity": {"type": "rgb", "value": list(l["I"])}}
    for obj in scene["objects"]:
        name, mat = obj[0], obj[2]
        emission = obj[3] if len(obj) > 3 else None
        if mat["type"] == "diffuse":
            bsdf = {"type": "diffuse", "reflectance": {"type": "rgb", "value": list(mat["reflectance"])}}
        elif mat["type"] == "conductor":
            m = METALS[mat["metal"]]
            bsdf = {"type": "roughconductor", "distribution": "ggx", "alpha": mat["alpha"], "sample_visible": True,
                    "eta": {"type": "rgb", "value": list(m["eta"])}, "k": {"type": "rgb", "value": list(m["k"])}}
        else:
            bsdf = {"type": "dielectric", "int_ior": mat["eta"], "ext_ior": 1.0}
        shape = {"type": "ply", "filename": paths[name][0], "bsdf": bsdf}
        if emission is not None:
            shape["emitter"] = {"type": "area", "radiance": {"type": "rgb", "value": list(emission)}}
        d["shape-" + name] = shape
    return d


if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "build", "peers", "scenes")
    os.makedirs(out, exist_ok=True)
    for s in SCENES.values():
        p = write_kettle_scene(s, 256, 256, os.path.join(out, s["name"] + ".pbrt"), os.path.join(out, "meshes"))
        print(p, triangles(s, os.path.join(out, "meshes")), "triangles")
