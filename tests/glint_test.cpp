// The glint P-NDF kernel (glints/glint_ndf.cl) against exact answers and the double-precision
// reference (src/host/reference/glint_reference.cpp), pruning against the full sum, the tiling
// seam, energy, conventions, degenerate input, the footprint rules, and the glint BRDF's sampler
// against its pdf (chi-square), on the device (PoCL).
#include "device_fixture.h"
#include "glints/glint_device.h"
#include "glints/glint_map.h"
#include "reference/gauss_legendre.h"
#include "reference/glint_reference.h"
#include "scene/normal_map.h"
#include "statistics.h"

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>

namespace kettle {
namespace {

using glints::NdfQuery;
using glints::referenceFootprint;
using glints::referenceMap;

// A normal map from its normals' (x, y) per element (x, y up from the bottom row).
SceneNormalMap mapFromField(int w, int h, const std::function<glm::vec2(int, int)>& nxy) {
    SceneNormalMap m;
    m.width = w;
    m.height = h;
    m.filename = "<test>";
    m.normals.resize(size_t(w) * size_t(h) * 3);
    for (int row = 0; row < h; ++row)
        for (int x = 0; x < w; ++x) {
            glm::vec2 n = nxy(x, h - 1 - row);
            float* t = &m.normals[3 * (size_t(row) * size_t(w) + size_t(x))];
            t[0] = n.x;
            t[1] = n.y;
            t[2] = std::sqrt(std::max(0.0f, 1.0f - n.x * n.x - n.y * n.y));
        }
    return m;
}

// A smooth random periodic field: a few Fourier modes of the map's period, amplitude `amp`.
// Along one axis only (brushed: n varies with V alone, J rank-1) when `brushed`.
SceneNormalMap smoothRandomMap(int size, float amp, uint32_t seed, bool brushed) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    struct Mode { int kx, ky; float ax, ay, phase; };
    std::vector<Mode> modes;
    for (int k = 0; k < 12; ++k) {
        int kx = brushed ? 0 : 1 + int(U(rng) * 6), ky = 1 + int(U(rng) * 6);
        modes.push_back({kx, ky, U(rng) - 0.5f, U(rng) - 0.5f, 6.2831853f * U(rng)});
    }
    return mapFromField(size, size, [&](int x, int y) {
        glm::vec2 n(0.0f);
        for (const Mode& m : modes) {
            float a = 6.2831853f * (m.kx * (x + 0.5f) + m.ky * (y + 0.5f)) / size + m.phase;
            n += glm::vec2(brushed ? 0.0f : m.ax, m.ay) * std::sin(a);
        }
        return n * (amp / 3.0f);
    });
}

double gauss2(glm::dvec2 x, glm::dvec2 mean, double c00, double c01, double c11) {
    double det = c00 * c11 - c01 * c01;
    glm::dvec2 d = x - mean;
    double q = (c11 * d.x * d.x - 2 * c01 * d.x * d.y + c00 * d.y * d.y) / det;
    return std::exp(-0.5 * q) / (2 * M_PI * std::sqrt(det));
}

struct Glints {
    glints::GlintArrays arrays;
    std::unique_ptr<glints::GlintDeviceBuffers> device;
    explicit Glints(const std::vector<SceneNormalMap>& maps) {
        for (const SceneNormalMap& m : maps) glints::appendGlintMap(arrays, m);
        device = std::make_unique<glints::GlintDeviceBuffers>(test::deviceContext(), arrays);
    }
    std::vector<float> ndf(const NdfQuery& q, const std::vector<glm::vec2>& s, float* mass = nullptr) const {
        return glints::evaluateNdf(test::deviceContext(), *device, q, s, mass);
    }
};

}  // namespace

// Failure mode 1: n = n0 everywhere: D = E N(s; n0, sigma_r^2 I) (J = 0: every element is the
// same Gaussian in s; E the lattice sum of spatial weights).
TEST(Glint, ConstantMapIsTheIntrinsicGaussian) {
    const glm::vec2 n0(0.2f, -0.1f);
    Glints g({mapFromField(32, 32, [&](int, int) { return n0; })});
    for (float sigmaR : {1e-2f, 1e-3f, 1e-4f}) {
        NdfQuery q;
        q.base = {7, 19};
        q.frac = {0.3f, 0.8f};
        q.s00 = 2.0f; q.s01 = 0.5f; q.s11 = 1.0f;
        q.sigmaR = sigmaR;
        std::vector<glm::vec2> s;
        for (float k : {0.0f, 0.5f, 1.0f, 2.0f, 3.0f}) s.push_back(n0 + glm::vec2(0.6f, -0.8f) * (k * sigmaR));
        float mass = 0.0f;
        std::vector<float> d = g.ndf(q, s, &mass);
        EXPECT_NEAR(mass, 1.0, 1e-3);  // the footprint damps the lattice ripple
        for (size_t i = 0; i < s.size(); ++i) {
            double want = mass * gauss2(s[i], n0, double(sigmaR) * sigmaR, 0, double(sigmaR) * sigmaR);
            EXPECT_NEAR(d[i] / want, 1.0, 2e-4) << "sigma_r " << sigmaR << " s " << i;
        }
    }
}

