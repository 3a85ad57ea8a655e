// The render kernel's samplers (common/rng.cl): what the Sobol sampler promises (every power-of-
// two run of a pixel's samples stratified in each dimension pair and each dimension; samples
// uniform across pixels; pairs independent of each other) and that rng_next2 takes a whole pair.
#include "cl/runtime.h"
#include "device_fixture.h"
#include "statistics.h"
#include "shared/types.h"

#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <string>
#include <vector>

namespace kettle {
namespace {

const char* kProgram = "kernels/test_sampler.cl";

// values[(p * samples + s) * dims + k]: dimension k of sample sample_begin + s of pixel p.
std::vector<float> samplerValues(uint32_t sampler, uint32_t seed, uint32_t pixelBegin, uint32_t pixels,
                                 uint32_t sampleBegin, uint32_t samples, uint32_t dims) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t n = pixels * samples;
    ocl::Buffer out(ctx, (size_t)n * dims * sizeof(float));
    ctx.kernel(kProgram, "test_sampler_values")
        .arg(0, sampler).arg(1, seed).arg(2, pixelBegin).arg(3, sampleBegin).arg(4, samples).arg(5, dims)
        .arg(6, out).arg(7, n).run(n);
    return out.readVector<float>((size_t)n * dims);
}

// Whether the n points (x[i], y[i]) put one point in every cell of every 2^a x 2^(m-a) grid,
// n = 2^m: a (0, m, 2)-net in base 2.
bool isNet(const std::vector<float>& x, const std::vector<float>& y, int m) {
    const size_t n = size_t(1) << m;
    for (int a = 0; a <= m; ++a) {
        std::set<uint64_t> cells;
        for (size_t i = 0; i < n; ++i) {
            uint64_t cx = (uint64_t)std::floor(x[i] * double(1u << a));
            uint64_t cy = (uint64_t)std::floor(y[i] * double(1u << (m - a)));
            cells.insert(cx << 32 | cy);
        }
        if (cells.size() != n) return false;
    }
    return true;
}

std::vector<float> column(const std::vector<float>& v, uint32_t dims, uint32_t k, size_t first, size_t count) {
    std::vector<float> c(count);
    for (size_t i = 0; i < count; ++i) c[i] = v[(first + i) * dims + k];
    return c;
}

// For three pixels and two seeds: the first 256 samples and the run [256, 512) (a shard) of every
// pair (0, 1), (2, 3), ... (22, 23) form (0, 8, 2)-nets, so each dimension alone is stratified in
// 256 intervals; so do the first 16 and 64. Negative controls: dimensions of two different pairs
// (1, 2) do not, nor does the independent sampler, so the check can fail.
TEST(Sampler, SobolPairsArePowerOfTwoNets) {
    const uint32_t dims = 24, samples = 512, pixels = 3;
    for (uint32_t seed : {0u, 977u}) {
        std::vector<float> v = samplerValues(SAMPLER_SOBOL, seed, 41, pixels, 0, samples, dims);
        for (uint32_t p = 0; p < pixels; ++p) {
            for (uint32_t k = 0; k < dims; k += 2) {
                SCOPED_TRACE("seed " + std::to_string(seed) + ", pixel " + std::to_string(p) + ", pair " + std::to_string(k));
                for (size_t begin : {0, 256}) {
                    std::vector<float> x = column(v, dims, k, p * samples + begin, 256), y = column(v, dims, k + 1, p * samples + begin, 256);
                    EXPECT_TRUE(isNet(x, y, 8)) << "samples from " << begin;
                }
                for (int m : {4, 6}) {
                    std::vector<float> x = column(v, dims, k, p * samples, size_t(1) << m), y = column(v, dims, k + 1, p * samples, size_t(1) << m);
                    EXPECT_TRUE(isNet(x, y, m)) << "first 2^" << m;
                }
            }
            EXPECT_FALSE(isNet(column(v, dims, 1, p * samples, 256), column(v, dims, 2, p * samples, 256), 8))
                << "dimensions of two pairs are jointly stratified: the check cannot fail";
        }
    }
    std::vector<float> iv = samplerValues(SAMPLER_INDEPENDENT, 0, 41, 1, 0, 256, 2);
    EXPECT_FALSE(isNet(column(iv, 2, 0, 0, 256), column(iv, 2, 1, 0, 256), 8));
    for (float f : iv) ASSERT_TRUE(f >= 0.0f && f < 1.0f);
}

// One sample (index 0, then index 37) of each of 2^16 pixels: every dimension is uniform in 64
// bins, each pair in 16 x 16 bins, and dimensions of different pairs (0 and 2, 1 and 5) are
// independent (16 x 16 bins against the product of uniforms): chi-square, Sidak-corrected over
// the tests. Every value lies in [0, 1). Negative control: a pair made dependent (x against
// (x + 1/32) mod 1) is rejected.
TEST(Sampler, SobolSamplesAreUniformAcrossPixels) {
    const uint32_t pixels = 1u << 16, dims = 8;
    const double alpha = test::sidak(0.01, 2 * (dims + 4 + 2));
    auto chi2_2d = [&](const std::vector<float>& x, const std::vector<float>& y) {
        std::vector<double> obs(256, 0.0), exp(256, x.size() / 256.0);
        for (size_t i = 0; i < x.size(); ++i) obs[(int)(x[i] * 16) * 16 + (int)(y[i] * 16)] += 1.0;
        return test::chi2Test(obs, exp);
    };
    for (uint32_t sample : {0u, 37u}) {
        SCOPED_TRACE("sample " + std::to_string(sample));
        std::vector<float> v = samplerValues(SAMPLER_SOBOL, 5, 0, pixels, sample, 1, dims);
        for (float f : v) ASSERT_TRUE(f >= 0.0f && f < 1.0f) << f;
        std::vector<std::vector<float>> c(dims);
        for (uint32_t k = 0; k < dims; ++k) {
            c[k] = column(v, dims, k, 0, pixels);
            std::vector<double> obs(64, 0.0), exp(64, pixels / 64.0);
            for (float f : c[k]) obs[(int)(f * 64)] += 1.0;
            test::Chi2Result r = test::chi2Test(obs, exp);
            EXPECT_GT(r.pValue, alpha) << "dimension " << k << ": chi2 " << r.statistic;
        }
        for (uint32_t k = 0; k < dims; k += 2) {
            test::Chi2Result r = chi2_2d(c[k], c[k + 1]);
            EXPECT_GT(r.pValue, alpha) << "pair " << k << ": chi2 " << r.statistic;
        }
        for (auto [a, b] : {std::pair<int, int>{0, 2}, {1, 5}}) {
            test::Chi2Result r = chi2_2d(c[a], c[b]);
            EXPECT_GT(r.pValue, alpha) << "dimensions " << a << " and " << b << ": chi2 " << r.statistic;
        }
        std::vector<float> shifted(c[0]);
        for (float& f : shifted) f = std::fmod(f + 1.0f / 32.0f, 1.0f);
        EXPECT_LT(chi2_2d(c[0], shifted).pValue, 1e-9) << "a dependent pair passed";
    }
}

// Within one pixel, 4096 samples: dimensions of different pairs are not stratified jointly but
// must not be tied to each other either (without the per-pair index shuffle, the first two
// dimensions of pairs 0 and 1 are two scrambles of one van der Corput point, which puts all
// samples in 8 of 64 cells). 8 x 8 bins against uniform, for four pairs of dimensions.
TEST(Sampler, SobolPairsAreShuffledApart) {
    const uint32_t samples = 4096, dims = 8;
    std::vector<float> v = samplerValues(SAMPLER_SOBOL, 3, 1234, 1, 0, samples, dims);
    const double alpha = test::sidak(0.01, 4);
    for (auto [a, b] : {std::pair<int, int>{0, 2}, {0, 4}, {1, 3}, {2, 7}}) {
        std::vector<double> obs(64, 0.0), exp(64, samples / 64.0);
        for (uint32_t s = 0; s < samples; ++s) obs[(int)(v[s * dims + a] * 8) * 8 + (int)(v[s * dims + b] * 8)] += 1.0;
        test::Chi2Result r = test::chi2Test(obs, exp);
        EXPECT_GT(r.pValue, alpha) << "dimensions " << a << " and " << b << ": chi2 " << r.statistic;
    }
}

// rng_next2 after one rng_next skips dimension 1 and returns dimensions 2 and 3 as rng_next draws
// them; the next rng_next is dimension 4. Both samplers.
TEST(Sampler, Next2TakesTheNextWholePair) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t samples = 16, pixels = 4, n = samples * pixels;
    for (uint32_t sampler : {SAMPLER_INDEPENDENT, SAMPLER_SOBOL}) {
        SCOPED_TRACE("sampler " + std::to_string(sampler));
        ocl::Buffer out(ctx, (size_t)n * 4 * sizeof(float));
        ctx.kernel(kProgram, "test_sampler_next2").arg(0, sampler).arg(1, 9u).arg(2, samples).arg(3, out).arg(4, n).run(n);
        std::vector<float> got = out.readVector<float>((size_t)n * 4);
        std::vector<float> want = samplerValues(sampler, 9, 0, pixels, 0, samples, 5);
        for (uint32_t i = 0; i < n; ++i) {
            EXPECT_EQ(got[4 * i], want[5 * i]);
            EXPECT_EQ(got[4 * i + 1], want[5 * i + 2]);
            EXPECT_EQ(got[4 * i + 2], want[5 * i + 3]);
            EXPECT_EQ(got[4 * i + 3], want[5 * i + 4]);
        }
    }
}

