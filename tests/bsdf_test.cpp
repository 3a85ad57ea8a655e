// BSDF samplers held against their pdfs (chi-square, Mitsuba/pbrt method, over the full sphere
// where the BSDF transmits), sample weights against f cos / pdf, every BSDF's (generalized)
// reciprocity and non-negativity, the smooth dielectric against Snell and Fresnel, and the
// white-furnace energy of the rough conductor and dielectric, on the device (PoCL).
#include "device_fixture.h"
#include "shared/types.h"
#include "statistics.h"

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

namespace kettle {
namespace {

// --- Materials and kernel drivers -------------------------------------------------------------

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

// A conductor whose Fresnel is 1 to float precision: eta = 1, k = 1e4 (normal-incidence
// reflectance 1 - 4e-8; it dips below 1 only within ~0.01 degrees of grazing).
dev::Material whiteConductor(float alpha) {
    dev::Material m = conductor(alpha, alpha);
    m.eta = {1, 1, 1, 0};
    m.k = {1e4f, 1e4f, 1e4f, 0};
    return m;
}

dev::Material dielectric(float eta, float ax, float ay) {
    dev::Material m{};
    m.eta = {eta, eta, eta, 0};
    m.alpha_x = ax;
    m.alpha_y = ay;
    m.type = MATERIAL_DIELECTRIC;
    m.reflectance_texture = -1;
    return m;
}

dev::Material interfaceMaterial() {
    dev::Material m{};
    m.type = MATERIAL_INTERFACE;
    m.reflectance_texture = -1;
    return m;
}

glm::vec3 woAt(float thetaDegrees) {
    float t = glm::radians(thetaDegrees);
    return {std::sin(t) * std::cos(0.7f), std::sin(t) * std::sin(0.7f), std::cos(t)};  // phi off the axes
}

dev::float4 f4(glm::vec3 v, float w = 0.0f) { return {v.x, v.y, v.z, w}; }
glm::vec3 v3(const dev::float4& v) { return {v.x, v.y, v.z}; }

// The frame the integrator uses on the other side: z (the normal) flipped, y = cross(n, x) too.
glm::vec3 flipSide(glm::vec3 v) { return {v.x, -v.y, -v.z}; }

// Relative IOR of a crossing from wo's side (1 for anything but a dielectric).
double orientedEta(const dev::Material& m, bool entering) {
    if (m.type != MATERIAL_DIELECTRIC) return 1.0;
    return entering ? m.eta.x : 1.0 / m.eta.x;
}

// dirs[2i] = (wo, entering), dirs[2i+1] = wi; returns (f, pdf) per pair.
std::vector<dev::float4> evalPairs(ocl::Context& ctx, const dev::Material& m, const std::vector<dev::float4>& dirs) {
    ocl::Buffer mb(ctx, sizeof(m), &m), db = ocl::Buffer::fromVector(ctx, dirs), out(ctx, dirs.size() / 2 * sizeof(dev::float4));
    uint32_t n = (uint32_t)(dirs.size() / 2);
    ctx.kernel("kernels/test_bsdf.cl", "test_bsdf_eval").arg(0, mb).arg(1, db).arg(2, out).arg(3, n).run(n);
    return out.readVector<dev::float4>(n);
}

// Three float4 per sample: (wi, pdf), (weight, ok), (eta, is_transmission, is_delta, bsdf_is_delta).
struct Samples {
    std::vector<dev::float4> raw;
    bool ok(size_t k) const { return raw[3 * k + 1].w != 0.0f; }
    glm::vec3 wi(size_t k) const { return v3(raw[3 * k]); }
    float pdf(size_t k) const { return raw[3 * k].w; }
    glm::vec3 weight(size_t k) const { return v3(raw[3 * k + 1]); }
    float eta(size_t k) const { return raw[3 * k + 2].x; }
    bool transmission(size_t k) const { return raw[3 * k + 2].y != 0.0f; }
    bool delta(size_t k) const { return raw[3 * k + 2].z != 0.0f; }
    bool materialDelta(size_t k) const { return raw[3 * k + 2].w != 0.0f; }
};

Samples sampleBsdf(ocl::Context& ctx, const dev::Material& m, glm::vec3 wo, bool entering, uint32_t seed, uint32_t n) {
    ocl::Buffer mb(ctx, sizeof(m), &m), out(ctx, 3 * (size_t)n * sizeof(dev::float4));
    ctx.kernel("kernels/test_bsdf.cl", "test_bsdf_sample")
        .arg(0, mb).arg(1, f4(wo)).arg(2, (uint32_t)entering).arg(3, seed).arg(4, out).arg(5, n)
        .run(n);
    return {out.readVector<dev::float4>(3 * (size_t)n)};
}

// Double reference: unpolarised Fresnel reflectance of a dielectric, eta = n_t / n_i.
double fresnelDielectricRef(double cosI, double eta, double* cosT = nullptr) {
    double sin2T = (1.0 - cosI * cosI) / (eta * eta);
    if (cosT) *cosT = 0.0;
    if (sin2T >= 1.0) return 1.0;
    double ct = std::sqrt(1.0 - sin2T);
    if (cosT) *cosT = ct;
    double rs = (cosI - eta * ct) / (cosI + eta * ct), rp = (eta * cosI - ct) / (eta * cosI + ct);
    return 0.5 * (rs * rs + rp * rp);
}

// --- Chi-square cases -------------------------------------------------------------------------

struct Case {
    std::string name;
    dev::Material material;
    float thetaDegrees;
    bool entering = true;
    bool transmits = false;  // bin the full sphere, not only the upper hemisphere
};

std::vector<Case> samplerCases() {
    std::vector<Case> cases;
    for (float theta : {10.0f, 60.0f, 85.0f}) {
        std::string t = "/theta" + std::to_string((int)theta);
        cases.push_back({"diffuse" + t, diffuse(0.8f), theta});
        cases.push_back({"ggx 0.1" + t, conductor(0.1f, 0.1f), theta});
        cases.push_back({"ggx 0.5" + t, conductor(0.5f, 0.5f), theta});
        cases.push_back({"ggx aniso 0.05x0.4" + t, conductor(0.05f, 0.4f), theta});
        cases.push_back({"ggx aniso 0.5x0.1" + t, conductor(0.5f, 0.1f), theta});
        // Dielectrics: entering glass and water, and leaving glass (relative eta 1/1.5).
        struct Side { const char* name; float eta; bool entering; };
        for (Side s : {Side{"eta 1.33", 1.33f, true}, Side{"eta 1.5", 1.5f, true}, Side{"eta 1/1.5", 1.5f, false}}) {
            std::string d = std::string("dielectric ") + s.name;
            cases.push_back({d + " 0.1" + t, dielectric(s.eta, 0.1f, 0.1f), theta, s.entering, true});
            cases.push_back({d + " 0.5" + t, dielectric(s.eta, 0.5f, 0.5f), theta, s.entering, true});
            cases.push_back({d + " aniso 0.05x0.4" + t, dielectric(s.eta, 0.05f, 0.4f), theta, s.entering, true});
        }
    }
    return cases;
}

}  // namespace

// 10^6 samples per case, binned in 64 x 128 (theta x phi) cells per hemisphere: the upper one for
// reflection-only BSDFs, both for dielectrics. Expected counts integrate the evaluated pdf over
// each cell (8 x 8 midpoint sub-samples, 32 x 32 in cells where the pdf drops to zero); alpha = 0.01 over all cases with the Sidak correction.
// Also: every sample's pdf and weight agree with bsdf_eval (relative 1e-3), reflection-only BSDFs
// never go below the surface, wi.z < 0 exactly for transmissions, which report the crossing's eta,
// and bsdf_is_delta agrees with every sample's is_delta.
TEST(Bsdf, SamplersPassChi2AndMatchEval) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t N = 1000000;
    const int thetaBinsHemi = 64, phiBins = 128, sub = 8;
    const double dTheta = M_PI / 2 / thetaBinsHemi, dPhi = 2 * M_PI / phiBins;
    std::vector<Case> cases = samplerCases();
    const double alpha = test::sidak(0.01, (int)cases.size());

