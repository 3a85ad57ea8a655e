"""The two glinty shapes of the benchmark as binary PLY files, identical for kettle and Mitsuba 3.

- plane.ply: the 2.4 x 2.4 plate of scenes/glints.pbrt, 2 triangles, uv (0,0)..(1,1) with u along
  +x and v along +y, no normals (flat).
- sphere.ply: kettle's own tessellation of `Shape "sphere"` (src/host/scene/shapes.cpp,
  makeSphereMesh) re-derived here: 90 theta bands x 180 phi segments (2-degree steps), theta from
  +z, u = phi / 2 pi (phi from +x towards +y), v = 1 - theta / pi (1 at the north pole, pbrt's
  convention), per-vertex unit normals, one pole vertex per segment with u at the segment centre,
  a seam copy with u = 1 on every inner ring, counter-clockwise seen from outside.
  Radius 1 at the origin: the scenes scale and translate it.

Both renderers read the same file, so the triangles, normals and uv are identical by construction.
"""
import math
import struct

import numpy as np

N_THETA = 90   # kSphereThetaBands
N_PHI = 180    # kSpherePhiSegments


def sphere_mesh(radius=1.0):
    pos, nrm, uv = [], [], []

    def add(unit, u, v):
        pos.append(tuple(c * radius for c in unit))
        nrm.append(unit)
        uv.append((u, v))
        return len(pos) - 1

    north = [add((0.0, 0.0, 1.0), (j + 0.5) / N_PHI, 1.0) for j in range(N_PHI)]
    ring = [None] * (N_THETA + 1)
    for i in range(1, N_THETA):
        theta = math.pi * i / N_THETA
        st, ct = math.sin(theta), math.cos(theta)
        v = 1.0 - i / N_THETA
        r = []
        for j in range(N_PHI):
            phi = 2.0 * math.pi * j / N_PHI
            r.append(add((st * math.cos(phi), st * math.sin(phi), ct), j / N_PHI, v))
        first = r[0]
        pos.append(pos[first])
        nrm.append(nrm[first])
        uv.append((1.0, v))
        r.append(len(pos) - 1)
        ring[i] = r
    south = [add((0.0, 0.0, -1.0), (j + 0.5) / N_PHI, 0.0) for j in range(N_PHI)]

    idx = []
    for j in range(N_PHI):
        idx.append((north[j], ring[1][j], ring[1][j + 1]))
    for i in range(1, N_THETA - 1):
        for j in range(N_PHI):
            a, b, c, d = ring[i][j], ring[i][j + 1], ring[i + 1][j], ring[i + 1][j + 1]
            idx.append((a, c, d))
            idx.append((a, d, b))
    for j in range(N_PHI):
        idx.append((ring[N_THETA - 1][j], south[j], ring[N_THETA - 1][j + 1]))
    return (np.array(pos, np.float32), np.array(nrm, np.float32), np.array(uv, np.float32),
            np.array(idx, np.uint32))


def plane_mesh(half=1.2):
    pos = np.array([[-half, -half, 0], [half, -half, 0], [half, half, 0], [-half, half, 0]], np.float32)
    uv = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], np.float32)
    idx = np.array([[0, 1, 2], [0, 2, 3]], np.uint32)
    return pos, None, uv, idx


def write_ply(path, pos, nrm, uv, idx):
    props = ["x", "y", "z"] + (["nx", "ny", "nz"] if nrm is not None else []) + ["u", "v"]
    header = ["ply", "format binary_little_endian 1.0", "comment kettle bench/glints-peer/meshes.py",
              f"element vertex {len(pos)}"]
    header += [f"property float {p}" for p in props]
    header += [f"element face {len(idx)}", "property list uchar int vertex_indices", "end_header"]
    cols = [pos] + ([nrm] if nrm is not None else []) + [uv]
    verts = np.ascontiguousarray(np.concatenate(cols, axis=1).astype("<f4"))
    faces = np.zeros(len(idx), dtype=[("n", "u1"), ("i", "<i4", (3,))])
    faces["n"] = 3
    faces["i"] = idx.astype(np.int32)
    with open(path, "wb") as f:
        f.write(("\n".join(header) + "\n").encode("ascii"))
        f.write(verts.tobytes())
        f.write(faces.tobytes())


def write_all(directory):
    import os
    os.makedirs(directory, exist_ok=True)
    out = {}
    for name, mesh in (("plane", plane_mesh()), ("sphere", sphere_mesh())):
        path = os.path.join(directory, name + ".ply")
        write_ply(path, *mesh)
        out[name] = path
    return out


if __name__ == "__main__":
    import os
    import sys
    d = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "meshes")
    for k, v in write_all(d).items():
        print(k, v)