// Dimensions drawn out of order (the render sets the dimension counter directly) equal those
// drawn in order: the pair cache never serves a stale pair. An Rng whose Sobol dimensions end at
// 4 draws dimensions 2 and 3 from Sobol and 4 and 5 independently.
TEST(Sampler, OutOfOrderDrawsAndTheSobolLimit) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t samples = 8, pixels = 4, n = samples * pixels;
    ocl::Buffer out(ctx, (size_t)n * 8 * sizeof(float));
    ctx.kernel(kProgram, "test_sampler_revisit").arg(0, 21u).arg(1, samples).arg(2, out).arg(3, n).run(n);
    std::vector<float> got = out.readVector<float>((size_t)n * 8);
    std::vector<float> sobol = samplerValues(SAMPLER_SOBOL, 21, 0, pixels, 0, samples, 6);
    std::vector<float> indep = samplerValues(SAMPLER_INDEPENDENT, 21, 0, pixels, 0, samples, 6);
    const int order[4] = {3, 0, 5, 2};
    for (uint32_t i = 0; i < n; ++i) {
        for (int k = 0; k < 4; ++k) EXPECT_EQ(got[8 * i + k], sobol[6 * i + order[k]]) << "dimension " << order[k];
        EXPECT_EQ(got[8 * i + 4], sobol[6 * i + 2]);
        EXPECT_EQ(got[8 * i + 5], sobol[6 * i + 3]);
        EXPECT_EQ(got[8 * i + 6], indep[6 * i + 4]);
        EXPECT_EQ(got[8 * i + 7], indep[6 * i + 5]);
    }
}

}  // namespace
}  // namespace kettle