    // The cell sub-sample directions are the same for every case (the upper hemisphere first).
    std::vector<dev::float4> grid;
    for (int i = 0; i < 2 * thetaBinsHemi; ++i)
        for (int j = 0; j < phiBins; ++j)
            for (int a = 0; a < sub; ++a)
                for (int b = 0; b < sub; ++b) {
                    double th = (i + (a + 0.5) / sub) * dTheta, ph = (j + (b + 0.5) / sub) * dPhi;
                    grid.push_back(f4(glm::vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th))));
                }
    ocl::Buffer gridBuffer = ocl::Buffer::fromVector(ctx, grid), gridOut(ctx, grid.size() * sizeof(dev::float4));

    for (const Case& c : cases) {
        SCOPED_TRACE(c.name);
        const int thetaBins = c.transmits ? 2 * thetaBinsHemi : thetaBinsHemi;
        const size_t cells = (size_t)thetaBins * phiBins;
        const float entering = c.entering ? 1.0f : 0.0f;
        const double eta = orientedEta(c.material, c.entering);
        glm::vec3 wo = woAt(c.thetaDegrees);
        Samples s = sampleBsdf(ctx, c.material, wo, c.entering, 17u, N);

        std::vector<double> observed(cells, 0.0);
        std::vector<dev::float4> pairs;
        size_t below = 0, badFlags = 0;
        for (uint32_t k = 0; k < N; ++k) {
            if (!s.ok(k)) continue;
            glm::vec3 wi = s.wi(k);
            bool down = wi.z < 0.0f;
            if (s.transmission(k) != down || s.delta(k) || s.materialDelta(k) ||
                std::abs(s.eta(k) - (down ? eta : 1.0)) > 1e-6 * eta)
                ++badFlags;
            if (down && !c.transmits) { ++below; continue; }
            double th = std::acos(std::max(-1.0f, std::min(1.0f, wi.z))), ph = std::atan2(wi.y, wi.x);
            if (ph < 0) ph += 2 * M_PI;
            int i = std::min(thetaBins - 1, (int)(th / dTheta)), j = std::min(phiBins - 1, (int)(ph / dPhi));
            observed[(size_t)i * phiBins + j] += 1.0;
            if (k % 50 == 0) {  // a subset for the eval consistency check
                pairs.push_back(f4(wo, entering));
                pairs.push_back(f4(wi, (float)k));
            }
        }
        EXPECT_EQ(below, 0u);
        EXPECT_EQ(badFlags, 0u);

        const uint32_t gridCount = (uint32_t)(cells * sub * sub);
        ocl::Buffer mb(ctx, sizeof(c.material), &c.material);
        ctx.kernel("kernels/test_bsdf.cl", "test_bsdf_eval_wo")
            .arg(0, mb).arg(1, f4(wo)).arg(2, (uint32_t)c.entering).arg(3, gridBuffer).arg(4, gridOut).arg(5, gridCount)
            .run(gridCount);
        std::vector<dev::float4> pdfs = gridOut.readVector<dev::float4>(gridCount);
        std::vector<double> expected(cells, 0.0);
        std::vector<size_t> edgeCells;  // cells where the pdf drops to zero somewhere inside
        for (int i = 0; i < thetaBins; ++i)
            for (int j = 0; j < phiBins; ++j) {
                size_t cell = (size_t)i * phiBins + j;
                bool zero = false, nonzero = false;
                for (int a = 0; a < sub; ++a) {
                    double cellWeight = std::sin((i + (a + 0.5) / sub) * dTheta) * dTheta * dPhi / (sub * sub) * N;
                    for (int b = 0; b < sub; ++b) {
                        float pdf = pdfs[(cell * sub + a) * sub + b].w;
                        (pdf > 0.0f ? nonzero : zero) = true;
                        expected[cell] += pdf * cellWeight;
                    }
                }
                if (zero && nonzero) edgeCells.push_back(cell);
            }
        // The pdf jumps to zero inside some cells (a transmission lobe ends where the generalized
        // half vector reaches the horizon, wi.z = -wo.z / eta): the 8 x 8 midpoint rule misses up
        // to 1/16 of such a cell, so integrate those again on a 32 x 32 grid.
        const int fine = 32;
        std::vector<dev::float4> finePairs;
        finePairs.reserve(2 * edgeCells.size() * fine * fine);
        for (size_t cell : edgeCells) {
            int i = (int)(cell / phiBins), j = (int)(cell % phiBins);
            for (int a = 0; a < fine; ++a)
                for (int b = 0; b < fine; ++b) {
                    double th = (i + (a + 0.5) / fine) * dTheta, ph = (j + (b + 0.5) / fine) * dPhi;
                    finePairs.push_back(f4(wo, entering));
                    finePairs.push_back(f4(glm::vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th))));
                }
        }
        if (!edgeCells.empty()) {
            std::vector<dev::float4> finePdfs = evalPairs(ctx, c.material, finePairs);
            for (size_t e = 0; e < edgeCells.size(); ++e) {
                size_t cell = edgeCells[e];
                int i = (int)(cell / phiBins);
                expected[cell] = 0.0;
                for (int a = 0; a < fine; ++a) {
                    double cellWeight = std::sin((i + (a + 0.5) / fine) * dTheta) * dTheta * dPhi / (fine * fine) * N;
                    for (int b = 0; b < fine; ++b) expected[cell] += finePdfs[(e * fine + a) * fine + b].w * cellWeight;
                }
            }
        }
        test::Chi2Result r = test::chi2Test(observed, expected);
        EXPECT_GT(r.pValue, alpha) << "chi2 " << r.statistic << " dof " << r.dof;

        std::vector<dev::float4> ev = evalPairs(ctx, c.material, pairs);
        size_t pdfMismatch = 0, weightMismatch = 0;
        for (size_t p = 0; p < ev.size(); ++p) {
            uint32_t k = (uint32_t)pairs[2 * p + 1].w;
            float samplePdf = s.pdf(k), evalPdf = ev[p].w;
            if (!(std::abs(samplePdf - evalPdf) <= 1e-3f * evalPdf)) ++pdfMismatch;
            glm::vec3 weight = s.weight(k), f = v3(ev[p]);
            glm::vec3 expectW = f * std::abs(pairs[2 * p + 1].z) / evalPdf;
            for (int ch = 0; ch < 3; ++ch)
                if (!(std::abs(weight[ch] - expectW[ch]) <= 1e-3f * std::max(1e-3f, expectW[ch]))) { ++weightMismatch; break; }
        }
        EXPECT_EQ(pdfMismatch, 0u) << "of " << ev.size();
        EXPECT_EQ(weightMismatch, 0u) << "of " << ev.size();
    }
}