// Failure mode 2: n = n0 + A (u - u0) exactly (far from the wrap): the elements' J is A and
// D = N(s; n0 + A (u_p - u0), A Sigma_p A^T + sigma_r^2 I), up to the lattice ripple, which a
// footprint of sigma >= 1 texel damps below exp(-2 pi^2) * 11% = 3e-10. On a curved surface
// (trials 6 and 7: curvature K per texel, half-vector shift t) the field in the footprint centre's
// frame is n0 + A (u - u0) + K (u - u_p), linear too: D(s) = N(s + t; n0 + A (u_p - u0),
// (A + K) Sigma_p (A + K)^T + sigma_r^2 I).
TEST(Glint, LinearMapMatchesTheExactAnswer) {
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> U(-1.0f, 1.0f);
    for (int trial = 0; trial < 8; ++trial) {
        glm::mat2 A(U(rng), U(rng), U(rng), U(rng));
        A *= 1e-3f;
        if (trial % 2 == 1) A = glm::outerProduct(glm::vec2(U(rng), U(rng)), glm::vec2(U(rng), U(rng))) * 1e-3f;  // rank 1
        glm::mat2 K(0.0f);
        glm::vec2 shift(0.0f);
        if (trial >= 6) {
            K = glm::mat2(U(rng), U(rng), U(rng), U(rng)) * 2e-3f;
            shift = glm::vec2(U(rng), U(rng)) * 0.01f;
        }
        const glm::vec2 n0(0.1f, 0.05f), u0(128.0f, 128.0f);
        Glints g({mapFromField(256, 256, [&](int x, int y) { return n0 + A * (glm::vec2(x + 0.5f, y + 0.5f) - u0); })});
        float theta = 0.7f * trial;
        glm::mat2 R(std::cos(theta), std::sin(theta), -std::sin(theta), std::cos(theta));
        glm::mat2 Sp = R * glm::mat2(9.0f, 0.0f, 0.0f, 1.5f) * glm::transpose(R);
        if (trial == 5) Sp = glm::mat2(0.0f, 0.0f, 0.0f, 9.0f);  // rank 1 along V: Cholesky's a = 0
        for (float sigmaR : {1e-2f, 1e-3f, 1e-4f}) {
            NdfQuery q;
            q.base = {120 + trial, 131 - trial};
            q.frac = {0.25f, 0.6f};
            q.s00 = Sp[0][0]; q.s01 = Sp[1][0]; q.s11 = Sp[1][1];
            q.sigmaR = sigmaR;
            // glm is column-major: K[c][r]; the record is (dsx/dU, dsx/dV, dsy/dU, dsy/dV).
            q.curvature = glm::vec4(K[0][0], K[1][0], K[0][1], K[1][1]);
            q.shift = shift;
            glm::dvec2 up = glm::dvec2(q.base) + glm::dvec2(q.frac);
            glm::dmat2 Ad(A), Spd(Sp), AK = glm::dmat2(A) + glm::dmat2(K);
            glm::dvec2 mean = glm::dvec2(n0) + Ad * (up - glm::dvec2(u0));
            glm::dmat2 C = AK * Spd * glm::transpose(AK) + glm::dmat2(double(sigmaR) * sigmaR);
            // Points within ~2 standard deviations along C's axes (in the hit's frame: minus t).
            std::vector<glm::vec2> s;
            double sx = std::sqrt(C[0][0]), sy = std::sqrt(C[1][1]);
            for (double a : {-1.5, 0.0, 1.0})
                for (double b : {-1.0, 0.0, 1.5})
                    s.push_back(glm::vec2(mean + glm::dvec2(a * sx, b * sy) - glm::dvec2(shift)));
            std::vector<float> d = g.ndf(q, s);
            for (size_t i = 0; i < s.size(); ++i) {
                double want = gauss2(glm::dvec2(s[i]) + glm::dvec2(shift), mean, C[0][0], C[1][0], C[1][1]);
                if (want < 1e-3 * gauss2(mean, mean, C[0][0], C[1][0], C[1][1])) continue;
                // Float: s is stored to 2^-24 relative; the exponent's argument (s - m)/sigma_r
                // then carries ~|s| 6e-8 / sigma_r absolute error: 6e-4 at sigma_r = 1e-4.
                double tol = 1e-4 + 3.0 * 6e-8 * 0.2 / sigmaR * 3.0;
                EXPECT_NEAR(d[i] / want, 1.0, tol) << "trial " << trial << " sigma_r " << sigmaR << " s " << i;
            }
        }
    }
}

// Failure mode 8: the pyramid only skips what cannot contribute: pruned = unpruned up to the
// truncated tails, each below exp(-GLINT_PRUNE_SIGMAS^2 / 2) = 1.5e-8 of its element's peak
// w_i / (2 pi sqrt(det C_i)) <= w_i / (2 pi sigma_r^2), so all of them below 1.5e-8 E / (2 pi
// sigma_r^2) (E = sum w_i). Half the half vectors are drawn round the map's normal at the
// footprint's centre, where the glints are (the brushed map's lobe is a thin line that uniform
// draws rarely meet); on curved queries less the shift, the hit frame's s of that normal.
TEST(Glint, PrunedEqualsUnpruned) {
    const std::vector<SceneNormalMap> maps = {smoothRandomMap(128, 0.3f, 5, false), smoothRandomMap(128, 0.3f, 6, true)};
    Glints g(maps);
    std::mt19937 rng(9);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    std::normal_distribution<float> Z(0.0f, 1.0f);
    int compared = 0;
    for (int map = 0; map < 2; ++map)
        for (float fp : {0.0f, 1.0f, 9.0f, 100.0f, -9.0f, -100.0f}) {  // negative: curved, |fp|
            NdfQuery q;
            q.map = map;
            q.base = {int(U(rng) * 128), int(U(rng) * 128)};
            q.frac = {U(rng), U(rng)};
            if (fp < 0.0f) {  // strongly curved: the pyramid's boxes must widen by what K adds
                fp = -fp;
                q.curvature = {0.01f, 0.003f, -0.002f, 0.008f};
                q.shift = {0.02f, -0.01f};
            }
            q.s00 = fp; q.s01 = 0.3f * fp; q.s11 = 0.5f * fp;
            q.sigmaR = 0.005f;
            const SceneNormalMap& m = maps[size_t(map)];
            const float* nc = &m.normals[3 * (size_t(m.height - 1 - q.base.y) * size_t(m.width) + size_t(q.base.x))];
            const glm::vec2 lobe = glm::vec2(nc[0], nc[1]) - q.shift;
            std::vector<glm::vec2> s;
            for (int k = 0; k < 200; ++k) s.push_back(glm::vec2(U(rng) - 0.5f, U(rng) - 0.5f) * 0.5f);
            for (int k = 0; k < 200; ++k) s.push_back(lobe + 0.03f * glm::vec2(Z(rng), Z(rng)));
            float mass = 0.0f;
            std::vector<float> pruned = g.ndf(q, s, &mass);
            q.prune = false;
            std::vector<float> full = g.ndf(q, s);
            float peak = *std::max_element(full.begin(), full.end());
            const double tails = 1.5e-8 * mass / (2.0 * M_PI * q.sigmaR * q.sigmaR);
            int here = 0;
            for (size_t i = 0; i < s.size(); ++i) {
                EXPECT_LE(pruned[i], full[i] * (1.0f + 1e-5f) + 1e-30f);
                EXPECT_NEAR(pruned[i], full[i], 1e-5 * full[i] + tails) << "map " << map << " footprint " << fp;
                here += full[i] > 1e-3f * peak && full[i] > 100.0 * tails;
            }
            EXPECT_GT(here, 10) << "map " << map << " footprint " << fp << ": no glints compared";
            compared += here;
        }
    EXPECT_GT(compared, 200);  // the comparison saw real glints, not only zeros
}

// Failure mode 9: a query across the map's edge equals the same query on the map rolled by half
// a period (where that spot is interior).
TEST(Glint, TilingSeamEqualsRolledMap) {
    SceneNormalMap a = smoothRandomMap(64, 0.3f, 11, false);
    SceneNormalMap rolled = mapFromField(64, 64, [&](int x, int y) { return glints::elementNormal(a, x + 32, y + 32); });
    Glints g({a, rolled});
    std::vector<glm::vec2> s;
    for (int k = 0; k < 64; ++k) s.push_back(glm::vec2(std::cos(k * 0.4f), std::sin(k * 0.7f)) * (0.003f * k));
    for (glm::ivec2 base : {glm::ivec2(0, 0), glm::ivec2(63, 5), glm::ivec2(-1, 64 * 100)}) {
        NdfQuery q;
        q.base = base;
        q.frac = {0.1f, 0.9f};
        q.s00 = 4.0f; q.s01 = -1.0f; q.s11 = 2.0f;
        q.sigmaR = 0.01f;
        std::vector<float> da = g.ndf(q, s);
        q.map = 1;
        q.base = base - glm::ivec2(32, 32);
        std::vector<float> db = g.ndf(q, s);
        for (size_t i = 0; i < s.size(); ++i) EXPECT_NEAR(da[i], db[i], 1e-5f * da[i] + 1e-7f) << i;
    }
}

