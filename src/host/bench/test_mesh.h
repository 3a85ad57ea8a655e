// Deterministic meshes for the BVH test and benchmark: a closed, watertight (2,3) torus-knot
// tube with bumps, shared vertices, smooth and curved everywhere — the kind of mesh a modeller
// exports, with long thin triangles along the tube and many close, overlapping boxes.
#pragma once

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace kettle {

struct IndexedMesh {
    std::vector<glm::vec3> positions;
    std::vector<uint32_t> indices;  // three per triangle

    size_t triangleCount() const { return indices.size() / 3; }
    // Three positions per triangle, the layout buildBvh and flattenTriangles take.
    std::vector<glm::vec3> triangleSoup() const;
};

// 2 * along * around triangles (along >= 8, around >= 3).
IndexedMesh makeKnotMesh(int along, int around);

}  // namespace kettle
