// BSDF samplers held against their pdfs (chi-square, Mitsuba/pbrt method), sample weights against
// f cos / pdf, and every BSDF's reciprocity and non-negativity, on the device (PoCL).
#include "device_fixture.h"
#include "shared/types.h"
#include "statistics.h"

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>

namespace kettle {
namespace {

dev::Material diffuse(float r) {
    dev::Material m{};
    m.reflectance = {r, r, r, 0};
    m.type = MATERIAL_DIFFUSE;
    m.reflectance_texture = -1;
    return m;
}

dev::Material conductor(float ax, float ay) {
    dev::Material m{};
    m.eta = {0.2f, 0.92f, 1.1f, 0};  // copper
    m.k = {3.9f, 2.45f, 2.14f, 0};
    m.alpha_x = ax;
    m.alpha_y = ay;
    m.type = MATERIAL_CONDUCTOR;
    m.reflectance_texture = -1;
    return m;
}

struct Case {
    std::string name;
    dev::Material material;
    float thetaDegrees;
};

std::vector<Case> samplerCases() {
    std::vector<Case> cases;
    for (float theta : {10.0f, 60.0f, 85.0f}) {
        std::string t = std::to_string((int)theta);
        cases.push_back({"diffuse/theta" + t, diffuse(0.8f), theta});
        cases.push_back({"ggx 0.1/theta" + t, conductor(0.1f, 0.1f), theta});
        cases.push_back({"ggx 0.5/theta" + t, conductor(0.5f, 0.5f), theta});
        cases.push_back({"ggx aniso 0.05x0.4/theta" + t, conductor(0.05f, 0.4f), theta});
        cases.push_back({"ggx aniso 0.5x0.1/theta" + t, conductor(0.5f, 0.1f), theta});
    }
    return cases;
}

glm::vec3 woAt(float thetaDegrees) {
    float t = glm::radians(thetaDegrees);
    return {std::sin(t) * std::cos(0.7f), std::sin(t) * std::sin(0.7f), std::cos(t)};  // phi off the axes
}

dev::float4 f4(glm::vec3 v, float w = 0.0f) { return {v.x, v.y, v.z, w}; }

std::vector<dev::float4> evalPairs(ocl::Context& ctx, const dev::Material& m, const std::vector<dev::float4>& dirs) {
    ocl::Buffer mb(ctx, sizeof(m), &m), db = ocl::Buffer::fromVector(ctx, dirs), out(ctx, dirs.size() / 2 * sizeof(dev::float4));
    uint32_t n = (uint32_t)(dirs.size() / 2);
    ctx.kernel("kernels/test_bsdf.cl", "test_bsdf_eval").arg(0, mb).arg(1, db).arg(2, out).arg(3, n).run(n);
    return out.readVector<dev::float4>(n);
}

}  // namespace

// 10^6 samples per case, binned over the upper hemisphere in 64 theta x 128 phi cells; expected
// counts integrate the evaluated pdf over each cell (8 x 8 midpoint sub-samples). alpha = 0.01
// over all cases with the Sidak correction. Also: every sample's pdf and weight agree with
// bsdf_eval (relative 1e-3), and no sample goes below the surface.
TEST(Bsdf, SamplersPassChi2AndMatchEval) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t N = 1000000;
    const int thetaBins = 64, phiBins = 128, sub = 8;
    const double dTheta = M_PI / 2 / thetaBins, dPhi = 2 * M_PI / phiBins;
    std::vector<Case> cases = samplerCases();
    const double alpha = test::sidak(0.01, (int)cases.size());