// For pairs with wo.z > 0 (what the integrator passes; a third grazing, |cos| < 1e-3) and wi on
// the whole sphere (a third grazing), from both sides (entering true and false):
//   reflection (wi.z > 0):   f(wo, wi) == f(wi, wo);
//   transmission (wi.z < 0): f(wo, wi) / n(wo side)^2 == f(wi, wo) / n(wi side)^2 (radiance),
//     i.e. f(wi, wo) == eta^2 f(wo, wi) with eta = n(wi side) / n(wo side); the reverse query is
//     made as the integrator would, in the flipped frame (z and y negated) with entering negated.
// f >= 0 and finite, pdf >= 0 and finite everywhere; f = pdf = 0 for wo.z <= 0 (outside the
// contract) and for delta BSDFs.
TEST(Bsdf, ReciprocalNonNegativeAndFinite) {
    ocl::Context& ctx = test::deviceContext();
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    auto dir = [&](bool grazing, bool upper) {
        float z = grazing ? (2.0f * U(rng) - 1.0f) * 1e-3f : 2.0f * U(rng) - 1.0f;
        if (upper) z = std::abs(z);
        if (upper && z == 0.0f) z = 1e-7f;
        float phi = 6.2831853f * U(rng), r = std::sqrt(std::max(0.0f, 1.0f - z * z));
        return glm::vec3(r * std::cos(phi), r * std::sin(phi), z);
    };
    const int n = 30000;
    std::vector<glm::vec3> wos, wis, below;
    for (int i = 0; i < n; ++i) {
        wos.push_back(dir(i % 3 == 0, true));
        wis.push_back(dir(i % 3 == 1, false));
        below.push_back(dir(i % 3 == 2, false));
    }
    struct Named { std::string name; dev::Material m; bool delta; };
    std::vector<Named> materials = {
        {"diffuse", diffuse(0.7f), false},
        {"conductor smooth", conductor(0.0f, 0.0f), true},
        {"conductor 0.02", conductor(0.02f, 0.02f), false},
        {"conductor 0.3", conductor(0.3f, 0.3f), false},
        {"conductor 0.05x0.6", conductor(0.05f, 0.6f), false},
        {"conductor 1", conductor(1.0f, 1.0f), false},
        {"dielectric 1.5 smooth", dielectric(1.5f, 0.0f, 0.0f), true},
        {"dielectric 1.0 rough (pass-through)", dielectric(1.0f, 0.3f, 0.3f), true},
        {"dielectric 1.5 0.002", dielectric(1.5f, 0.002f, 0.002f), false},
        {"dielectric 1.5 0.02", dielectric(1.5f, 0.02f, 0.02f), false},
        {"dielectric 1.5 0.3", dielectric(1.5f, 0.3f, 0.3f), false},
        {"dielectric 1.33 0.05x0.6", dielectric(1.33f, 0.05f, 0.6f), false},
        {"dielectric 1.5 1", dielectric(1.5f, 1.0f, 1.0f), false},
        {"dielectric 1.01 0.3", dielectric(1.01f, 0.3f, 0.3f), false},
        {"interface", interfaceMaterial(), true},
    };
    for (const Named& nm : materials)
        for (bool entering : {true, false}) {
            SCOPED_TRACE(nm.name + (entering ? " entering" : " leaving"));
            const dev::Material& m = nm.m;
            double eta = orientedEta(m, entering);
            std::vector<dev::float4> forward, backward, outside;
            for (int i = 0; i < n; ++i) {
                glm::vec3 wo = wos[i], wi = wis[i];
                forward.push_back(f4(wo, entering)); forward.push_back(f4(wi));
                if (wi.z > 0.0f) {
                    backward.push_back(f4(wi, entering)); backward.push_back(f4(wo));
                } else {
                    backward.push_back(f4(flipSide(wi), !entering)); backward.push_back(f4(flipSide(wo)));
                }
                outside.push_back(f4(glm::vec3(below[i].x, below[i].y, -std::abs(below[i].z)), entering));
                outside.push_back(f4(wi));
            }
            std::vector<dev::float4> fa = evalPairs(ctx, m, forward), fb = evalPairs(ctx, m, backward),
                                     fo = evalPairs(ctx, m, outside);
            size_t bad = 0, nonReciprocal = 0, nonzeroOutside = 0, nonzeroDelta = 0, transmitted = 0;
            double worst = 0.0;
            for (int i = 0; i < n; ++i) {
                for (const dev::float4& v : {fa[i], fb[i]})
                    for (float x : {v.x, v.y, v.z, v.w})
                        if (!(x >= 0.0f) || !std::isfinite(x)) ++bad;
                for (float x : {fo[i].x, fo[i].y, fo[i].z, fo[i].w})
                    if (x != 0.0f) ++nonzeroOutside;
                if (nm.delta)
                    for (float x : {fa[i].x, fa[i].y, fa[i].z, fa[i].w})
                        if (x != 0.0f) ++nonzeroDelta;
                bool down = wis[i].z <= 0.0f;
                double scale = down ? eta * eta : 1.0, tolRel = 1e-4;
                if (down && fa[i].x > 0.0f) ++transmitted;
                if (down && m.type == MATERIAL_DIELECTRIC) {
                    // The microfacet cosines carry ~1e-7 absolute rounding, which 1 / cos amplifies
                    // where the refraction grazes the microfacet (on the less dense side).
                    glm::dvec3 o(wos[i]), w(wis[i]), h = o + eta * w;
                    double c = std::min(std::abs(glm::dot(o, h)), std::abs(glm::dot(w, h))) / glm::length(h);
                    tolRel += 1e-7 / c;
                } else if (m.type == MATERIAL_DIELECTRIC) {
                    // Reflection: F has an infinite slope at the critical angle and a steep one
                    // near grazing; allow what a ~2e-7 error in the microfacet cosine changes it
                    // by (more where wo + wi nearly cancels, as in grazing back-scattering).
                    glm::dvec3 o(wos[i]), h = o + glm::dvec3(wis[i]);
                    double len = glm::length(h), d = 2e-7 * std::max(1.0, 1.0 / len);
                    double c = glm::dot(o, h) / len, F = fresnelDielectricRef(c, eta);
                    if (F > 0.0)
                        tolRel += std::max(std::abs(fresnelDielectricRef(std::min(1.0, c + d), eta) - F),
                                           std::abs(fresnelDielectricRef(std::max(0.0, c - d), eta) - F)) / F;
                }
                for (int ch = 0; ch < 3; ++ch) {
                    double x = (&fa[i].x)[ch] * scale, y = (&fb[i].x)[ch];
                    double err = std::abs(x - y);
                    if (err > tolRel * std::max(x, y) + 1e-30) ++nonReciprocal;
                    if (std::max(x, y) > 0.0) worst = std::max(worst, err / std::max(x, y));
                }
            }
            EXPECT_EQ(bad, 0u);
            EXPECT_EQ(nonReciprocal, 0u) << "worst relative error " << worst;
            EXPECT_EQ(nonzeroOutside, 0u);
            EXPECT_EQ(nonzeroDelta, 0u);
            if (m.type == MATERIAL_DIELECTRIC && !nm.delta) EXPECT_GT(transmitted, 0u);
        }
}