// Failure mode 4: D integrates over all s to E (1 to < 1e-3 once the footprint's floor damps the
// ripple); midpoint rule over [-1, 1]^2 with sigma_r = 0.02 (40 cells per sigma_r would be
// overkill: 1000^2 cells of 0.002 resolve a 0.02 Gaussian to ~1e-6).
TEST(Glint, NdfIntegratesToItsMass) {
    Glints g({smoothRandomMap(64, 0.25f, 21, false)});
    NdfQuery q;
    q.base = {10, 40};
    q.frac = {0.5f, 0.2f};
    q.s00 = 0.25f + 3.0f; q.s01 = 1.0f; q.s11 = 0.25f + 1.0f;
    q.sigmaR = 0.02f;
    const int n = 1000;
    std::vector<glm::vec2> s;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) s.push_back({-1.0f + (i + 0.5f) * 2.0f / n, -1.0f + (j + 0.5f) * 2.0f / n});
    float mass = 0.0f;
    std::vector<float> d = g.ndf(q, s, &mass);
    double sum = 0.0;
    for (float x : d) sum += double(x);
    sum *= (2.0 / n) * (2.0 / n);
    EXPECT_NEAR(mass, 1.0, 1e-3);
    EXPECT_NEAR(sum, mass, 1e-3 * mass);  // no normal of this map is near the disk's rim
}

// Failure mode 12: n = (a, 0) peaks at s = (a, 0); a map and footprint rotated by 90 degrees
// rotate D (s -> R s).
TEST(Glint, ConventionsAndRotation) {
    Glints flat({mapFromField(16, 16, [](int, int) { return glm::vec2(0.3f, 0.0f); })});
    NdfQuery q;
    q.sigmaR = 0.01f;
    std::vector<float> d = flat.ndf(q, {{0.3f, 0.0f}, {0.0f, 0.3f}, {0.35f, 0.0f}, {-0.3f, 0.0f}});
    EXPECT_GT(d[0], 1e5f * d[2]);  // 5 sigma_r away: exp(-12.5)
    EXPECT_EQ(d[1], 0.0f);
    EXPECT_EQ(d[3], 0.0f);

    // Rotation by +90 degrees: R (x, y) = (-y, x); map' at u is R n(R^-1 u).
    const int N = 64;
    SceneNormalMap a = smoothRandomMap(N, 0.3f, 31, false);
    SceneNormalMap r = mapFromField(N, N, [&](int x, int y) {
        // Element (x, y) of the rotated map sits at R applied to element (y, N - 1 - x).
        glm::vec2 n = glints::elementNormal(a, y, N - 1 - x);
        return glm::vec2(-n.y, n.x);
    });
    Glints g({a, r});
    NdfQuery qa;
    qa.base = {20, 30};
    qa.frac = {0.5f, 0.5f};  // an element centre, so the rotated centre is one too
    qa.s00 = 6.0f; qa.s01 = 2.0f; qa.s11 = 1.0f;
    qa.sigmaR = 0.01f;
    NdfQuery qr = qa;
    qr.map = 1;
    qr.base = {N - 1 - 30, 20};  // R (20.5, 30.5) about the map centre: (N - 30.5, 20.5)
    qr.s00 = qa.s11; qr.s01 = -qa.s01; qr.s11 = qa.s00;  // R Sigma R^T
    std::vector<glm::vec2> s, rs;
    std::mt19937 rng(2);
    std::uniform_real_distribution<float> U(-0.3f, 0.3f);
    for (int k = 0; k < 200; ++k) {
        s.push_back({U(rng), U(rng)});
        rs.push_back({-s.back().y, s.back().x});
    }
    std::vector<float> da = g.ndf(qa, s), dr = g.ndf(qr, rs);
    float peak = *std::max_element(da.begin(), da.end());
    EXPECT_GT(peak, 0.0f);
    for (size_t i = 0; i < s.size(); ++i) EXPECT_NEAR(da[i], dr[i], 2e-4f * da[i] + 1e-6f * peak) << i;
}

// Failure mode 11: zero and rank-1 footprints, J = 0, |s| at and beyond the rim, huge footprints,
// NaN positions: D finite and >= 0, exactly 0 for |s| >= 1 and for a NaN position.
TEST(Glint, DegenerateInputsStayFinite) {
    Glints g({smoothRandomMap(64, 0.3f, 41, true), mapFromField(8, 8, [](int, int) { return glm::vec2(0.0f); })});
    std::vector<glm::vec2> s = {{0, 0}, {0.1f, -0.2f}, {0.999999f, 0}, {1, 0}, {0, 1.1f}, {0.7071f, 0.7071f}};
    struct Fp { float s00, s01, s11; };
    for (int map = 0; map < 2; ++map)
        for (Fp fp : {Fp{0, 0, 0}, Fp{4, 2, 1}, Fp{1e6f, 0, 0}, Fp{1e-30f, 0, 1e-30f}, Fp{1e4f, 1e4f, 1e4f}})
            for (float sigmaR : {1e-5f, 1e-3f, 0.5f}) {
                NdfQuery q;
                q.map = map;
                q.base = {3, 1000000};
                q.frac = {0.25f, 0.999f};
                q.s00 = fp.s00; q.s01 = fp.s01; q.s11 = fp.s11;
                q.sigmaR = sigmaR;
                float mass = 0.0f;
                std::vector<float> d = g.ndf(q, s, &mass);
                EXPECT_TRUE(std::isfinite(mass) && mass > 0.0f);
                for (size_t i = 0; i < s.size(); ++i) {
                    EXPECT_TRUE(std::isfinite(d[i]) && d[i] >= 0.0f) << map << " " << fp.s00 << " " << sigmaR << " " << i;
                    if (glm::length(s[i]) >= 1.0f) EXPECT_EQ(d[i], 0.0f);
                }
                q.frac = {NAN, 0.5f};
                for (float x : g.ndf(q, s)) EXPECT_EQ(x, 0.0f);
            }
}

