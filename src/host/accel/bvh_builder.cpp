#include "accel/bvh_builder.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <stdexcept>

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
        const BuildNode& root = nodes_[0];
        if (root.left < 0) {
            // A single leaf: the device root must be an inner node, so both children are that
            // leaf (the second visit finds nothing closer; only tiny scenes pay for it).
            dev::BvhNode n;
            setChild(n.lmin, n.lmax, root);
            setChild(n.rmin, n.rmax, root);
            bvh.nodes.push_back(n);
            return bvh;
        }
        std::vector<int> flatIndex(nodes_.size(), -1);
        // Depth-first, left child right after its parent for locality.
        std::vector<int> stack{0};
        std::vector<int> orderOfInner;
        while (!stack.empty()) {
            int i = stack.back();
            stack.pop_back();
            flatIndex[i] = (int)orderOfInner.size();
            orderOfInner.push_back(i);
            const BuildNode& b = nodes_[i];
            if (nodes_[b.right].left >= 0) stack.push_back(b.right);
            if (nodes_[b.left].left >= 0) stack.push_back(b.left);
        }
        bvh.nodes.resize(orderOfInner.size());
        double rootArea = std::max(root.box.area(), 1e-30f);
        double cost = 0.0;
        for (size_t k = 0; k < orderOfInner.size(); ++k) {
            const BuildNode& b = nodes_[orderOfInner[k]];
            dev::BvhNode& n = bvh.nodes[k];
            setChild(n.lmin, n.lmax, nodes_[b.left], flatIndex[b.left]);
            setChild(n.rmin, n.rmax, nodes_[b.right], flatIndex[b.right]);
            cost += opt_.traversalCost * b.box.area() / rootArea;
            for (int c : {b.left, b.right})
                if (nodes_[c].left < 0) cost += nodes_[c].count * nodes_[c].box.area() / rootArea;
        }
        bvh.sahCost = cost;
        return bvh;
    }

private:
    static void putInt(float& lane, int32_t v) { std::memcpy(&lane, &v, sizeof(v)); }

    // Writes a child's box, and in the .w lanes: leaf -> (first, count); inner -> (index, 0).
    static void setChild(dev::float4& lo, dev::float4& hi, const BuildNode& c, int flatIndex = -1) {
        Box b = c.box;
        if (b.empty()) b.lo = b.hi = glm::vec3(0.0f);
        lo = {b.lo.x, b.lo.y, b.lo.z, 0.0f};
        hi = {b.hi.x, b.hi.y, b.hi.z, 0.0f};
        bool leaf = c.left < 0;
        putInt(lo.w, leaf ? c.first : flatIndex);
        putInt(hi.w, leaf ? std::max(c.count, 1) : 0);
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
    Builder b(positions, options);
    b.build(0, (int)(positions.size() / 3), 0);
    return b.flatten();
}

}  // namespace kettle
