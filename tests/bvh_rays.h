// Ray sets for BVH tests (tests/bvh_test.cpp, tests/oclgrind/kernel_cases.cpp): random rays and
// rays aimed exactly at vertices and edges or grazing along them, where traversal bugs and leaky
// intersection tests show.
#pragma once

#include "bench/test_mesh.h"
#include "shared/types.h"

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace kettle::test {

struct RaySet {
    std::vector<dev::RayRecord> rays;
    std::vector<float> targetDistance;  // > 0: the ray is aimed at a surface point this far away
};

inline dev::RayRecord ray(glm::vec3 o, glm::vec3 d, float tmin = 0.0f, float tmax = INFINITY) {
    return {{o.x, o.y, o.z, tmin}, {d.x, d.y, d.z, tmax}};
}

// Ray kinds, cycling: random rays (some with a finite [tmin, tmax]); rays from outside aimed at a
// vertex or an edge midpoint (ties between the triangles that share them); rays grazing along an
// edge; and rays from inside the closed tube through a vertex or an edge of the ring around them,
// which a watertight test must never let through.
inline RaySet makeRays(const IndexedMesh& mesh, int around, size_t count) {
    std::mt19937 rng(1234);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (auto& p : mesh.positions) { lo = glm::min(lo, p); hi = glm::max(hi, p); }
    glm::vec3 centre = 0.5f * (lo + hi);
    float radius = glm::length(hi - lo);
    auto outside = [&] {  // a point on a sphere around the mesh
        float z = 2.0f * U(rng) - 1.0f, phi = 6.2831853f * U(rng), r = std::sqrt(1.0f - z * z);
        return centre + radius * glm::vec3(r * std::cos(phi), r * std::sin(phi), z);
    };
    auto vertex = [&](size_t tri, int k) { return mesh.positions[mesh.indices[3 * tri + k]]; };
    size_t rings = mesh.positions.size() / around;
    RaySet set;
    for (size_t i = 0; i < count; ++i) {
        size_t tri = std::min(mesh.triangleCount() - 1, (size_t)(U(rng) * mesh.triangleCount()));
        int kind = (int)(i % 10);
        if (kind < 3) {
            glm::vec3 o = lo + (hi - lo) * glm::vec3(U(rng), U(rng), U(rng));
            glm::vec3 d = glm::normalize(outside() - centre);
            bool window = kind == 2;
            set.rays.push_back(ray(o, d, window ? 0.1f : 0.0f, window ? 0.5f * radius : INFINITY));
            set.targetDistance.push_back(0.0f);
        } else if (kind < 5) {
            glm::vec3 target = kind == 3 ? vertex(tri, (int)(i % 3)) : 0.5f * (vertex(tri, 0) + vertex(tri, 1));
            glm::vec3 o = outside();
            set.rays.push_back(ray(o, glm::normalize(target - o)));
            set.targetDistance.push_back(0.0f);
        } else if (kind < 6) {
            glm::vec3 a = vertex(tri, 0), b = vertex(tri, 1);
            glm::vec3 d = glm::normalize(b - a);
            set.rays.push_back(ray(a - 0.3f * d, d));
            set.targetDistance.push_back(0.0f);
        } else {
            size_t ring = std::min(rings - 1, (size_t)(U(rng) * rings));
            glm::vec3 c(0.0f);  // the ring's mean: inside the tube
            for (int j = 0; j < around; ++j) c += mesh.positions[ring * around + j];
            c /= (float)around;
            int j = (int)(U(rng) * around) % around;
            glm::vec3 a = mesh.positions[ring * around + j];
            glm::vec3 b = mesh.positions[((ring + 1) % rings) * around + j];
            glm::vec3 target = kind < 8 ? a : 0.5f * (a + b);
            set.rays.push_back(ray(c, glm::normalize(target - c)));
            set.targetDistance.push_back(glm::length(target - c));
        }
    }
    return set;
}

}  // namespace kettle::test