namespace {

dev::Material glintMaterial(float alpha, bool whiteFresnel) {
    dev::Material m{};
    m.eta = {0.2f, 0.92f, 1.1f, 0};  // copper
    m.k = {3.9f, 2.45f, 2.14f, 0};
    if (whiteFresnel) m.eta = {1, 1, 1, 0}, m.k = {1e4f, 1e4f, 1e4f, 0};
    m.alpha_x = m.alpha_y = alpha;
    m.type = MATERIAL_GLINT;
    m.reflectance_texture = m.normal_map = -1;
    m.glint_map = 0;
    return m;
}

glm::vec3 woAt(float thetaDegrees, float phi = 0.7f) {
    float t = glm::radians(thetaDegrees);
    return {std::sin(t) * std::cos(phi), std::sin(t) * std::sin(phi), std::cos(t)};
}

struct BrdfSamples {
    std::vector<dev::float4> raw;  // (wi, pdf), (weight, ok)
    bool ok(size_t k) const { return raw[2 * k + 1].w != 0.0f; }
    glm::vec3 wi(size_t k) const { return {raw[2 * k].x, raw[2 * k].y, raw[2 * k].z}; }
    float pdf(size_t k) const { return raw[2 * k].w; }
    glm::vec3 weight(size_t k) const { return {raw[2 * k + 1].x, raw[2 * k + 1].y, raw[2 * k + 1].z}; }
};

BrdfSamples sampleBrdf(const Glints& g, const dev::Material& m, const NdfQuery& q, glm::vec3 wo, uint32_t seed,
                       uint32_t n) {
    ocl::Context& ctx = test::deviceContext();
    ocl::Buffer mb(ctx, sizeof(m), &m), out(ctx, 2 * size_t(n) * sizeof(dev::float4));
    ocl::Kernel k = ctx.kernel("kernels/test_glints.cl", "test_glint_sample");
    cl_uint i = g.device->setArgs(k);
    k.arg(i, mb).arg(i + 1, q.baseRecord()).arg(i + 2, q.record0()).arg(i + 3, q.record1()).arg(i + 4, q.record2())
        .arg(i + 5, dev::float4{wo.x, wo.y, wo.z, 0}).arg(i + 6, seed).arg(i + 7, out).arg(i + 8, n).run(n);
    return {out.readVector<dev::float4>(2 * size_t(n))};
}

// (f, pdf) for pairs (wo, wi).
std::vector<dev::float4> evalBrdf(const Glints& g, const dev::Material& m, const NdfQuery& q,
                                  const std::vector<std::pair<glm::vec3, glm::vec3>>& pairs) {
    ocl::Context& ctx = test::deviceContext();
    std::vector<dev::float4> dirs;
    for (const auto& [wo, wi] : pairs) {
        dirs.push_back({wo.x, wo.y, wo.z, 0});
        dirs.push_back({wi.x, wi.y, wi.z, 0});
    }
    const uint32_t n = (uint32_t)pairs.size();
    ocl::Buffer mb(ctx, sizeof(m), &m), db = ocl::Buffer::fromVector(ctx, dirs), out(ctx, n * sizeof(dev::float4));
    ocl::Kernel k = ctx.kernel("kernels/test_glints.cl", "test_glint_eval");
    cl_uint i = g.device->setArgs(k);
    k.arg(i, mb).arg(i + 1, q.baseRecord()).arg(i + 2, q.record0()).arg(i + 3, q.record1()).arg(i + 4, q.record2())
        .arg(i + 5, db).arg(i + 6, out).arg(i + 7, n).run(n);
    return out.readVector<dev::float4>(n);
}

}  // namespace

// Failure mode 7: the sampler's directions follow its pdf. Binned on the projected half-vector
// disk, where D lives (a glint lobe is far too narrow for theta x phi cells): 10^6 samples in
// 80 x 80 cells over [-0.8, 0.8]^2; expected counts integrate D(s) / E over each cell where the
// reflected direction is above the surface (6 x 6 Gauss-Legendre points, finer where the
// surface's horizon crosses the cell); alpha = 0.01 with Sidak over the
// cases. A negative control, the expected counts 2% off in half the disk, must be rejected. Every
// sample's pdf and weight also match the BRDF's eval (relative 1e-3).
TEST(Glint, SamplerMatchesPdfChi2) {
    Glints g({smoothRandomMap(64, 0.3f, 51, false), smoothRandomMap(64, 0.3f, 52, true)});
    struct Case { int map; float theta; float sigmaR; float fp; bool curved = false; };
    std::vector<Case> cases = {{0, 0.0f, 0.02f, 4.0f}, {0, 40.0f, 0.01f, 1.0f}, {0, 75.0f, 0.02f, 16.0f},
                               {1, 30.0f, 0.01f, 4.0f}, {1, 20.0f, 0.01f, 9.0f, true}};
    const double alpha = test::sidak(0.01, (int)cases.size());
    const uint32_t N = 1000000;
    const int cells = 80, sub = 6;  // cells per axis; Gauss-Legendre points per cell and axis
    const float lo = -0.8f, width = 1.6f, cw = width / cells;
    for (const Case& c : cases) {
        SCOPED_TRACE("map " + std::to_string(c.map) + " theta " + std::to_string(c.theta));
        NdfQuery q;
        q.map = c.map;
        q.base = {17, 40};
        q.frac = {0.37f, 0.81f};
        q.s00 = 0.25f + c.fp; q.s01 = 0.3f * c.fp; q.s11 = 0.25f + 0.5f * c.fp;
        q.sigmaR = c.sigmaR;
        if (c.curved) {  // a pixel footprint on a curved surface: K spreads the lobe by ~2 sigma_r
            q.curvature = {0.006f, 0.002f, -0.001f, 0.005f};
            q.shift = {0.01f, -0.005f};
        }
        dev::Material m = glintMaterial(0.2f, false);
        glm::vec3 wo = woAt(c.theta);
        BrdfSamples smp = sampleBrdf(g, m, q, wo, 7u, N);
        std::vector<double> observed(size_t(cells) * cells, 0.0);
        std::vector<std::pair<glm::vec3, glm::vec3>> pairs;
        std::vector<size_t> pairSample;
        size_t outside = 0;
        for (uint32_t k = 0; k < N; ++k) {
            if (!smp.ok(k)) continue;
            glm::vec3 h = glm::normalize(wo + smp.wi(k));
            int i = int(std::floor((h.x - lo) / cw)), j = int(std::floor((h.y - lo) / cw));
            if (i < 0 || j < 0 || i >= cells || j >= cells) { ++outside; continue; }
            observed[size_t(i) * cells + j] += 1.0;
            if (k % 100 == 0) {
                pairs.push_back({wo, smp.wi(k)});
                pairSample.push_back(k);
            }
        }
        EXPECT_LT(outside, N / 1000);
        // Expected counts: D / E over each cell where the reflected direction is above the
        // surface, by 6 x 6 Gauss-Legendre points; a cell that the validity boundary crosses
        // (some points valid, some not) by 8 x 8 blocks of them. A midpoint rule was too coarse
        // for the test to hold: it missed 2.2% of the brushed map's lobe tail (a Gaussian of
        // sigma_r across cells 2 sigma_r wide, sub-points sigma_r / 3 apart) and took the
        // horizon's cut at 75 degrees to first order, so the p-values of a sampler that is right
        // to 0.2% at 1e7 samples fell below the threshold for many seeds.
        const reference::GaussRule gl = reference::gaussLegendre01(sub);
        auto valid = [&](glm::vec2 sp) {
            float s2 = glm::dot(sp, sp);
            if (!(s2 < 1.0f)) return false;
            glm::vec3 h(sp.x, sp.y, std::sqrt(1.0f - s2));
            float coh = glm::dot(wo, h);
            return coh > 0.0f && (2.0f * coh * h - wo).z > 0.0f;
        };
        std::vector<glm::vec2> grid;
        std::vector<double> weight;  // of each point, as a fraction of its cell's area
        std::vector<size_t> owner;
        for (int i = 0; i < cells; ++i)
            for (int j = 0; j < cells; ++j) {
                auto addPoints = [&](int blocks) {
                    for (int bi = 0; bi < blocks; ++bi)
                        for (int bj = 0; bj < blocks; ++bj)
                            for (int a = 0; a < sub; ++a)
                                for (int b = 0; b < sub; ++b) {
                                    grid.push_back({float(lo + (i + (bi + gl.x[a]) / blocks) * cw),
                                                    float(lo + (j + (bj + gl.x[b]) / blocks) * cw)});
                                    weight.push_back(gl.w[a] * gl.w[b] / (blocks * blocks));
                                    owner.push_back(size_t(i) * cells + j);
                                }
                };
                size_t first = grid.size();
                addPoints(1);
                size_t validPoints = 0;
                for (size_t p = first; p < grid.size(); ++p) validPoints += valid(grid[p]);
                if (validPoints > 0 && validPoints < grid.size() - first) {
                    grid.resize(first);
                    weight.resize(first);
                    owner.resize(first);
                    addPoints(8);
                }
            }
        float mass = 0.0f;
        std::vector<float> d = g.ndf(q, grid, &mass);
        std::vector<double> expected(size_t(cells) * cells, 0.0);
        for (size_t p = 0; p < grid.size(); ++p)
            if (valid(grid[p])) expected[owner[p]] += double(d[p]) / mass * (double(cw) * cw) * weight[p] * N;
        test::Chi2Result r = test::chi2Test(observed, expected);
        EXPECT_GT(r.pValue, alpha) << "chi2 " << r.statistic << " dof " << r.dof;
        std::vector<double> off = expected;
        for (size_t cell = 0; cell < off.size(); ++cell)
            if (cell % cells < size_t(cells / 2)) off[cell] *= 1.02;
        EXPECT_LT(test::chi2Test(observed, off).pValue, alpha) << "the negative control passed";

        std::vector<dev::float4> ev = evalBrdf(g, m, q, pairs);
        size_t pdfMismatch = 0, weightMismatch = 0;
        for (size_t p = 0; p < ev.size(); ++p) {
            size_t k = pairSample[p];
            glm::vec3 f(ev[p].x, ev[p].y, ev[p].z), wi = smp.wi(k);
            if (std::abs(ev[p].w - smp.pdf(k)) > 1e-3f * smp.pdf(k)) ++pdfMismatch;
            glm::vec3 want = f * wi.z / smp.pdf(k);
            if (glm::length(want - smp.weight(k)) > 1e-3f * glm::length(want) + 1e-6f) ++weightMismatch;
        }
        EXPECT_EQ(pdfMismatch, 0u);
        EXPECT_EQ(weightMismatch, 0u);
    }
}

