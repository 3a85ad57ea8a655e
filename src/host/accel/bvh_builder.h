// Host BVH builder: a binary tree by binned SAH over triangle bounds, collapsed into the device's
// four-child layout (shared/types.h BvhNode: each node holds its children's boxes in SoA lanes,
// leaves are triangle ranges), by repeatedly opening the child with the largest surface area.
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
    int maxDepth = 40;        // binary depth of the leaves, at most BVH_MAX_DEPTH (shared/types.h):
                              // the 4-wide tree then has at most that many inner levels
};

struct Bvh {
    std::vector<dev::BvhNode> nodes;  // nodes[0] is the root
    std::vector<uint32_t> order;      // order[i] = input triangle at BVH position i
    int depth = 0;                    // deepest leaf of the binary tree
    int wideDepth = 0;                // levels of 4-wide inner nodes (root = 1), <= BVH_MAX_DEPTH
    double sahCost = 0.0;             // SAH cost of the 4-wide tree relative to the root box:
                                      // node visits + triangle tests of a random ray
};

// positions: three vertices per triangle (triangle i = positions[3i .. 3i+2]). Degenerate and
// zero-area triangles are kept (they never report a hit). An empty input yields a tree with one
// degenerate leaf pointing at nothing useful: the caller must supply at least one triangle.
// Throws std::invalid_argument for options.maxDepth outside [0, BVH_MAX_DEPTH].
Bvh buildBvh(const std::vector<glm::vec3>& positions, const BvhBuildOptions& options = {});

}  // namespace kettle
