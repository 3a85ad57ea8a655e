// Shape geometry: the tessellated sphere, and moving object-space meshes into world space.
#pragma once

#include "scene/scene.h"

#include <glm/glm.hpp>

#include <cmath>

namespace kettle {

// True when every component of a glm vector or matrix (float or double) is finite.
inline bool allFinite(float x) { return std::isfinite(x); }
inline bool allFinite(double x) { return std::isfinite(x); }
template <typename T>
bool allFinite(const T& v) {
    for (int i = 0; i < T::length(); ++i)
        if (!allFinite(v[i])) return false;
    return true;
}

// Sphere tessellation: a UV sphere with 2-degree steps in both angles, kSphereThetaBands bands
// from pole to pole and kSpherePhiSegments segments around, 2 * 180 * 89 = 32,040 triangles.
// Every vertex lies on the sphere; the flat facets come at most 3.05e-4 * radius inside it (the
// facets nearest the equator; less toward the poles).
constexpr int kSphereThetaBands = 90;
constexpr int kSpherePhiSegments = 180;
constexpr int kSphereTriangles = 2 * kSpherePhiSegments * (kSphereThetaBands - 1);
constexpr float kSphereMaxRelativeError = 3.05e-4f;

// An object-space sphere of `radius` about the origin, pbrt-v4's parameterisation:
// phi = atan2(y, x) in [0, 2 pi), theta = acos(z / r), u = phi / (2 pi), v = 1 - theta / pi
// (v = 0 at z = -r, as pbrt's full sphere has v = (theta - thetaZMin) / (thetaZMax - thetaZMin)).
// Normals are the exact unit sphere normals; triangles wind counter-clockwise seen from outside.
// Watertight: neighbouring triangles share vertices, except along the u = 0/1 seam and at the
// poles, where uv needs its own vertices; those copies have bit-identical positions, so no ray
// can slip between triangles.
SceneMesh makeSphereMesh(float radius);

// Moves an object-space mesh into world space: positions by `worldFromObject` (with the divide by
// w for projective matrices), normals by its inverse transpose, renormalised. If the transform
// swaps handedness, the winding of every triangle is reversed, so that the counter-clockwise
// geometric normal cross(p1 - p0, p2 - p0) in world space is the one pbrt-v4 uses (pbrt flips its
// geometric normal when transformSwapsHandedness). `reverseOrientation` (pbrt's
// ReverseOrientation) flips the normals and reverses the winding once more, so the winding ends
// up encoding reverseOrientation XOR swapsHandedness, as pbrt-v4's geometric normal does. Throws
// SceneError at `loc` for a singular or non-finite transform, or if a transformed position or
// normal is not finite.
void transformMesh(SceneMesh& mesh, const glm::mat4& worldFromObject, const SourceLoc& loc,
                   bool reverseOrientation = false);

}  // namespace kettle