// Failure mode 10: f(wo, wi) = f(wi, wo), f >= 0 and finite, pdf >= 0 and finite, to grazing
// angles; and the white-furnace albedo (F = 1, no Smith term) at normal incidence is the share of
// D whose reflection stays above the surface: <= 1 (4 standard errors), reported.
TEST(Glint, BrdfIsReciprocalFiniteAndConservesEnergy) {
    Glints g({smoothRandomMap(64, 0.3f, 61, false)});
    NdfQuery q;
    q.base = {5, 9};
    q.frac = {0.5f, 0.25f};
    q.s00 = 2.25f; q.s01 = 0.5f; q.s11 = 1.25f;
    q.sigmaR = 0.01f;
    dev::Material m = glintMaterial(0.3f, false);
    std::mt19937 rng(4);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    std::vector<std::pair<glm::vec3, glm::vec3>> pairs, swapped;
    for (int k = 0; k < 20000; ++k) {
        float ta = k % 10 == 0 ? 89.9f : 89.0f * U(rng), tb = k % 7 == 0 ? 89.99f : 89.0f * U(rng);
        glm::vec3 a = woAt(ta, 6.2831853f * U(rng)), b = woAt(tb, 6.2831853f * U(rng));
        // Aim half of the pairs at the lobe: b reflected about a normal the map has.
        if (k % 2) {
            glm::vec2 n = glints::elementNormal(smoothRandomMap(64, 0.3f, 61, false), 5, 9);
            glm::vec3 h = glm::normalize(glm::vec3(n.x, n.y, 1.0f));
            b = 2.0f * glm::dot(a, h) * h - a;
            if (b.z <= 0.0f) continue;
        }
        pairs.push_back({a, b});
        swapped.push_back({b, a});
    }
    std::vector<dev::float4> fab = evalBrdf(g, m, q, pairs), fba = evalBrdf(g, m, q, swapped);
    size_t nonzero = 0;
    for (size_t k = 0; k < pairs.size(); ++k) {
        glm::vec3 x(fab[k].x, fab[k].y, fab[k].z), y(fba[k].x, fba[k].y, fba[k].z);
        ASSERT_TRUE(std::isfinite(x.x) && std::isfinite(x.y) && std::isfinite(x.z) && std::isfinite(fab[k].w)) << k;
        ASSERT_GE(std::min({x.x, x.y, x.z, fab[k].w}), 0.0f) << k;
        EXPECT_NEAR(x.x, y.x, 1e-4f * x.x + 1e-30f) << k;
        nonzero += x.x > 0.0f;
    }
    EXPECT_GT(nonzero, pairs.size() / 4);

    dev::Material white = glintMaterial(0.0f, true);
    const uint32_t N = 400000;
    BrdfSamples smp = sampleBrdf(g, white, q, {0, 0, 1}, 3u, N);
    double sum = 0.0, sum2 = 0.0;
    for (uint32_t k = 0; k < N; ++k) {
        double w = smp.ok(k) ? smp.weight(k).x : 0.0;
        sum += w;
        sum2 += w * w;
    }
    double mean = sum / N, se = std::sqrt(std::max(0.0, sum2 / N - mean * mean) / N);
    std::printf("[ glint ] white furnace at normal incidence: albedo %.5f +- %.5f (loss %.5f)\n", mean, se, 1.0 - mean);
    EXPECT_LE(mean, 1.0 + 4.0 * se + 1e-3);  // E = 1 to < 1e-3
    EXPECT_GT(mean, 0.9);
}

