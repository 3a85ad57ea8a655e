#!/usr/bin/env python3
"""The media benchmark's scenes: writes bench/media/scenes/CASE.pbrt (run it, or imported by
error_vs_time.py, which rewrites them on every run so they always match this file).

Cases (all 120x160 by default, box pixel filter, no surfaces unless stated):
  plume-inside-ss   the plume (data/volumes/plume-64.vdb, sigma_s 4, sigma_a 0.05, g 0.4 as
                    scenes/steam.pbrt), a white point light inside it, maxdepth 1 (single scattering)
  plume-inside-ms   the same, maxdepth 8 (multiple scattering)
  fog-box           a homogeneous box of fog (1 x 1 x 1.4, sigma_s 1.5, sigma_a 0.05: ~1.5-2.1 mean
                    free paths across) behind an "interface" box, point light inside, on a grey floor,
                    maxdepth 8
  plume-far         the plume lit only by a point light ~6 units away (well outside), over a dark
                    floor (reflectance 0.2, z = 0), maxdepth 8
  plume-env         the plume lit only by a constant infinite light (L = 1), same floor, maxdepth 8
The plume cases have no boundary shape: the camera's medium is the grid's (zero outside), as in
scenes/steam.pbrt. plume-inside-ss is also the Cycles peer's scene (cycles_peer.py builds the same).
"""
import os

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SCENES = os.path.join(HERE, "scenes")
VDB = os.path.join(ROOT, "data", "volumes", "plume-64.vdb")

# Shared with cycles_peer.py: the plume, the camera, the inside light.
SIGMA_S, SIGMA_A, G = 4.0, 0.05, 0.4
EYE, TARGET, UP = (0.48, -2.4, 0.95), (0.48, 0.48, 0.85), (0, 0, 1)
FOV = 42.0                      # degrees, across the shorter image axis (pbrt)
WIDTH, HEIGHT = 120, 160
LIGHT_INSIDE = (0.48, 0.5, 0.55)
I_INSIDE = 3.0                  # W/sr, white
LIGHT_FAR = (4.5, -3.0, 3.0)    # ~6.4 from the plume's centre, outside the grid
I_FAR = 40.0
L_ENV = 1.0

CASES = ("plume-inside-ss", "plume-inside-ms", "fog-box", "plume-far", "plume-env")


def header(maxdepth, width, height, medium_lines, camera_medium):
    return (f"{medium_lines}"
            f"MediumInterface \"\" \"{camera_medium}\"\n" if camera_medium else f"{medium_lines}") + (
        f"LookAt {EYE[0]} {EYE[1]} {EYE[2]}  {TARGET[0]} {TARGET[1]} {TARGET[2]}  {UP[0]} {UP[1]} {UP[2]}\n"
        f"Camera \"perspective\" \"float fov\" {FOV}\n"
        f"Film \"rgb\" \"integer xresolution\" {width} \"integer yresolution\" {height} \"string filename\" \"out.exr\"\n"
        f"Sampler \"zsobol\" \"integer pixelsamples\" 16\n"
        f"PixelFilter \"box\"\n"
        f"Integrator \"volpath\" \"integer maxdepth\" {maxdepth}\n"
        f"WorldBegin\n")


def plume_medium():
    rel = os.path.relpath(VDB, SCENES)
    return (f"MakeNamedMedium \"steam\" \"string type\" \"nanovdb\" \"string filename\" \"{rel}\"\n"
            f"    \"rgb sigma_a\" [{SIGMA_A} {SIGMA_A} {SIGMA_A}] \"rgb sigma_s\" [{SIGMA_S} {SIGMA_S} {SIGMA_S}] \"float g\" {G}\n")


def scene_text(case, width=WIDTH, height=HEIGHT):
    if case.startswith("plume"):
        maxdepth = 1 if case == "plume-inside-ss" else 8
        s = f"# bench/media case {case} (written by bench/media/cases.py)\n"
        s += header(maxdepth, width, height, plume_medium(), "steam")
        s += "MediumInterface \"steam\" \"steam\"\n"
        if case.startswith("plume-inside"):
            s += f"LightSource \"point\" \"rgb I\" [{I_INSIDE} {I_INSIDE} {I_INSIDE}] \"point3 from\" [{LIGHT_INSIDE[0]} {LIGHT_INSIDE[1]} {LIGHT_INSIDE[2]}]\n"
        elif case == "plume-far":
            s += f"LightSource \"point\" \"rgb I\" [{I_FAR} {I_FAR} {I_FAR}] \"point3 from\" [{LIGHT_FAR[0]} {LIGHT_FAR[1]} {LIGHT_FAR[2]}]\n"
        elif case == "plume-env":
            s += f"LightSource \"infinite\" \"rgb L\" [{L_ENV} {L_ENV} {L_ENV}]\n"
        if case in ("plume-far", "plume-env"):
            # A dark table top (as scenes/steam.pbrt), so the plume is not a white furnace.
            s += "Material \"diffuse\" \"rgb reflectance\" [0.2 0.2 0.2]\n"
            s += "Shape \"trianglemesh\" \"point3 P\" [-3 -3 0  4 -3 0  4 4 0  -3 4 0] \"integer indices\" [0 1 2 0 2 3]\n"
        return s
    if case == "fog-box":
        s = f"# bench/media case {case} (written by bench/media/cases.py)\n"
        med = ("MakeNamedMedium \"fog\" \"string type\" \"homogeneous\" \"rgb sigma_a\" [0.05 0.05 0.05] "
               "\"rgb sigma_s\" [1.5 1.5 1.5] \"float g\" 0.3\n")
        s += header(8, width, height, med, None)
        s += "LightSource \"point\" \"rgb I\" [1 1 1] \"point3 from\" [0.48 0.5 0.55]\n"
        # The floor: no medium on either side.
        s += "AttributeBegin\nMaterial \"diffuse\" \"rgb reflectance\" [0.4 0.4 0.4]\n"
        s += "Shape \"trianglemesh\" \"point3 P\" [-3 -3 0  4 -3 0  4 4 0  -3 4 0] \"integer indices\" [0 1 2 0 2 3]\nAttributeEnd\n"
        # The fog box [-0.02, 0.98] x [0, 1] x [0.001, 1.4], normals outward, fog inside.
        x0, x1, y0, y1, z0, z1 = -0.02, 0.98, 0.0, 1.0, 0.001, 1.4
        P = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
             (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
        quads = [(0, 3, 2, 1), (4, 5, 6, 7), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (3, 0, 4, 7)]
        idx = []
        for a, b, c, d in quads:
            idx += [a, b, c, a, c, d]
        s += "AttributeBegin\nMediumInterface \"fog\" \"\"\nMaterial \"interface\"\n"
        s += "Shape \"trianglemesh\" \"point3 P\" [" + "  ".join(" ".join(f"{v:g}" for v in p) for p in P) + "]\n"
        s += "    \"integer indices\" [" + " ".join(map(str, idx)) + "]\nAttributeEnd\n"
        return s
    raise ValueError(case)


def write_all(width=WIDTH, height=HEIGHT, cases=CASES):
    os.makedirs(SCENES, exist_ok=True)
    paths = {}
    for c in cases:
        p = os.path.join(SCENES, c + ".pbrt")
        text = scene_text(c, width, height)
        if not os.path.exists(p) or open(p).read() != text:
            with open(p, "w") as f:
                f.write(text)
        paths[c] = p
    return paths


if __name__ == "__main__":
    for c, p in write_all().items():
        print(p)
