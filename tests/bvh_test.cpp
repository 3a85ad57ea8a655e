// The BVH (host builder + kernel traversal) against a brute-force loop over every triangle on the
// device, on a closed mesh, with random rays and rays aimed exactly at vertices and edges or
// grazing along them — where traversal bugs and leaky intersection tests show.
#include "accel/bvh_builder.h"
#include "bench/test_mesh.h"
#include "bvh_rays.h"
#include "device_fixture.h"
#include "render/scene_arrays.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

namespace kettle {
namespace {

using test::ray;
using test::RaySet;
using test::makeRays;

std::vector<dev::HitRecord> trace(ocl::Context& ctx, const char* kernelName, const SceneArrays& a,
                                  const std::vector<dev::RayRecord>& rays) {
    ocl::Buffer rb = ocl::Buffer::fromVector(ctx, rays), hb(ctx, rays.size() * sizeof(dev::HitRecord));
    ocl::Buffer tris = ocl::Buffer::fromVector(ctx, a.triangles);
    uint32_t n = (uint32_t)rays.size();
    ocl::Kernel k = ctx.kernel("kernels/trace.cl", kernelName);
    if (std::strcmp(kernelName, "trace_brute_force") == 0) {
        uint32_t triCount = (uint32_t)a.triangles.size();
        k.arg(0, tris).arg(1, triCount).arg(2, rb).arg(3, hb).arg(4, n);
        k.run(rays.size());
        return hb.readVector<dev::HitRecord>(rays.size());
    }
    ocl::Buffer nodes = ocl::Buffer::fromVector(ctx, a.nodes);
    k.arg(0, nodes).arg(1, tris).arg(2, rb).arg(3, hb).arg(4, n);
    k.run(rays.size());
    return hb.readVector<dev::HitRecord>(rays.size());
}

// Levels of inner nodes below and including the root, counted by walking the child links.
int wideLevels(const std::vector<dev::BvhNode>& nodes) {
    int deepest = 0;
    std::vector<std::pair<int, int>> todo{{0, 1}};
    while (!todo.empty()) {
        auto [node, level] = todo.back();
        todo.pop_back();
        deepest = std::max(deepest, level);
        for (int k = 0; k < BVH_WIDTH; ++k)
            if ((&nodes[node].child.x)[k] >= 0 && (&nodes[node].count.x)[k] == 0)
                todo.push_back({(&nodes[node].child.x)[k], level + 1});
    }
    return deepest;
}

}  // namespace

TEST(Bvh, StructureCoversEveryTriangleOnceInsideItsBoxes) {
    IndexedMesh mesh = makeKnotMesh(96, 24);
    SceneArrays a = flattenTriangles(mesh.triangleSoup());
    ASSERT_EQ(a.triangles.size(), mesh.triangleCount());
    // The builder's count of 4-wide levels (what the device stack is sized by) is the tree's.
    EXPECT_EQ(wideLevels(a.nodes), buildBvh(mesh.triangleSoup()).wideDepth);
    std::vector<int> seen(a.triangles.size(), 0);
    auto inside = [](const dev::float4& lo, const dev::float4& hi, const dev::float4& p) {
        return p.x >= lo.x && p.y >= lo.y && p.z >= lo.z && p.x <= hi.x && p.y <= hi.y && p.z <= hi.z;
    };
    auto lane = [](const dev::float4& v, int k) { return (&v.x)[k]; };
    std::vector<int> parents(a.nodes.size(), 0);
    for (const dev::BvhNode& n : a.nodes) {
        for (int k = 0; k < BVH_WIDTH; ++k) {
            int child = (&n.child.x)[k], count = (&n.count.x)[k];
            if (child < 0) continue;  // empty lane
            dev::float4 lo{lane(n.lo_x, k), lane(n.lo_y, k), lane(n.lo_z, k), 0};
            dev::float4 hi{lane(n.hi_x, k), lane(n.hi_y, k), lane(n.hi_z, k), 0};
            if (count == 0) {
                ASSERT_GT(child, 0);
                ASSERT_LT(child, (int)a.nodes.size());
                parents[child]++;
                continue;
            }
            for (int t = child; t < child + count; ++t) {
                ASSERT_LT(t, (int)a.triangles.size());
                seen[t]++;
                const dev::Triangle& tri = a.triangles[t];
                EXPECT_TRUE(inside(lo, hi, tri.v0) && inside(lo, hi, tri.v1) && inside(lo, hi, tri.v2));
            }
        }
    }
    for (size_t i = 1; i < parents.size(); ++i) EXPECT_EQ(parents[i], 1) << "node " << i;
    for (size_t t = 0; t < seen.size(); ++t) EXPECT_EQ(seen[t], 1) << "triangle " << t;
}

TEST(Bvh, ClosestAndAnyHitMatchBruteForce) {
    ocl::Context& ctx = test::deviceContext();
    IndexedMesh mesh = makeKnotMesh(96, 24);  // 4608 triangles, closed
    SceneArrays a = flattenTriangles(mesh.triangleSoup());
    RaySet set = makeRays(mesh, 24, 100000);
    std::vector<dev::HitRecord> bvh = trace(ctx, "trace_closest", a, set.rays);
    std::vector<dev::HitRecord> any = trace(ctx, "trace_any", a, set.rays);
    std::vector<dev::HitRecord> brute = trace(ctx, "trace_brute_force", a, set.rays);

    size_t hits = 0, aimed = 0, hitMismatch = 0, tMismatch = 0, anyMismatch = 0, leaks = 0;
    float worstTie = 0.0f;
    for (size_t i = 0; i < set.rays.size(); ++i) {
        bool hb = brute[i].prim != ~0u, hv = bvh[i].prim != ~0u, ha = any[i].prim != ~0u;
        hits += hb;
        if (hb != hv) {
            ++hitMismatch;
            if (hitMismatch < 6)
                ADD_FAILURE() << "ray " << i << " kind " << i % 10 << ": brute " << brute[i].t << " bvh " << bvh[i].t
                              << " o " << set.rays[i].origin.x << "," << set.rays[i].origin.y << "," << set.rays[i].origin.z
                              << " d " << set.rays[i].direction.x << "," << set.rays[i].direction.y << "," << set.rays[i].direction.z;
        }
        // Same intersection routine on the same data: the closest distance agrees exactly unless
        // two triangles sharing an edge or vertex are both hit there. Each then computes that
        // distance with its own rounding, and which one wins depends on visiting order: allow a
        // few ulps (4 ulp = 2.4e-7 relative) for those ties and count them.
        else if (hb && bvh[i].t != brute[i].t) {
            float rel = std::abs(bvh[i].t - brute[i].t) / brute[i].t;
            worstTie = std::max(worstTie, rel);
            if (rel > 2.4e-7f) ++tMismatch;
        }
        if (ha != hb) ++anyMismatch;
        if (set.targetDistance[i] > 0.0f) {
            ++aimed;
            // From inside a closed mesh through a vertex or edge: it must hit at or before it.
            if (!hv || bvh[i].t > set.targetDistance[i] * (1.0f + 1e-5f)) ++leaks;
        }
    }
    EXPECT_EQ(hitMismatch, 0u);
    EXPECT_EQ(tMismatch, 0u) << "worst relative difference " << worstTie;
    EXPECT_EQ(anyMismatch, 0u);
    EXPECT_EQ(leaks, 0u) << "of " << aimed << " rays aimed at vertices and edges";
    EXPECT_GT(hits, set.rays.size() / 3) << "the ray set should mostly hit the mesh";
}

// Nested triangles shrinking by a constant factor make binned SAH peel off a few at a time: a deep,
// thin tree (17 binary levels for 100 triangles). The 4-wide tree must stay within the device's
// traversal stack (BVH_MAX_DEPTH levels) and trace exactly like the brute-force loop, and a
// builder asked for a deeper tree than the stack holds must refuse.
TEST(Bvh, DeepTreeStaysWithinTheTraversalStack) {
    std::vector<glm::vec3> positions;
    const int n = 100;
    float s = 1.0f;
    for (int i = 0; i < n; ++i, s *= 0.8f) {
        positions.push_back({s, 0.0f, 0.0f});
        positions.push_back({0.0f, s, 0.0f});
        positions.push_back({0.0f, 0.0f, s});
    }
    BvhBuildOptions deep;
    deep.maxDepth = BVH_MAX_DEPTH;
    Bvh bvh = buildBvh(positions, deep);
    EXPECT_GE(bvh.depth, 15) << "the input should make a deep binary tree (log2(100) is 7)";
    EXPECT_LE(bvh.wideDepth, BVH_MAX_DEPTH);
    BvhBuildOptions tooDeep;
    tooDeep.maxDepth = BVH_MAX_DEPTH + 1;
    EXPECT_THROW(buildBvh(positions, tooDeep), std::invalid_argument);

    SceneArrays a = flattenTriangles(positions, deep);
    EXPECT_EQ(wideLevels(a.nodes), bvh.wideDepth);
    // Rays at every scale of the nest, from the origin's corner outward and back in.
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    std::vector<dev::RayRecord> rays;
    for (int i = 0; i < 4000; ++i) {
        float scale = std::pow(0.8f, (float)(i % n));
        glm::vec3 o = scale * glm::vec3(U(rng), U(rng), U(rng)) * 0.6f;
        glm::vec3 d = glm::normalize(glm::vec3(U(rng) - 0.3f, U(rng) - 0.3f, U(rng) - 0.3f));
        rays.push_back(ray(o, i % 2 ? d : -d));
    }
    ocl::Context& ctx = test::deviceContext();
    std::vector<dev::HitRecord> closest = trace(ctx, "trace_closest", a, rays);
    std::vector<dev::HitRecord> any = trace(ctx, "trace_any", a, rays);
    std::vector<dev::HitRecord> brute = trace(ctx, "trace_brute_force", a, rays);
    size_t hits = 0, mismatches = 0, anyMismatches = 0;
    for (size_t i = 0; i < rays.size(); ++i) {
        hits += brute[i].prim != ~0u;
        // Nested triangles never share an edge, so the closest distance agrees exactly.
        if (closest[i].prim != brute[i].prim || (brute[i].prim != ~0u && closest[i].t != brute[i].t)) {
            if (++mismatches < 4)
                ADD_FAILURE() << "ray " << i << ": bvh prim " << closest[i].prim << " t " << closest[i].t << ", brute prim "
                              << brute[i].prim << " t " << brute[i].t;
        }
        if ((any[i].prim != ~0u) != (brute[i].prim != ~0u)) ++anyMismatches;
    }
    EXPECT_EQ(mismatches, 0u);
    EXPECT_EQ(anyMismatches, 0u);
    EXPECT_GT(hits, rays.size() / 4);
}

}  // namespace kettle