// The renderer's one-walk next-event evaluation and BSDF sample (bsdf_eval_and_sample, with
// glint_ndf_eval_pair inside) give what bsdf_eval and bsdf_sample give, bit for bit, pruned and
// unpruned, from the front and the back, for light directions on and off the lobe; without
// pdf_used the sample's direction and weight are the same, its pdf is left 0, and it is kept where
// the truncated D is 0.
TEST(Glint, EvalAndSampleInOneWalkEqualsTheTwoCalls) {
    SceneNormalMap brushed = smoothRandomMap(64, 0.4f, 17, true), bumpy = smoothRandomMap(64, 0.3f, 61, false);
    Glints g({brushed, bumpy});
    dev::Material m = glintMaterial(0.2f, false);
    ocl::Context& ctx = test::deviceContext();
    for (int map = 0; map < 2; ++map)
        for (bool prune : {true, false}) {
            NdfQuery q;
            q.map = map;
            q.base = {21, 40};
            q.frac = {0.3f, 0.8f};
            q.s00 = 3.0f; q.s01 = -0.7f; q.s11 = 1.5f;
            q.sigmaR = 0.01f;
            q.prune = prune;
            std::mt19937 rng(9 + map);
            std::uniform_real_distribution<float> U(0.0f, 1.0f);
            std::vector<dev::float4> dirs;
            const uint32_t n = 4000;
            for (uint32_t k = 0; k < n; ++k) {
                glm::vec3 wo = woAt(k % 50 == 0 ? 89.9f : 80.0f * U(rng), 6.2831853f * U(rng));
                glm::vec3 wi = woAt(85.0f * U(rng), 6.2831853f * U(rng));
                if (k % 2) {  // aimed at the lobe: wo reflected about a normal of the window (mirrored
                              // in x seen from the back, every third k: glint_map_s)
                    glm::vec2 nm = glints::elementNormal(map ? bumpy : brushed, 21 + int(k % 5) - 2, 40 + int(k % 3) - 1);
                    if (k % 3 == 0) nm.x = -nm.x;
                    glm::vec3 h(nm.x, nm.y, std::sqrt(std::max(0.0f, 1.0f - glm::dot(nm, nm))));
                    wi = 2.0f * glm::dot(wo, h) * h - wo;
                }
                if (k % 97 == 0) wi.z = -wi.z;  // below the surface: f = 0, the sample still taken
                dirs.push_back({wo.x, wo.y, wo.z, 0});
                dirs.push_back({wi.x, wi.y, wi.z, 0});
            }
            ocl::Buffer mb(ctx, sizeof(m), &m), db = ocl::Buffer::fromVector(ctx, dirs),
                out(ctx, 9 * size_t(n) * sizeof(dev::float4));
            ocl::Kernel kern = ctx.kernel("kernels/test_glints.cl", "test_glint_eval_and_sample");
            cl_uint i = g.device->setArgs(kern);
            kern.arg(i, mb).arg(i + 1, q.baseRecord()).arg(i + 2, q.record0()).arg(i + 3, q.record1())
                .arg(i + 4, q.record2()).arg(i + 5, db).arg(i + 6, 5u).arg(i + 7, out).arg(i + 8, n).run(n);
            std::vector<dev::float4> r = out.readVector<dev::float4>(9 * size_t(n));
            auto same = [](const dev::float4& a, const dev::float4& b) { return std::memcmp(&a, &b, sizeof(a)) == 0; };
            size_t lit = 0, sampled = 0, keptOnlyWithoutPdf = 0;
            for (uint32_t k = 0; k < n; ++k) {
                const dev::float4* two = &r[6 * size_t(k)];
                const dev::float4* noPdf = &r[6 * size_t(n) + 3 * size_t(k)];
                for (int j = 0; j < 3; ++j)
                    ASSERT_TRUE(same(two[j], two[3 + j]))
                        << "map " << map << " prune " << prune << " k " << k << " record " << j;
                ASSERT_TRUE(same(noPdf[0], two[0])) << k;
                bool ok = two[2].w != 0.0f, okNoPdf = noPdf[2].w != 0.0f;
                if (ok) {
                    ASSERT_TRUE(okNoPdf) << k;
                    EXPECT_EQ(noPdf[1].x, two[1].x); EXPECT_EQ(noPdf[1].y, two[1].y); EXPECT_EQ(noPdf[1].z, two[1].z);
                    EXPECT_EQ(noPdf[1].w, 0.0f) << k;
                    ASSERT_TRUE(same(noPdf[2], two[2])) << k;
                }
                keptOnlyWithoutPdf += okNoPdf && !ok;
                lit += two[0].x > 0.0f;
                sampled += ok;
            }
            // Not vacuous: the light directions reach the lobe, the samples succeed.
            EXPECT_GT(lit, n / 5) << "map " << map;
            EXPECT_GT(sampled, n * 9 / 10) << "map " << map;
            EXPECT_LE(keptOnlyWithoutPdf, n / 1000) << "map " << map;
        }
}

// The footprint rules (glints/footprint.cl): full covariance scale (dx dx^T + dy dy^T), the
// seed's two axes at two standard deviations, the cap on the largest deviation (shape kept), the
// floor added to every footprint, and NaN differentials treated as none.
TEST(Glint, FootprintRules) {
    ocl::Context& ctx = test::deviceContext();
    const float scale = 1.0f / (12.0f * 16.0f), floor2 = 0.25f;
    struct In { glm::vec2 dx, dy; };
    std::vector<In> in = {{{8, 0}, {0, 4}}, {{6, 2}, {-1, 3}}, {{2000, 0}, {0, 1}}, {{NAN, 1}, {0, 1}}, {{0, 0}, {0, 0}}};
    std::vector<dev::float4> rec;
    for (const In& i : in) rec.push_back({i.dx.x, i.dx.y, i.dy.x, i.dy.y});
    auto run = [&](uint32_t mode) {
        ocl::Buffer ib = ocl::Buffer::fromVector(ctx, rec), out(ctx, rec.size() * sizeof(dev::float4));
        uint32_t n = (uint32_t)rec.size();
        ctx.kernel("kernels/test_glints.cl", "test_glint_footprint").arg(0, ib).arg(1, scale).arg(2, mode).arg(3, out)
            .arg(4, n).run(n);
        return out.readVector<dev::float4>(n);
    };
    std::vector<dev::float4> full = run(GLINT_FOOTPRINT_FULL), axes = run(GLINT_FOOTPRINT_AXES);
    // Full: case 1.
    EXPECT_NEAR(full[1].x, scale * (36 + 1) + floor2, 1e-5f);
    EXPECT_NEAR(full[1].y, scale * (12 - 3), 1e-5f);
    EXPECT_NEAR(full[1].z, scale * (4 + 9) + floor2, 1e-5f);
    // Axes: case 0 has orthogonal differentials: sigma = |d| / 2 along each, per sqrt(spp).
    EXPECT_NEAR(axes[0].x, 3.0f * scale * 64 + floor2, 1e-4f);  // (|d| / 2)^2 / spp = 3 scale |d|^2
    EXPECT_NEAR(axes[0].z, 3.0f * scale * 16 + floor2, 1e-4f);
    EXPECT_NEAR(axes[0].y, 0.0f, 1e-6f);
    // Cap: the long axis is scaled to GLINT_FOOTPRINT_MAX_SIGMA, the short one by the same factor.
    const float cap2 = GLINT_FOOTPRINT_MAX_SIGMA * GLINT_FOOTPRINT_MAX_SIGMA;
    EXPECT_NEAR(full[2].x, cap2 + floor2, 1e-2f);
    EXPECT_NEAR(full[2].z, scale * cap2 / (scale * 4e6f) + floor2, 1e-5f);
    // No (or NaN) differentials: the floor alone.
    for (int k : {3, 4}) {
        EXPECT_FLOAT_EQ(full[k].x, floor2) << k;
        EXPECT_FLOAT_EQ(full[k].y, 0.0f) << k;
        EXPECT_FLOAT_EQ(full[k].z, floor2) << k;
    }
}