    // The cell sub-sample directions are the same for every case.
    std::vector<glm::vec3> grid;
    for (int i = 0; i < thetaBins; ++i)
        for (int j = 0; j < phiBins; ++j)
            for (int a = 0; a < sub; ++a)
                for (int b = 0; b < sub; ++b) {
                    double th = (i + (a + 0.5) / sub) * dTheta, ph = (j + (b + 0.5) / sub) * dPhi;
                    grid.push_back(glm::vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
                }

    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        glm::vec3 wo = woAt(c.thetaDegrees);
        ocl::Buffer mb(ctx, sizeof(c.material), &c.material), out(ctx, 2 * N * sizeof(dev::float4));
        ctx.kernel("kernels/test_bsdf.cl", "test_bsdf_sample").arg(0, mb).arg(1, f4(wo)).arg(2, 17u).arg(3, out).arg(4, N).run(N);
        std::vector<dev::float4> s = out.readVector<dev::float4>(2 * N);

        std::vector<double> observed(thetaBins * phiBins, 0.0);
        std::vector<dev::float4> pairs;
        size_t below = 0;
        for (uint32_t k = 0; k < N; ++k) {
            if (s[2 * k + 1].w == 0.0f) continue;
            glm::vec3 wi(s[2 * k].x, s[2 * k].y, s[2 * k].z);
            if (wi.z <= 0.0f) { ++below; continue; }
            double th = std::acos(std::min(1.0f, wi.z)), ph = std::atan2(wi.y, wi.x);
            if (ph < 0) ph += 2 * M_PI;
            int i = std::min(thetaBins - 1, (int)(th / dTheta)), j = std::min(phiBins - 1, (int)(ph / dPhi));
            observed[i * phiBins + j] += 1.0;
            if (k % 50 == 0) {  // a subset for the eval consistency check
                pairs.push_back(f4(wo));
                pairs.push_back(f4(wi, (float)k));
            }
        }
        EXPECT_EQ(below, 0u);

        std::vector<dev::float4> gridPairs;
        gridPairs.reserve(2 * grid.size());
        for (const glm::vec3& wi : grid) {
            gridPairs.push_back(f4(wo));
            gridPairs.push_back(f4(wi));
        }
        std::vector<dev::float4> pdfs = evalPairs(ctx, c.material, gridPairs);
        std::vector<double> expected(thetaBins * phiBins, 0.0);
        for (int i = 0; i < thetaBins; ++i)
            for (int j = 0; j < phiBins; ++j)
                for (int a = 0; a < sub; ++a) {
                    double th = (i + (a + 0.5) / sub) * dTheta;
                    for (int b = 0; b < sub; ++b) {
                        size_t g = (((size_t)i * phiBins + j) * sub + a) * sub + b;
                        expected[i * phiBins + j] += pdfs[g].w * std::sin(th) * dTheta * dPhi / (sub * sub) * N;
                    }
                }
        test::Chi2Result r = test::chi2Test(observed, expected);
        EXPECT_GT(r.pValue, alpha) << "chi2 " << r.statistic << " dof " << r.dof;

        std::vector<dev::float4> ev = evalPairs(ctx, c.material, pairs);
        size_t pdfMismatch = 0, weightMismatch = 0;
        for (size_t p = 0; p < ev.size(); ++p) {
            uint32_t k = (uint32_t)pairs[2 * p + 1].w;
            float samplePdf = s[2 * k].w, evalPdf = ev[p].w;
            if (std::abs(samplePdf - evalPdf) > 1e-3f * evalPdf) ++pdfMismatch;
            glm::vec3 weight(s[2 * k + 1].x, s[2 * k + 1].y, s[2 * k + 1].z);
            glm::vec3 f(ev[p].x, ev[p].y, ev[p].z);
            glm::vec3 expectW = f * pairs[2 * p + 1].z / evalPdf;
            for (int ch = 0; ch < 3; ++ch)
                if (std::abs(weight[ch] - expectW[ch]) > 1e-3f * std::max(1e-3f, expectW[ch])) { ++weightMismatch; break; }
        }
        EXPECT_EQ(pdfMismatch, 0u) << "of " << ev.size();
        EXPECT_EQ(weightMismatch, 0u) << "of " << ev.size();
    }
}

// f(wo, wi) == f(wi, wo), f >= 0 and finite, pdf >= 0 and finite, for random direction pairs on
// the whole sphere, a third of them grazing (|cos| < 1e-3).
TEST(Bsdf, ReciprocalNonNegativeAndFinite) {
    ocl::Context& ctx = test::deviceContext();
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    auto dir = [&](bool grazing) {
        float z = grazing ? (2.0f * U(rng) - 1.0f) * 1e-3f : 2.0f * U(rng) - 1.0f;
        float phi = 6.2831853f * U(rng), r = std::sqrt(std::max(0.0f, 1.0f - z * z));
        return glm::vec3(r * std::cos(phi), r * std::sin(phi), z);
    };
    const int n = 30000;
    std::vector<dev::float4> forward, backward;
    for (int i = 0; i < n; ++i) {
        glm::vec3 a = dir(i % 3 == 0), b = dir(i % 3 == 1);
        forward.push_back(f4(a)); forward.push_back(f4(b));
        backward.push_back(f4(b)); backward.push_back(f4(a));
    }
    for (const dev::Material& m : {diffuse(0.7f), conductor(0.0f, 0.0f), conductor(0.02f, 0.02f), conductor(0.3f, 0.3f),
                                   conductor(0.05f, 0.6f), conductor(1.0f, 1.0f)}) {
        SCOPED_TRACE("type " + std::to_string(m.type) + " alpha " + std::to_string(m.alpha_x) + "x" + std::to_string(m.alpha_y));
        std::vector<dev::float4> fa = evalPairs(ctx, m, forward), fb = evalPairs(ctx, m, backward);
        size_t bad = 0, nonReciprocal = 0;
        for (int i = 0; i < n; ++i) {
            for (float v : {fa[i].x, fa[i].y, fa[i].z, fa[i].w})
                if (!(v >= 0.0f) || !std::isfinite(v)) ++bad;
            for (int ch = 0; ch < 3; ++ch) {
                float x = (&fa[i].x)[ch], y = (&fb[i].x)[ch];
                if (std::abs(x - y) > 1e-4f * std::max(x, y) + 1e-30f) ++nonReciprocal;
            }
        }
        EXPECT_EQ(bad, 0u);
        EXPECT_EQ(nonReciprocal, 0u);
    }
}

}  // namespace kettle
