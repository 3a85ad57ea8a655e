// Host BVH builder: binned SAH over triangle bounds, flattened to the device's two-child layout
// (shared/types.h BvhNode: each node holds both children's boxes, leaves are triangle ranges).
#pragma once

#include "shared/types.h"

#include <glm/glm.hpp>

#include <cstdint>
#include <vector>

namespace kettle {

struct BvhBuildOptions {
    int maxLeafSize = 4;      // a range larger than this is always split
    int binCount = 32;        // SAH bins per axis
    float traversalCost = 1.0f;  // relative to one triangle test
    int maxDepth = 60;        // keeps the device traversal stack (64) from overflowing
};

struct Bvh {
    std::vector<dev::BvhNode> nodes;  // nodes[0] is the root
    std::vector<uint32_t> order;      // order[i] = input triangle at BVH position i
    int depth = 0;                    // deepest leaf
    double sahCost = 0.0;             // SAH cost of the tree, relative to the root box
};

// positions: three vertices per triangle (triangle i = positions[3i .. 3i+2]). Degenerate and
// zero-area triangles are kept (they never report a hit). An empty input yields a tree with one
// degenerate leaf pointing at nothing useful: the caller must supply at least one triangle.
Bvh buildBvh(const std::vector<glm::vec3>& positions, const BvhBuildOptions& options = {});

}  // namespace kettle
