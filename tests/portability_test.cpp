// What kettle does so its kernels give the same answers on every OpenCL implementation
// (src/cl/README.md, "Portability").
#include "device_fixture.h"
#include "render/scene_arrays.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

namespace kettle {
namespace {

// Misses per ray of kernels/repro_intel_vectorizer.cl's `kernel` on a 40 x 40 floor quad seen
// from above: 64 rays, every one of them aimed at the floor.
std::vector<float> runRepro(const char* kernel) {
    ocl::Context& ctx = test::deviceContext();
    std::vector<glm::vec3> quad = {{-20, -20, 0}, {20, -20, 0}, {20, 20, 0}, {-20, -20, 0}, {20, 20, 0}, {-20, 20, 0}};
    SceneArrays a = flattenTriangles(quad);
    std::mt19937 rng(1);
    std::uniform_real_distribution<float> U(-0.3f, 0.3f);
    std::vector<dev::RayRecord> rays;
    for (int i = 0; i < 64; ++i) {
        glm::vec3 d = glm::normalize(glm::vec3(U(rng), 4.0f, -2.0f + U(rng)));
        rays.push_back({{0.0f, -4.0f, 2.0f, 0.0f}, {d.x, d.y, d.z, INFINITY}});
    }
    ocl::Buffer nodes = ocl::Buffer::fromVector(ctx, a.nodes), tris = ocl::Buffer::fromVector(ctx, a.triangles);
    ocl::Buffer rb = ocl::Buffer::fromVector(ctx, rays), out(ctx, rays.size() * sizeof(float));
    uint32_t n = (uint32_t)rays.size();
    ctx.kernel("kernels/repro_intel_vectorizer.cl", kernel).arg(0, nodes).arg(1, tris).arg(2, rb).arg(3, out).arg(4, n).run(n, 16);
    return out.readVector<float>(rays.size());
}

size_t countMisses(const std::vector<float>& misses) {
    size_t m = 0;
    for (float x : misses) m += x != 0.0f;
    return m;
}

}  // namespace

// KETTLE_KERNEL (vec_type_hint) is what keeps kettle right where a runtime's lane packing is
// wrong: the hinted kernel must trace every ray right on every device. The same code without the
// hint is the reproducer of Intel's fault; it is run and reported, not asserted, because whether a
// runtime miscompiles it is the runtime's business (it reports 0 on PoCL, and the misses on
// Intel's 2026.22 CPU runtime with its vectoriser on).
TEST(Portability, KettleKernelsTraceRightWhereLanePackingMiscompiles) {
    std::vector<float> hinted = runRepro("repro_hinted");
    EXPECT_EQ(countMisses(hinted), 0u) << "a KETTLE_KERNEL traversal missed a floor every ray hits";
    size_t packed = countMisses(runRepro("repro_packed"));
    std::printf("[ portability ] %s: the unhinted reproducer misses %zu of %zu rays%s\n",
                test::deviceContext().device().deviceName.c_str(), packed, hinted.size(),
                packed ? " (the lane-packing fault this device needs KETTLE_KERNEL for)" : "");
}

}  // namespace kettle