// Sampling at grazing wo (down to cos 1e-7) and at normal incidence: every accepted sample has a
// unit wi on the side its flags say, a finite positive pdf, a finite non-negative weight, and
// eta = the crossing's relative IOR for transmissions (1 otherwise).
TEST(Bsdf, SamplesFiniteAtGrazing) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t N = 20000;
    std::vector<dev::Material> materials = {
        diffuse(0.7f), conductor(0.0f, 0.0f), conductor(0.02f, 0.02f), conductor(1.0f, 1.0f), conductor(0.05f, 0.6f),
        dielectric(1.5f, 0.0f, 0.0f), dielectric(1.5f, 0.002f, 0.002f), dielectric(1.5f, 0.3f, 0.3f),
        dielectric(1.33f, 1.0f, 1.0f), dielectric(1.5f, 0.05f, 0.6f), dielectric(1.01f, 0.3f, 0.3f), interfaceMaterial()};
    for (const dev::Material& m : materials)
        for (bool entering : {true, false})
            for (float cosTheta : {1.0f, 1e-2f, 1e-3f, 1e-5f, 1e-7f}) {
                SCOPED_TRACE("type " + std::to_string(m.type) + " eta " + std::to_string(m.eta.x) + " alpha " +
                             std::to_string(m.alpha_x) + "x" + std::to_string(m.alpha_y) +
                             (entering ? " entering" : " leaving") + " cos " + std::to_string(cosTheta));
                float s = std::sqrt(1.0f - cosTheta * cosTheta);
                glm::vec3 wo(s * std::cos(0.7f), s * std::sin(0.7f), cosTheta);
                double eta = orientedEta(m, entering);
                Samples smp = sampleBsdf(ctx, m, wo, entering, 41u, N);
                size_t bad = 0, accepted = 0;
                for (uint32_t k = 0; k < N; ++k) {
                    if (!smp.ok(k)) continue;
                    ++accepted;
                    glm::vec3 wi = smp.wi(k), w = smp.weight(k);
                    bool finite = std::isfinite(wi.x) && std::isfinite(wi.y) && std::isfinite(wi.z) &&
                                  std::isfinite(smp.pdf(k)) && std::isfinite(w.x) && std::isfinite(w.y) && std::isfinite(w.z);
                    bool side = smp.transmission(k) ? wi.z < 0.0f : wi.z > 0.0f;
                    if (m.type == MATERIAL_INTERFACE) side = smp.transmission(k);  // wi = -wo
                    if (!finite || !side || !(smp.pdf(k) > 0.0f) || !(w.x >= 0.0f && w.y >= 0.0f && w.z >= 0.0f) ||
                        std::abs(glm::length(wi) - 1.0f) > 1e-5f ||
                        std::abs(smp.eta(k) - (smp.transmission(k) && m.type == MATERIAL_DIELECTRIC ? eta : 1.0)) > 1e-6 * eta)
                        ++bad;
                }
                EXPECT_EQ(bad, 0u);
                EXPECT_GT(accepted, N / 20);  // not vacuous (the fewest: eta 1.01 leaving at grazing, 11%)
            }
}