// Failure mode 3: the float kernel against the independent double reference (quadrature of the
// element model, src/host/reference/) on brushed Jacobians (rank 1): a smooth one-axis field and
// the committed generator's brushed map, sigma_r down to 1e-4, footprints from the floor to
// anisotropic 10 texels, centres near the origin and near 1e6 texels (tiling). Relative error
// < 1e-3 wherever D is at least 1e-3 of the largest value seen for that query.
TEST(Glint, KernelMatchesDoubleReference) {
    std::vector<SceneNormalMap> maps = {smoothRandomMap(128, 0.3f, 71, true)};
    {
        // The committed 1024^2 brushed map, cropped to 256^2 (the crop's seam does not matter:
        // queries stay inside it).
        SceneNormalMap full = readNormalMap(std::string(KETTLE_SCENES_DIR) + "/../data/normalmaps/brushed-1024.png", {});
        maps.push_back(mapFromField(256, 256, [&](int x, int y) { return glints::elementNormal(full, x + 300, y + 500); }));
    }
    Glints g(maps);
    std::vector<reference::NormalMapD> refs = {referenceMap(maps[0]), referenceMap(maps[1])};
    struct Fp { float s00, s01, s11; };
    int compared = 0;
    double worst = 0.0;
    for (int map = 0; map < 2; ++map)
        for (float sigmaR : {1e-2f, 1e-3f, 1e-4f})
            for (Fp fp : {Fp{0.25f, 0, 0.25f}, Fp{1.25f, 0.4f, 0.5f}, Fp{10.0f, -3.0f, 2.0f}})
                for (int far = 0; far < 2; ++far) {
                    NdfQuery q;
                    q.map = map;
                    int w = maps[size_t(map)].width;
                    // Far: the same spot of the map, a million texels (and whole periods) away.
                    int shift = far ? w * (1000000 / w) : 0;
                    q.base = {40 + shift, 70 + shift};
                    q.frac = {0.3f, 0.55f};
                    q.s00 = fp.s00; q.s01 = fp.s01; q.s11 = fp.s11;
                    q.sigmaR = sigmaR;
                    // Half vectors where D lives: the normals of elements near u_p, nudged by a
                    // fraction of the lobe's width.
                    std::vector<glm::vec2> s;
                    for (int k = -2; k <= 2; ++k) {
                        glm::vec2 n = glints::elementNormal(maps[size_t(map)], 40 + k, 70 - k);
                        s.push_back(n);
                        s.push_back(n + glm::vec2(0.3f, -0.7f) * sigmaR);
                    }
                    std::vector<float> d = g.ndf(q, s);
                    reference::FootprintD f = referenceFootprint(q);
                    std::vector<double> r(s.size());
                    double peak = 0.0;
                    for (size_t i = 0; i < s.size(); ++i) {
                        r[i] = reference::pndfElements(refs[size_t(map)], f, s[i].x, s[i].y, sigmaR, GLINT_SIGMA_H);
                        peak = std::max(peak, r[i]);
                    }
                    for (size_t i = 0; i < s.size(); ++i) {
                        if (!(r[i] > 1e-3 * peak)) continue;
                        double rel = std::abs(double(d[i]) - r[i]) / r[i];
                        worst = std::max(worst, rel);
                        ++compared;
                        EXPECT_LT(rel, 1e-3) << "map " << map << " sigma_r " << sigmaR << " footprint " << fp.s00
                                             << (far ? " far" : "") << " s " << i << ": " << d[i] << " vs " << r[i];
                    }
                }
    std::printf("[ glint ] kernel vs double reference: %d comparisons, worst relative error %.3g\n", compared, worst);
    EXPECT_GT(compared, 150);
}

// The renderer's query of a hit (glint_query_for_hit): uv scaled by the map's own width and
// height into texels, split into integer texel and fraction, differentials scaled likewise into
// the footprint; a NaN or out-of-range uv makes the query invalid (D = 0), not undefined.
TEST(Glint, QueryForHitScalesUvAndDifferentialsToTexels) {
    Glints g({mapFromField(64, 32, [](int, int) { return glm::vec2(0.0f); })});
    ocl::Context& ctx = test::deviceContext();
    const float scale = 1.0f / 12.0f;
    std::vector<dev::float4> in = {{0.3f, 0.6f, 0.01f, 0.0f}, {0.0f, 0.02f, 0.005f, 0.0f},
                                   {-1.25f, 2.5f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.005f, 0.0f},
                                   {NAN, 0.5f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.005f, 0.0f},
                                   {1e9f, 0.5f, 0.0f, 0.0f}, {0.0f, 0.0f, 0.005f, 0.0f}};
    const uint32_t n = 4;
    ocl::Buffer ib = ocl::Buffer::fromVector(ctx, in), out(ctx, 2 * n * sizeof(dev::float4));
    ctx.kernel("kernels/test_glints.cl", "test_glint_query_for_hit").arg(0, g.device->maps).arg(1, ib).arg(2, scale)
        .arg(3, out).arg(4, n).run(n);
    std::vector<dev::float4> r = out.readVector<dev::float4>(2 * n);
    // uv (0.3, 0.6) on 64 x 32: (19.2, 19.2) texels.
    EXPECT_EQ(r[0].x, 19.0f);
    EXPECT_EQ(r[0].y, 19.0f);
    EXPECT_NEAR(r[0].z, 0.2f, 1e-5f);
    EXPECT_NEAR(r[0].w, 0.2f, 1e-5f);
    // duv/dx = (0.01, 0) -> (0.64, 0) texels; duv/dy = (0, 0.02) -> (0, 0.64).
    EXPECT_NEAR(r[n].x, scale * 0.64f * 0.64f + 0.25f, 1e-6f);
    EXPECT_NEAR(r[n].y, 0.0f, 1e-7f);
    EXPECT_NEAR(r[n].z, scale * 0.64f * 0.64f + 0.25f, 1e-6f);
    // Negative uv: floor, not truncation.
    EXPECT_EQ(r[1].x, -80.0f);
    EXPECT_EQ(r[1].y, 80.0f);
    EXPECT_NEAR(r[1].z, 0.0f, 1e-6f);
    // NaN and beyond 2^30 texels: invalid.
    EXPECT_TRUE(std::isnan(r[n + 2].x));
    EXPECT_TRUE(std::isnan(r[n + 3].x));
}

