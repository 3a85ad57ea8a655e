// common/math.cl's fast elementary functions (atan2_fast for the environment map lookups,
// log_fast for free-flight distances) against double precision, on the device (PoCL).
#include "device_fixture.h"

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

namespace kettle {

// The environment lookups' atan2_fast against double atan2 over every octant, the axes, signed
// zeros and magnitudes from 1e-30 to 1e30: within 5e-7 rad, the fit's 1.3e-7 on [0, 1] plus the
// roundings of the reflections pi / 2 - r and pi - r and of the result, each up to half an ulp of
// pi (1.2e-7; SLEEF's 1-ulp atan2 is within 2.4e-7 there). A texel of a 4096-wide map is 1.5e-3.
TEST(Math, FastAtan2MatchesDoubleAtan2) {
    ocl::Context& ctx = test::deviceContext();
    std::vector<glm::vec2> in;  // (y, x), laid out as cl float2
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> U(-1.0f, 1.0f);
    for (int k = 0; k < 200000; ++k) {
        float scale = std::pow(10.0f, float(k % 61 - 30));
        in.push_back({U(rng) * scale, U(rng) * scale});
    }
    for (float a : {0.0f, -0.0f, 1.0f, -1.0f, 1e-30f, -3.0f})
        for (float b : {0.0f, -0.0f, 1.0f, -1.0f, 2e30f}) in.push_back({a, b});
    const uint32_t n = (uint32_t)in.size();
    ocl::Buffer ib = ocl::Buffer::fromVector(ctx, in), out(ctx, n * sizeof(float));
    ctx.kernel("kernels/test_math.cl", "test_atan2_fast").arg(0, ib).arg(1, out).arg(2, n).run(n);
    std::vector<float> r = out.readVector<float>(n);
    double worst = 0.0;
    for (uint32_t k = 0; k < n; ++k) {
        double y = in[k].x, x = in[k].y;
        if (x == 0.0 && y == 0.0) continue;  // undefined direction: atan2_fast gives 0
        double err = std::abs(double(r[k]) - std::atan2(y, x));
        if (err > M_PI) err = 2 * M_PI - err;  // +-pi on the negative x axis
        worst = std::max(worst, err);
    }
    std::printf("[ math ] atan2_fast: worst error %.3g rad over %u points\n", worst, n);
    EXPECT_LT(worst, 5e-7);
}

// log_fast over what free-flight sampling gives it, 1 - u for u in [0, 1) (the float grid from
// 2^-24 to 1, dense near 1 where log is near 0), and over normal floats from 1e-37 to 1e38:
// within 2e-7 relative to double log (the fit's 1.5e-7 and the final roundings), and exact at 1.
TEST(Math, FastLogMatchesDoubleLog) {
    ocl::Context& ctx = test::deviceContext();
    std::vector<float> in;
    std::mt19937 rng(5);
    std::uniform_int_distribution<uint32_t> U24(0, (1u << 24) - 1);
    for (int k = 0; k < 200000; ++k) in.push_back(1.0f - float(U24(rng)) * 0x1p-24f);  // 1 - u, u on the 2^-24 grid
    for (uint32_t k = 0; k < 4096; ++k) in.push_back(1.0f - float(k) * 0x1p-24f);     // next to 1
    std::uniform_real_distribution<float> E(-37.0f, 38.0f);
    for (int k = 0; k < 100000; ++k) in.push_back(std::pow(10.0f, E(rng)));
    for (float x : {1.0f, 0.5f, 2.0f, 1.41421356f, 0.70710678f, 0x1p-24f, 0x1p-126f}) in.push_back(x);
    const uint32_t n = (uint32_t)in.size();
    ocl::Buffer ib = ocl::Buffer::fromVector(ctx, in), out(ctx, n * sizeof(float));
    ctx.kernel("kernels/test_math.cl", "test_log_fast").arg(0, ib).arg(1, out).arg(2, n).run(n);
    std::vector<float> r = out.readVector<float>(n);
    double worst = 0.0, worstAt = 0.0;
    for (uint32_t k = 0; k < n; ++k) {
        double want = std::log(double(in[k]));
        if (want == 0.0) {
            EXPECT_EQ(r[k], 0.0f) << in[k];
            continue;
        }
        double err = std::abs(double(r[k]) - want) / std::abs(want);
        if (err > worst) {
            worst = err;
            worstAt = in[k];
        }
    }
    std::printf("[ math ] log_fast: worst relative error %.3g (at %.9g) over %u points\n", worst, worstAt, n);
    EXPECT_LT(worst, 2e-7);
}

}  // namespace kettle