// Smooth dielectric (alpha below GGX_SMOOTH_ALPHA): every sample is a delta reflection (mirror
// direction, pdf = F, weight 1) or refraction (Snell's direction to 1e-5, pdf = 1 - F, weight
// 1 / eta^2, eta reported), F from a double reference to 2e-5; the fraction reflected matches F
// (binomial z-test, 4 sigma), and past the critical angle when leaving every sample reflects
// (TIR). The interface material and an eta = 1 dielectric pass straight through.
TEST(Bsdf, SmoothDielectricObeysSnellAndFresnel) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t N = 200000;
    struct SmoothCase { float eta; bool entering; float theta; };
    std::vector<SmoothCase> cases;
    for (float t : {0.0f, 30.0f, 60.0f, 80.0f, 89.5f}) cases.push_back({1.5f, true, t});
    for (float t : {0.0f, 30.0f, 41.0f, 41.9f, 60.0f, 85.0f}) cases.push_back({1.5f, false, t});  // critical 41.81
    for (float t : {20.0f, 70.0f}) cases.push_back({1.33f, true, t});
    for (float t : {20.0f, 70.0f}) cases.push_back({1.33f, false, t});  // critical 48.75
    for (const SmoothCase& c : cases) {
        SCOPED_TRACE("eta " + std::to_string(c.eta) + (c.entering ? " entering" : " leaving") + " theta " +
                     std::to_string(c.theta));
        dev::Material m = dielectric(c.eta, 0.0f, 0.0f);
        double eta = c.entering ? c.eta : 1.0 / c.eta;
        glm::vec3 wo = woAt(c.theta);
        double cosT;
        double F = fresnelDielectricRef(wo.z, eta, &cosT);
        glm::dvec3 refl(-wo.x, -wo.y, wo.z), refr(-wo.x / eta, -wo.y / eta, -cosT);
        Samples s = sampleBsdf(ctx, m, wo, c.entering, 23u, N);
        size_t reflected = 0, badReflect = 0, badRefract = 0, badSnell = 0, badFlags = 0;
        double sinI = std::hypot(wo.x, wo.y);
        for (uint32_t k = 0; k < N; ++k) {
            if (!s.ok(k) || !s.delta(k) || !s.materialDelta(k)) { ++badFlags; continue; }
            glm::dvec3 wi(s.wi(k));
            if (!s.transmission(k)) {
                ++reflected;
                if (glm::length(wi - refl) > 1e-6 || std::abs(s.pdf(k) - F) > 2e-5 ||
                    std::abs(s.weight(k).x - 1.0) > 1e-6 || s.eta(k) != 1.0f)
                    ++badReflect;
            } else {
                if (glm::length(wi - refr) > 1e-5 || std::abs(s.pdf(k) - (1.0 - F)) > 2e-5 ||
                    std::abs(s.weight(k).x * eta * eta - 1.0) > 1e-5 || std::abs(s.eta(k) - eta) > 1e-6 * eta ||
                    !(wi.z < 0.0))
                    ++badRefract;
                // Snell in its own terms: sin_i = eta sin_t, and wi in the plane of incidence.
                double sinT = std::hypot(wi.x, wi.y), crossZ = wi.x * wo.y - wi.y * wo.x;
                if (std::abs(sinI - eta * sinT) > 1e-5 || std::abs(crossZ) > 1e-6 || wi.x * wo.x + wi.y * wo.y > 0.0)
                    ++badSnell;
            }
        }
        EXPECT_EQ(badFlags, 0u);
        EXPECT_EQ(badReflect, 0u);
        EXPECT_EQ(badRefract, 0u);
        EXPECT_EQ(badSnell, 0u);
        if (F >= 1.0) {
            EXPECT_EQ(reflected, N) << "total internal reflection";
        } else {
            double z = ((double)reflected - N * F) / std::sqrt(N * F * (1.0 - F));
            EXPECT_LT(std::abs(z), 4.0) << "F " << F << " observed " << (double)reflected / N;
        }
        bool tir = !c.entering && wo.z < std::sqrt(1.0 - 1.0 / (c.eta * c.eta));
        EXPECT_EQ(F >= 1.0, tir);
    }

    // Pass-through: the interface, and a dielectric of relative IOR 1 however rough.
    for (const dev::Material& m : {interfaceMaterial(), dielectric(1.0f, 0.4f, 0.4f)})
        for (bool entering : {true, false}) {
            SCOPED_TRACE("type " + std::to_string(m.type) + (entering ? " entering" : " leaving"));
            glm::vec3 wo = woAt(35.0f);
            Samples s = sampleBsdf(ctx, m, wo, entering, 29u, 1000);
            size_t bad = 0;
            for (uint32_t k = 0; k < 1000; ++k)
                if (!s.ok(k) || glm::length(s.wi(k) + wo) > 1e-6f || s.pdf(k) != 1.0f || s.weight(k) != glm::vec3(1.0f) ||
                    !s.transmission(k) || s.eta(k) != 1.0f || !s.delta(k) || !s.materialDelta(k))
                    ++bad;
            EXPECT_EQ(bad, 0u);
        }
}