// --glint-footprint pixel's query for a camera ray's point and distant lights (glint_pixel_query):
// centred on the pixel (uv - duv/dx ox - duv/dy oy), its covariance var_x dx dx^T + var_y dy dy^T
// (x with x); capped to f of it, the centre keeps sqrt(1 - f) of the offset. Every other light and
// hit takes FULL's rule (glint_query_for_path_hit).
TEST(Glint, PixelFootprintQueryIsCentredOnThePixelAndKeepsPartOfTheOffsetWhenCapped) {
    Glints g({mapFromField(64, 32, [](int, int) { return glm::vec2(0.0f); })});
    ocl::Context& ctx = test::deviceContext();
    dev::RenderParams prm{};
    prm.glint_footprint_mode = GLINT_FOOTPRINT_PIXEL;
    prm.glint_footprint_scale = 1.0f / 48.0f;
    prm.glint_pixel_var_x = 1.0f / 12.0f;
    prm.glint_pixel_var_y = 1.0f / 3.0f;
    dev::RenderParams capped = prm;
    capped.glint_pixel_var_x = capped.glint_pixel_var_y = 1.0f / 3.0f;
    // duv/dx (0.01, 0.0025) and duv/dy (0, 0.02): (0.64, 0.08) and (0, 0.64) texels on 64 x 32.
    // Capped: (0.5, 0) and (0, 1): 32 texels, variance 1024 / 3 per axis, f = 0.75, sqrt(1 - f) = 1/2.
    // Per query: (uv, duv/dx), (duv/dy, film offset), (pixel?, sigma_r), curvature per uv.
    const dev::float4 curv{0.5f, 0.1f, -0.2f, 0.3f}, flat{0, 0, 0, 0};
    std::vector<dev::float4> small = {{0.3f, 0.6f, 0.01f, 0.0025f}, {0.0f, 0.02f, 0.25f, -0.4f}, {1, 0.005f, 0, 0}, flat,
                                      {0.3f, 0.6f, 0.01f, 0.0025f}, {0.0f, 0.02f, 0.25f, -0.4f}, {0, 0.005f, 0, 0}, curv,
                                      {0.3f, 0.6f, 0.01f, 0.0025f}, {0.0f, 0.02f, 0.25f, -0.4f}, {1, 0.005f, 0, 0}, curv};
    std::vector<dev::float4> large = {{0.3f, 0.6f, 0.5f, 0.0f}, {0.0f, 1.0f, 0.2f, 0.1f}, {1, 0.005f, 0, 0}, flat};
    auto query = [&](const dev::RenderParams& p, const std::vector<dev::float4>& in) {
        uint32_t n = uint32_t(in.size() / 4);
        ocl::Buffer pb = ocl::Buffer::fromVector(ctx, std::vector<dev::RenderParams>{p});
        ocl::Buffer ib = ocl::Buffer::fromVector(ctx, in), out(ctx, 4 * n * sizeof(dev::float4));
        ctx.kernel("kernels/test_glints.cl", "test_glint_query_for_path_hit").arg(0, pb).arg(1, g.device->maps)
            .arg(2, ib).arg(3, out).arg(4, n).run(n);
        return out.readVector<dev::float4>(4 * n);
    };
    auto texel = [](const dev::float4& r) { return glm::vec2(r.x + r.z, r.y + r.w); };
    std::vector<dev::float4> r = query(prm, small);
    const uint32_t n = 3;
    // Camera hit: centre (0.3 - 0.0025, 0.6 - 0.000625 + 0.008) = (19.04, 19.436) texels.
    EXPECT_NEAR(texel(r[0]).x, 19.04f, 1e-4f);
    EXPECT_NEAR(texel(r[0]).y, 19.436f, 1e-4f);
    EXPECT_NEAR(r[n].x, 0.4096f / 12.0f + 0.25f, 1e-6f);
    EXPECT_NEAR(r[n].y, 0.0512f / 12.0f, 1e-6f);
    EXPECT_NEAR(r[n].z, 0.0064f / 12.0f + 0.4096f / 3.0f + 0.25f, 1e-6f);
    // The path's query: at uv, with the footprint scale's covariance; flat whatever the surface.
    EXPECT_NEAR(texel(r[1]).x, 19.2f, 1e-4f);
    EXPECT_NEAR(texel(r[1]).y, 19.2f, 1e-4f);
    EXPECT_NEAR(r[n + 1].x, 0.4096f / 48.0f + 0.25f, 1e-6f);
    EXPECT_NEAR(r[n + 1].y, 0.0512f / 48.0f, 1e-6f);
    EXPECT_NEAR(r[n + 1].z, (0.0064f + 0.4096f) / 48.0f + 0.25f, 1e-6f);
    for (uint32_t i : {0u, 1u}) {
        EXPECT_EQ(r[2 * n + i].x, 0.0f);
        EXPECT_EQ(r[3 * n + i].x, 0.0f);
    }
    // Curved, the camera hit's query: K per texel (curvature / (64, 32)) times A = I - floor^2
    // Sigma^-1 (the turn follows the pixel's share of an offset, not the floor's), and the shift
    // K_uv (uv - centre) with uv - centre = (0.0025, -0.007375).
    EXPECT_NEAR(texel(r[2]).x, 19.04f, 1e-4f);
    {
        const double f2 = double(GLINT_FOOTPRINT_MIN_SIGMA) * GLINT_FOOTPRINT_MIN_SIGMA;
        const double s00 = r[n + 2].x, s01 = r[n + 2].y, s11 = r[n + 2].z, det = s00 * s11 - s01 * s01;
        const double a00 = 1 - f2 * s11 / det, a01 = f2 * s01 / det, a11 = 1 - f2 * s00 / det;
        const double k[4] = {0.5 / 64, 0.1 / 32, -0.2 / 64, 0.3 / 32};
        const double want[4] = {k[0] * a00 + k[1] * a01, k[0] * a01 + k[1] * a11, k[2] * a00 + k[3] * a01,
                                k[2] * a01 + k[3] * a11};
        EXPECT_LT(a00, 0.5);  // the floor is a good share of this small footprint: A matters here
        EXPECT_NEAR(r[2 * n + 2].x, want[0], 1e-6 * std::abs(k[0]));
        EXPECT_NEAR(r[2 * n + 2].y, want[1], 1e-6 * std::abs(k[0]));
        EXPECT_NEAR(r[2 * n + 2].z, want[2], 1e-6 * std::abs(k[0]));
        EXPECT_NEAR(r[2 * n + 2].w, want[3], 1e-6 * std::abs(k[0]));
    }
    EXPECT_NEAR(r[3 * n + 2].x, 0.5f * 0.0025f - 0.1f * 0.007375f, 2e-7f);
    EXPECT_NEAR(r[3 * n + 2].y, -0.2f * 0.0025f - 0.3f * 0.007375f, 2e-7f);
    {
        // The pyramid's widening per axis: |K| (max |d| over the window + reach), the window
        // lo..hi as glint_query_make has it, K the query's (K A above).
        const double h2 = double(GLINT_SIGMA_H) * GLINT_SIGMA_H, reach = double(GLINT_PRUNE_SIGMAS) * GLINT_SIGMA_H;
        const double bx = r[2].x, by = r[2].y, fx = r[2].z, fy = r[2].w;
        const double rx = GLINT_WINDOW_SIGMAS * std::sqrt(h2 + r[n + 2].x), ry = GLINT_WINDOW_SIGMAS * std::sqrt(h2 + r[n + 2].z);
        const double lox = bx + std::ceil(fx - 0.5 - rx), hix = bx + std::floor(fx - 0.5 + rx);
        const double loy = by + std::ceil(fy - 0.5 - ry), hiy = by + std::floor(fy - 0.5 + ry);
        const double dx = std::max(bx - lox + fx - 0.5, hix - bx + 0.5 - fx);
        const double dy = std::max(by - loy + fy - 0.5, hiy - by + 0.5 - fy);
        const dev::float4& k = r[2 * n + 2];
        const double tx = std::abs(k.x) * (dx + reach) + std::abs(k.y) * (dy + reach);
        const double ty = std::abs(k.z) * (dx + reach) + std::abs(k.w) * (dy + reach);
        EXPECT_NEAR(r[3 * n + 2].z, tx, 1e-5 * tx);
        EXPECT_NEAR(r[3 * n + 2].w, ty, 1e-5 * ty);
    }
    // Capped: centre uv - (1 - 1/2) (0.1, 0.1) = (0.25, 0.55) = (16, 17.6) texels; 256 per axis.
    r = query(capped, large);
    EXPECT_NEAR(texel(r[0]).x, 16.0f, 1e-4f);
    EXPECT_NEAR(texel(r[0]).y, 17.6f, 1e-4f);
    EXPECT_NEAR(r[1].x, 256.25f, 1e-3f);
    EXPECT_NEAR(r[1].y, 0.0f, 1e-4f);
    EXPECT_NEAR(r[1].z, 256.25f, 1e-3f);
}

}  // namespace kettle
