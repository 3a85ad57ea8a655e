#include "accel/bvh_builder.h"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

namespace kettle {
namespace {

struct Box {
    glm::vec3 lo{std::numeric_limits<float>::infinity()};
    glm::vec3 hi{-std::numeric_limits<float>::infinity()};
    void grow(const glm::vec3& p) { lo = glm::min(lo, p); hi = glm::max(hi, p); }
    void grow(const Box& b) { lo = glm::min(lo, b.lo); hi = glm::max(hi, b.hi); }
    bool empty() const { return lo.x > hi.x; }
    float area() const {
        if (empty()) return 0.0f;
        glm::vec3 d = hi - lo;
        return 2.0f * (d.x * d.y + d.y * d.z + d.z * d.x);
    }
};

struct BuildNode {
    Box box;
    int left = -1, right = -1;  // children in the build array; -1 for a leaf
    int first = 0, count = 0;   // leaf range in the reordered triangle list
};

class Builder {
public:
    Builder(const std::vector<glm::vec3>& positions, const BvhBuildOptions& o) : opt_(o) {
        size_t n = positions.size() / 3;
        boxes_.resize(n);
        centroids_.resize(n);
        refs_.resize(n);
        for (size_t i = 0; i < n; ++i) {
            for (int k = 0; k < 3; ++k) boxes_[i].grow(positions[3 * i + k]);
            centroids_[i] = 0.5f * (boxes_[i].lo + boxes_[i].hi);
            refs_[i] = (uint32_t)i;
        }
    }

    int build(int first, int count, int depth) {
        int index = (int)nodes_.size();
        nodes_.emplace_back();
        Box box, centroidBox;
        for (int i = first; i < first + count; ++i) {
            box.grow(boxes_[refs_[i]]);
            centroidBox.grow(centroids_[refs_[i]]);
        }
        nodes_[index].box = box;
        maxDepth_ = std::max(maxDepth_, depth);

        int mid = -1;
        if (count > 1 && depth < opt_.maxDepth) mid = split(first, count, box, centroidBox);
        if (mid < 0) {
            nodes_[index].first = first;
            nodes_[index].count = count;
            return index;
        }
        int l = build(first, mid - first, depth + 1);
        int r = build(mid, first + count - mid, depth + 1);
        nodes_[index].left = l;
        nodes_[index].right = r;
        return index;
    }

    Bvh flatten() const {
        Bvh bvh;
        bvh.depth = maxDepth_;
        bvh.order = refs_;
        float rootArea = std::max(nodes_[0].box.area(), 1e-30f);
        // The root is always an inner node on the device; a single-leaf tree becomes its one lane.
        std::vector<int> rootChildren = nodes_[0].left < 0 ? std::vector<int>{0} : openChildren(0);
        bvh.nodes.emplace_back();
        fill(bvh, 0, rootChildren, rootArea, 1);
        // The device's traversal stack is sized for BVH_MAX_DEPTH levels: a deeper tree would
        // overflow it. maxDepth bounds it; this is the check that the collapse kept that bound.
        if (bvh.wideDepth > BVH_MAX_DEPTH)
            throw std::logic_error("buildBvh: the 4-wide tree has " + std::to_string(bvh.wideDepth) +
                                   " levels, more than BVH_MAX_DEPTH");
        return bvh;
    }

private:
    // The (up to 4) children a 4-wide node gets from binary node `i`: start with its two, then
    // keep replacing the inner one with the largest surface area by its own two children.
    std::vector<int> openChildren(int i) const {
        std::vector<int> c{nodes_[i].left, nodes_[i].right};
        while (c.size() < (size_t)BVH_WIDTH) {
            int best = -1;
            float bestArea = -1.0f;
            for (size_t k = 0; k < c.size(); ++k)
                if (nodes_[c[k]].left >= 0 && nodes_[c[k]].box.area() > bestArea) {
                    bestArea = nodes_[c[k]].box.area();
                    best = (int)k;
                }
            if (best < 0) break;
            int opened = c[best];
            c[best] = nodes_[opened].left;
            c.push_back(nodes_[opened].right);
        }
        return c;
    }