// White furnace: the directional albedo, energy E(wo) = int f |cos wi| dwi with the transmitted
// part counted as energy (radiance weight times eta^2), estimated as the mean of 10^6 sample
// weights, for the rough GGX conductor with Fresnel 1 and the rough dielectric (eta 1.5, entering;
// reflection + transmission). Single-scattering microfacet models lose the energy of light
// scattered more than once between microfacets, so E <= 1 (each sample's energy is G / G1(wo)
// <= 1), E = 1 for the smooth limit (alpha 0), and the loss grows with roughness. Prints the table
// and records each figure as a test property.
TEST(Bsdf, WhiteFurnaceEnergy) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t perItem = 250, items = 4000;
    const double N = (double)perItem * items;
    const std::vector<float> alphas = {0.0f, 0.01f, 0.1f, 0.3f, 0.5f, 0.7f, 1.0f};
    const std::vector<float> thetas = {0.0f, 45.0f, 80.0f};
    struct Mat { std::string name; dev::Material (*make)(float); bool entering; };
    std::vector<Mat> mats = {
        {"conductor F=1", [](float a) { return whiteConductor(a); }, true},
        {"dielectric 1.5 entering", [](float a) { return dielectric(1.5f, a, a); }, true},
    };
    std::printf("\nWhite furnace, 1e6 samples each: energy albedo E +- standard error "
                "[reflected R + transmitted T (energy); radiance mean weight; failed samples]\n");
    for (const Mat& mat : mats) {
        std::printf("%s\n  %-6s", mat.name.c_str(), "alpha");
        for (float t : thetas) std::printf("   theta %-2d                                        ", (int)t);
        std::printf("\n");
        std::vector<std::vector<double>> E(alphas.size(), std::vector<double>(thetas.size())), SE = E;
        for (size_t ai = 0; ai < alphas.size(); ++ai) {
            dev::Material m = mat.make(alphas[ai]);
            std::printf("  %-6.2f", alphas[ai]);
            for (size_t ti = 0; ti < thetas.size(); ++ti) {
                glm::vec3 wo = woAt(thetas[ti]);
                ocl::Buffer mb(ctx, sizeof(m), &m), out(ctx, 2 * (size_t)items * sizeof(dev::float4));
                ctx.kernel("kernels/test_bsdf.cl", "test_bsdf_albedo")
                    .arg(0, mb).arg(1, f4(wo)).arg(2, (uint32_t)mat.entering).arg(3, 31u).arg(4, perItem).arg(5, out)
                    .arg(6, items)
                    .run(items);
                std::vector<dev::float4> o = out.readVector<dev::float4>(2 * (size_t)items);
                double sr = 0, st = 0, ste = 0, se2 = 0, failed = 0;
                for (uint32_t i = 0; i < items; ++i) {
                    sr += o[2 * i].x; st += o[2 * i].y; ste += o[2 * i].z; se2 += o[2 * i].w;
                    failed += o[2 * i + 1].y;
                }
                double e = (sr + ste) / N, var = std::max(0.0, se2 / N - e * e), se = std::sqrt(var / N);
                E[ai][ti] = e;
                SE[ai][ti] = se;
                std::printf("   %.5f +- %.5f [%.4f + %.4f; %.4f; %5.0f]", e, se, sr / N, ste / N, (sr + st) / N, failed);
                char key[96], value[96];
                std::snprintf(key, sizeof key, "furnace %s alpha %.2f theta %d", mat.name.c_str(), alphas[ai], (int)thetas[ti]);
                std::snprintf(value, sizeof value, "%.5f +- %.5f (R %.4f, T %.4f)", e, se, sr / N, ste / N);
                ::testing::Test::RecordProperty(key, value);

                SCOPED_TRACE(std::string(key));
                EXPECT_LE(e, 1.0 + 4.0 * se + 1e-6);
                if (alphas[ai] == 0.0f) EXPECT_NEAR(e, 1.0, 4.0 * se + 1e-5) << "smooth";
                if (alphas[ai] <= 0.01f) EXPECT_GT(e, 0.99) << "near-smooth";
                if (ai > 0) EXPECT_LE(e, E[ai - 1][ti] + 4.0 * std::hypot(se, SE[ai - 1][ti])) << "loss shrinks with roughness";
            }
            std::printf("\n");
        }
        // Grazing, rough: a real loss, not noise (single scattering misses the multiple bounces).
        EXPECT_LT(E.back().back(), 0.95) << mat.name;
    }
    std::fflush(stdout);
}

}  // namespace kettle