    // Writes the 4-wide node at `index`, whose lanes are the binary nodes `children`, and
    // everything below it, depth-first. Adds its share to the SAH cost.
    void fill(Bvh& bvh, int index, const std::vector<int>& children, float rootArea, int level) const {
        bvh.wideDepth = std::max(bvh.wideDepth, level);
        dev::BvhNode n;
        float* lo[3] = {&n.lo_x.x, &n.lo_y.x, &n.lo_z.x};
        float* hi[3] = {&n.hi_x.x, &n.hi_y.x, &n.hi_z.x};
        int32_t* child = &n.child.x;
        int32_t* count = &n.count.x;
        for (int k = 0; k < BVH_WIDTH; ++k) {
            child[k] = -1;  // empty lane: the traversal masks it out
            count[k] = 0;
            for (int a = 0; a < 3; ++a) lo[a][k] = hi[a][k] = 0.0f;
        }
        std::vector<int> innerLanes;
        Box box;
        for (size_t k = 0; k < children.size(); ++k) {
            const BuildNode& c = nodes_[children[k]];
            box.grow(c.box);
            for (int a = 0; a < 3; ++a) {
                lo[a][k] = c.box.empty() ? 0.0f : c.box.lo[a];
                hi[a][k] = c.box.empty() ? 0.0f : c.box.hi[a];
            }
            if (c.left < 0) {
                child[k] = c.first;
                count[k] = std::max(c.count, 1);
                bvh.sahCost += c.count * c.box.area() / rootArea;
            } else {
                innerLanes.push_back((int)k);
            }
        }
        // One visit of this node tests all its boxes at once.
        bvh.sahCost += opt_.traversalCost * box.area() / rootArea;
        for (int k : innerLanes) {
            child[k] = (int)bvh.nodes.size();
            bvh.nodes.emplace_back();
        }
        bvh.nodes[index] = n;
        for (int k : innerLanes) fill(bvh, child[k], openChildren(children[k]), rootArea, level + 1);
    }

    // Partitions refs_[first, first+count) by the best SAH plane; returns the first index of the
    // right part, or -1 to make a leaf.
    int split(int first, int count, const Box& box, const Box& centroidBox) {
        const int bins = opt_.binCount;
        float bestCost = std::numeric_limits<float>::infinity();
        int bestAxis = -1, bestBin = -1;
        std::vector<Box> binBox(bins), rightBox(bins);
        std::vector<int> binCount(bins), rightCount(bins);
        for (int axis = 0; axis < 3; ++axis) {
            float lo = centroidBox.lo[axis], extent = centroidBox.hi[axis] - lo;
            if (!(extent > 0.0f)) continue;
            float scale = bins / extent;
            std::fill(binBox.begin(), binBox.end(), Box());
            std::fill(binCount.begin(), binCount.end(), 0);
            for (int i = first; i < first + count; ++i) {
                int b = std::min(bins - 1, (int)((centroids_[refs_[i]][axis] - lo) * scale));
                binBox[b].grow(boxes_[refs_[i]]);
                binCount[b]++;
            }
            Box acc;
            int accCount = 0;
            for (int b = bins - 1; b > 0; --b) {
                acc.grow(binBox[b]);
                accCount += binCount[b];
                rightBox[b] = acc;
                rightCount[b] = accCount;
            }
            acc = Box();
            accCount = 0;
            for (int b = 0; b < bins - 1; ++b) {  // plane between bin b and b+1
                acc.grow(binBox[b]);
                accCount += binCount[b];
                if (accCount == 0 || rightCount[b + 1] == 0) continue;
                float cost = acc.area() * accCount + rightBox[b + 1].area() * rightCount[b + 1];
                if (cost < bestCost) {
                    bestCost = cost;
                    bestAxis = axis;
                    bestBin = b;
                }
            }
        }
        float area = std::max(box.area(), 1e-30f);
        float leafCost = (float)count;
        float splitCost = opt_.traversalCost + bestCost / area;
        if (bestAxis < 0) {
            // All centroids coincide: SAH cannot separate them; halve the range if it is too big.
            return count > opt_.maxLeafSize ? first + count / 2 : -1;
        }
        if (count <= opt_.maxLeafSize && leafCost <= splitCost) return -1;
        float lo = centroidBox.lo[bestAxis];
        float scale = bins / (centroidBox.hi[bestAxis] - lo);
        auto mid = std::partition(refs_.begin() + first, refs_.begin() + first + count, [&](uint32_t r) {
            return std::min(bins - 1, (int)((centroids_[r][bestAxis] - lo) * scale)) <= bestBin;
        });
        return (int)(mid - refs_.begin());
    }

    BvhBuildOptions opt_;
    std::vector<Box> boxes_;
    std::vector<glm::vec3> centroids_;
    std::vector<uint32_t> refs_;
    std::vector<BuildNode> nodes_;
    int maxDepth_ = 0;
};

}  // namespace

Bvh buildBvh(const std::vector<glm::vec3>& positions, const BvhBuildOptions& options) {
    if (positions.empty() || positions.size() % 3 != 0)
        throw std::invalid_argument("buildBvh: need a positive multiple of 3 positions");
    if (options.maxDepth < 0 || options.maxDepth > BVH_MAX_DEPTH)
        throw std::invalid_argument("buildBvh: maxDepth " + std::to_string(options.maxDepth) +
                                    " is outside [0, BVH_MAX_DEPTH = " + std::to_string(BVH_MAX_DEPTH) + "]");
    Builder b(positions, options);
    b.build(0, (int)(positions.size() / 3), 0);
    return b.flatten();
}

}  // namespace kettle
