// The media samplers on the device (kernels/test_media.cl, PoCL), held against their pdfs and
// exact answers computed on the host in double, from the formulas of shared/design/volumes.md and
// shared/types.h (never from the kernels):
//   - equi-angular t: chi-square against pdf(t) = D / (theta_d (D^2 + (t - delta)^2)) integrated
//     over bins (the bin integral is atan2(D (t1 - t0), D^2 + x0 x1) / theta_d, the identity of an
//     atan difference, exact in double where the difference itself cancels), the robust-float
//     cases (far light, short segment), the returned pdf against equiangular_pdf and the double
//     formula, the kernel's pdf integrating to 1 by host quadrature, and the no-sample cases;
//   - Henyey-Greenstein: chi-square over (cos theta, phi) bins, pdf = phase_eval, mean cosine = g;
//   - delta tracking: collision distances against sigma_t e^{-sigma_t t} (homogeneous) and against
//     the exact trilinear optical depth (grid), pass-through weights of a chromatic medium,
//     medium_distance_pdf against the exact collision density;
//   - ratio tracking: mean transmittance on a chromatic grid against exp(-tau), majorant x1, x2, x4.
// Chi-square tests: Mitsuba/pbrt method (tests/statistics.h), all of this file together at
// alpha = 0.01 with the Sidak correction. Mean checks: |mean - exact| < 4 standard errors. Seeds are
// fixed, so every run draws the same numbers.
#include "device_fixture.h"
#include "scene/spectrum.h"
#include "shared/types.h"
#include "statistics.h"

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

namespace kettle {
namespace {

// Chi-square tests in this file: 8 equi-angular geometries, 5 HG asymmetries, 1 aimed direction
// sampler, 5 delta-tracking (grey x2, chromatic x2, grid).
constexpr int kChi2Tests = 8 + 5 + 1 + 5;
const double kAlpha = test::sidak(0.01, kChi2Tests);

const char* kProgram = "kernels/test_media.cl";

dev::float4 f4(glm::vec3 v, float w = 0.0f) { return {v.x, v.y, v.z, w}; }
glm::dvec3 d3(const dev::float4& v) { return {v.x, v.y, v.z}; }

struct MeanSe {
    double mean = 0, se = 0;
};
MeanSe meanSe(const std::vector<double>& x) {
    MeanSe r;
    for (double v : x) r.mean += v;
    r.mean /= double(x.size());
    double var = 0;
    for (double v : x) var += (v - r.mean) * (v - r.mean);
    r.se = std::sqrt(var / double(x.size() - 1) / double(x.size()));
    return r;
}

// --- Equi-angular ---------------------------------------------------------------------------------

struct EqCase {
    std::string name;
    glm::vec3 o, d, c;
    float a, b;
    bool chi2 = true;  // false: [a, b] spans too few floats for bins (containment, pdf checks only)
};

// The double reference of a case, from the float inputs the kernel gets.
struct EqRef {
    double delta, D, a, b, thetaD;
    // Probability of [t0, t1] (t1 may be infinite): the integral of pdf over it.
    double prob(double t0, double t1) const {
        double x0 = t0 - delta;
        if (std::isinf(t1)) return std::atan2(D, x0) / thetaD;
        double x1 = t1 - delta;
        return std::atan2(D * (t1 - t0), D * D + x0 * x1) / thetaD;
    }
    double pdf(double t) const {
        double x = t - delta;
        return D / (thetaD * (D * D + x * x));
    }
};

EqRef eqRef(const EqCase& c) {
    glm::dvec3 o(c.o), d(c.d), oc = glm::dvec3(c.c) - o;
    EqRef r;
    r.delta = glm::dot(oc, d);
    r.D = glm::length(oc - r.delta * d);
    r.a = c.a;
    r.b = c.b;
    r.thetaD = 1.0;  // prob() divides by it: with 1, prob(a, b) is the segment's angle
    r.thetaD = r.prob(r.a, r.b);
    return r;
}

struct EqSamples {
    std::vector<dev::float4> raw;  // 2 per sample: (t, pdf, pdf_eval, ok), (delta, D, theta_d, 0)
    float t(size_t k) const { return raw[2 * k].x; }
    float pdf(size_t k) const { return raw[2 * k].y; }
    float pdfEval(size_t k) const { return raw[2 * k].z; }
    bool ok(size_t k) const { return raw[2 * k].w != 0.0f; }
    const dev::float4& setup(size_t k) const { return raw[2 * k + 1]; }
};

EqSamples sampleEquiangular(ocl::Context& ctx, const EqCase& c, uint32_t seed, uint32_t n) {
    ocl::Buffer out(ctx, 2 * (size_t)n * sizeof(dev::float4));
    ctx.kernel(kProgram, "test_equiangular_sample")
        .arg(0, f4(c.o)).arg(1, f4(c.d)).arg(2, c.a).arg(3, c.b).arg(4, f4(c.c)).arg(5, seed).arg(6, out).arg(7, n)
        .run(n);
    return {out.readVector<dev::float4>(2 * (size_t)n)};
}

std::vector<float> equiangularPdf(ocl::Context& ctx, const EqCase& c, const std::vector<float>& ts) {
    uint32_t n = (uint32_t)ts.size();
    ocl::Buffer tb = ocl::Buffer::fromVector(ctx, ts), out(ctx, n * sizeof(float));
    ctx.kernel(kProgram, "test_equiangular_pdf")
        .arg(0, f4(c.o)).arg(1, f4(c.d)).arg(2, c.a).arg(3, c.b).arg(4, f4(c.c)).arg(5, tb).arg(6, out).arg(7, n).run(n);
    return out.readVector<float>(n);
}

std::vector<EqCase> equiangularCases() {
    const glm::vec3 x(1, 0, 0);
    const glm::vec3 oblique = glm::normalize(glm::vec3(0.8f, 0.5f, -0.3f));
    std::vector<EqCase> cs;
    cs.push_back({"foot inside, oblique ray", {0.3f, -0.2f, 0.1f}, oblique, {2.0f, 1.1f, -0.7f}, 0.0f, 5.0f});
    cs.push_back({"foot before a", {0, 0, 0}, x, {-1.0f, 0.5f, 0.0f}, 0.5f, 4.0f});
    cs.push_back({"foot after b", {0, 0, 0}, x, {6.0f, 0.3f, 0.2f}, 1.0f, 3.0f});
    cs.push_back({"light near the ray (D 0.01), foot inside", {0, 0, 0}, x, {1.5f, 0.01f, 0.0f}, 0.0f, 3.0f});
    cs.push_back({"D 1e-6, light outside [a, b]", {0, 0, 0}, x, {-0.5f, 1e-6f, 0.0f}, 0.0f, 2.0f});
    cs.push_back({"infinite b", {0, 0, 0}, x, {1.0f, 0.7f, 0.0f}, 0.0f, INFINITY});
    cs.push_back({"far light (delta 1e4), b - a = 1e-3", {0, 0, 0}, x, {1e4f, 1.0f, 0.0f}, 0.0f, 1e-3f});
    cs.push_back({"far light (delta 1e4), b - a = 1e-7", {0, 0, 0}, x, {1e4f, 1.0f, 0.0f}, 0.0f, 1e-7f});
    // [a, b] away from 0: the segment holds ~8000 floats, then a single ulp (2^-22 at a = 2).
    cs.push_back({"far light, a = 1, b - a = 1e-3", {0, 0, 0}, x, {1e4f, 1.0f, 0.0f}, 1.0f, 1.001f, false});
    cs.push_back({"far light, a = 2, b = 2 + 1 ulp", {0, 0, 0}, x, {1e4f, 1.0f, 0.0f}, 2.0f, std::nextafter(2.0f, 3.0f), false});
    // A light on an oblique ray's line: D rounds to ~1e-7 instead of 0 (no sample, or a good one).
    cs.push_back({"light on an oblique ray (D rounds)", {0, 0, 0}, oblique, oblique * 1.3f, 0.0f, 2.0f, false});
    return cs;
}

// Per geometry: chi-square over 50 bins uniform in t (40 on [a, a + 30] and the tail for an
// infinite b); every sample inside [a, b] with a finite positive pdf equal to equiangular_pdf(t)
// (relative 1e-6) and to the double formula (relative 1e-3); theta_d of the setup against the double
// one (relative 1e-4); the kernel's pdf integrates to 1 over [a, b] within 1e-3 (midpoint rule in t
// on 2^16 points for finite b; for b = inf, in the angle theta, t = delta + D tan theta).
TEST(MediaSampling, EquiangularMatchesItsPdf) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t N = 200000;
    uint32_t seed = 11;
    std::vector<EqCase> cases = equiangularCases();
    int chi2Run = 0;
    for (const EqCase& c : cases) {
        SCOPED_TRACE(c.name);
        const EqRef ref = eqRef(c);
        ASSERT_GT(ref.thetaD, 0.0);
        EqSamples s = sampleEquiangular(ctx, c, seed++, N);
        size_t notOk = 0, outside = 0, badPdf = 0, pdfNeEval = 0, pdfNeRef = 0;
        double worstRef = 0;
        for (uint32_t k = 0; k < N; ++k) {
            if (!s.ok(k)) { ++notOk; continue; }
            float t = s.t(k), p = s.pdf(k);
            if (!(t >= c.a && t <= c.b)) ++outside;
            if (!(std::isfinite(p) && p > 0.0f)) ++badPdf;
            if (!(std::abs(p - s.pdfEval(k)) <= 1e-6f * s.pdfEval(k))) ++pdfNeEval;
            double rel = std::abs(p / ref.pdf(t) - 1.0);
            worstRef = std::max(worstRef, rel);
            if (!(rel <= 1e-3)) ++pdfNeRef;
        }
        const bool onLine = c.name.rfind("light on", 0) == 0;
        if (onLine) {
            // Either no sample at all (D == 0 exactly) or only good ones (checked above).
            EXPECT_TRUE(notOk == 0 || notOk == N) << notOk;
            if (notOk == N) continue;
        } else {
            EXPECT_EQ(notOk, 0u);
        }
        EXPECT_EQ(outside, 0u);
        EXPECT_EQ(badPdf, 0u);
        EXPECT_EQ(pdfNeEval, 0u);
        if (!onLine) EXPECT_EQ(pdfNeRef, 0u) << "worst relative pdf error " << worstRef;
        const float thetaD = s.setup(0).z;
        if (!onLine) EXPECT_NEAR(thetaD / ref.thetaD, 1.0, 1e-4) << "kernel theta_d " << thetaD << ", double " << ref.thetaD;

        // The kernel's own pdf integrates to 1.
        const int Q = 1 << 16;
        std::vector<float> ts(Q);
        std::vector<double> jac(Q);
        if (std::isinf(c.b)) {
            double thA = std::atan((c.a - ref.delta) / ref.D), dTh = ref.thetaD / Q;
            for (int q = 0; q < Q; ++q) {
                double th = thA + (q + 0.5) * dTh;
                ts[q] = (float)(ref.delta + ref.D * std::tan(th));
                jac[q] = ref.D / (std::cos(th) * std::cos(th)) * dTh;
            }
        } else {
            double h = (double(c.b) - double(c.a)) / Q;
            for (int q = 0; q < Q; ++q) {
                ts[q] = (float)(c.a + (q + 0.5) * h);
                jac[q] = h;
            }
        }
        std::vector<float> pdfs = equiangularPdf(ctx, c, ts);
        double integral = 0;
        for (int q = 0; q < Q; ++q) integral += pdfs[q] * jac[q];
        if (!onLine) EXPECT_NEAR(integral, 1.0, 1e-3) << "host quadrature of the kernel's pdf";

        if (!c.chi2) continue;
        ++chi2Run;
        const bool inf = std::isinf(c.b);
        const int bins = inf ? 40 : 50;
        const double hi = inf ? c.a + 30.0 : c.b, w = (hi - c.a) / bins;
        std::vector<double> observed(bins + (inf ? 1 : 0), 0.0), expected(observed.size(), 0.0);
        for (uint32_t k = 0; k < N; ++k) {
            double t = s.t(k);
            int bin = t >= hi ? (inf ? bins : bins - 1) : std::min(bins - 1, (int)((t - c.a) / w));
            observed[bin] += 1.0;
        }
        for (int i = 0; i < bins; ++i) expected[i] = N * ref.prob(c.a + i * w, i == bins - 1 ? hi : c.a + (i + 1) * w);
        if (inf) expected[bins] = N * ref.prob(hi, INFINITY);
        test::Chi2Result r = test::chi2Test(observed, expected);
        EXPECT_GT(r.pValue, kAlpha) << "chi2 " << r.statistic << " dof " << r.dof;
    }
    EXPECT_EQ(chi2Run, 8);
}

// a = b (with the light off the ray), a > b, D = 0 (a light on the ray's line: in the segment,
// before it, beyond it, with an infinite b): equiangular_setup returns false, and the setup's
// delta, D, theta_d are not NaN.
TEST(MediaSampling, EquiangularDegenerateGivesNoSample) {
    ocl::Context& ctx = test::deviceContext();
    const glm::vec3 x(1, 0, 0), o(0, 0, 0);
    const std::vector<EqCase> cases = {
        {"a = b", o, x, {1.0f, 0.5f, 0.0f}, 1.0f, 1.0f},
        {"a = b = 0", o, x, {1.0f, 0.5f, 0.0f}, 0.0f, 0.0f},
        {"a > b", o, x, {1.0f, 0.5f, 0.0f}, 2.0f, 1.0f},
        {"D = 0, light in [a, b]", o, x, {1.0f, 0.0f, 0.0f}, 0.0f, 2.0f},
        {"D = 0, light at a", o, x, {0.0f, 0.0f, 0.0f}, 0.0f, 2.0f},
        {"D = 0, light before a", o, x, {-1.0f, 0.0f, 0.0f}, 0.0f, 2.0f},
        {"D = 0, light beyond b", o, x, {5.0f, 0.0f, 0.0f}, 0.0f, 2.0f},
        {"D = 0, infinite b, light ahead", o, x, {5.0f, 0.0f, 0.0f}, 0.0f, INFINITY},
        {"D = 0, infinite b, light behind", o, x, {-5.0f, 0.0f, 0.0f}, 0.0f, INFINITY},
        {"a = b, far light", o, x, {1e4f, 1.0f, 0.0f}, 0.0f, 0.0f},
    };
    for (const EqCase& c : cases) {
        SCOPED_TRACE(c.name);
        EqSamples s = sampleEquiangular(ctx, c, 3u, 201);
        size_t ok = 0, nan = 0;
        for (uint32_t k = 0; k < 201; ++k) {
            ok += s.ok(k);
            const dev::float4& e = s.setup(k);
            nan += std::isnan(e.x) || std::isnan(e.y) || std::isnan(e.z) || std::isnan(s.t(k)) || std::isnan(s.pdf(k));
        }
        EXPECT_EQ(ok, 0u);
        EXPECT_EQ(nan, 0u);
    }
}

// --- Henyey-Greenstein ----------------------------------------------------------------------------

// HG pdf (solid angle) in double, mu the cosine of the scattering angle.
double hgRef(double mu, double g) {
    double den = 1.0 + g * g - 2.0 * g * mu;
    return (1.0 - g * g) / (4.0 * M_PI * den * std::sqrt(den));
}
// Its integral over mu in [m0, m1] (per unit phi): (1 - g^2) / (4 pi g) [(1 + g^2 - 2 g mu)^-1/2].
double hgMuIntegral(double m0, double m1, double g) {
    if (g == 0.0) return (m1 - m0) / (4.0 * M_PI);
    auto F = [g](double mu) { return 1.0 / std::sqrt(1.0 + g * g - 2.0 * g * mu); };
    return (1.0 - g * g) / (4.0 * M_PI * g) * (F(m1) - F(m0));
}

// A frame around unit `axis`, for angles (a, phi) measured from it.
struct AxisFrame {
    glm::dvec3 axis, t, b;
    explicit AxisFrame(glm::dvec3 n) : axis(n) {
        t = glm::normalize(glm::cross(n, std::abs(n.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0)));
        b = glm::cross(n, t);
    }
    glm::dvec3 dir(double a, double phi) const {
        return std::sin(a) * (std::cos(phi) * t + std::sin(phi) * b) + std::cos(a) * axis;
    }
    double angle(glm::dvec3 w) const { return std::acos(std::max(-1.0, std::min(1.0, glm::dot(w, axis)))); }
    double azimuth(glm::dvec3 w) const {
        double phi = std::atan2(glm::dot(w, b), glm::dot(w, t));
        return phi < 0 ? phi + 2 * M_PI : phi;
    }
};

// For each g in {0, 0.5, 0.9, -0.7, 1e-4}, 10^6 directions for one wo: chi-square over 64 x 16
// (mu, phi) cells, mu = -dot(wo, wi) (the cosine between the directions of travel before and after
// scattering, light arriving along -wi and leaving along wo), phi around -wo in a host frame, against
// the double HG pdf integrated exactly over each cell; every wi is a unit vector; the returned pdf
// equals phase_eval(wo, wi, g) (relative 1e-5) and the double formula (relative 1e-3). The mean
// cosine: mean(mu) = g within 4 standard errors, i.e. g > 0 is forward scattering, wi ~ -wo (so
// mean(dot(wo, wi)) = -g; for g = 0.9 also dot(wo, wi) < 0 for most samples). g = 1e-4 is sampled
// as isotropic (PHASE_ISOTROPIC_G): 10^6 samples cannot tell that from HG(1e-4), as intended.
TEST(MediaSampling, HenyeyGreensteinMatchesItsPdf) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t N = 1000000;
    const int muBins = 64, phiBins = 16;
    const glm::dvec3 wo = glm::normalize(glm::dvec3(0.3, -0.5, 0.8));
    const AxisFrame fr{-wo};  // a host frame around the direction of travel -wo, for phi
    uint32_t seed = 40;
    for (double g : {0.0, 0.5, 0.9, -0.7, 1e-4}) {
        SCOPED_TRACE("g " + std::to_string(g));
        ocl::Buffer out(ctx, 2 * (size_t)N * sizeof(dev::float4));
        ctx.kernel(kProgram, "test_phase_sample")
            .arg(0, f4(glm::vec3(wo))).arg(1, (float)g).arg(2, seed++).arg(3, out).arg(4, N).run(N);
        std::vector<dev::float4> raw = out.readVector<dev::float4>(2 * (size_t)N);
        std::vector<double> observed((size_t)muBins * phiBins, 0.0), mus(N);
        size_t notUnit = 0, pdfNeEval = 0, pdfNeRef = 0, backward = 0;
        for (uint32_t k = 0; k < N; ++k) {
            glm::dvec3 wi = d3(raw[2 * k]);
            double pdf = raw[2 * k].w, eval = raw[2 * k + 1].x;
            if (!(std::abs(glm::length(wi) - 1.0) < 1e-5)) ++notUnit;
            double mu = std::max(-1.0, std::min(1.0, -glm::dot(glm::dvec3(wo), wi)));
            mus[k] = mu;
            backward += mu < 0.0;
            if (!(std::abs(pdf - eval) <= 1e-5 * eval)) ++pdfNeEval;
            if (!(std::abs(pdf / hgRef(mu, g) - 1.0) <= 1e-3)) ++pdfNeRef;
            double phi = fr.azimuth(wi);
            int i = std::min(muBins - 1, (int)((mu + 1.0) / 2.0 * muBins)), j = std::min(phiBins - 1, (int)(phi / (2 * M_PI) * phiBins));
            observed[(size_t)i * phiBins + j] += 1.0;
        }
        EXPECT_EQ(notUnit, 0u);
        EXPECT_EQ(pdfNeEval, 0u);
        EXPECT_EQ(pdfNeRef, 0u);
        std::vector<double> expected(observed.size());
        for (int i = 0; i < muBins; ++i) {
            double p = hgMuIntegral(-1.0 + 2.0 * i / muBins, -1.0 + 2.0 * (i + 1) / muBins, g) * (2 * M_PI / phiBins) * N;
            for (int j = 0; j < phiBins; ++j) expected[(size_t)i * phiBins + j] = p;
        }
        test::Chi2Result r = test::chi2Test(observed, expected);
        EXPECT_GT(r.pValue, kAlpha) << "chi2 " << r.statistic << " dof " << r.dof;
        MeanSe m = meanSe(mus);
        EXPECT_LT(std::abs(m.mean - g), 4.0 * m.se) << "mean cosine " << m.mean << " +- " << m.se;
        if (g == 0.9) EXPECT_LT(backward, N / 20) << "g = 0.9 must scatter forward (wi ~ -wo)";
    }
}

// --- Directions aimed at point lights (media/aim.cl) -------------------------------------------------

dev::Light pointLight(glm::vec3 p, float intensity) {
    dev::Light l{};
    l.type = LIGHT_POINT;
    l.position = f4(p);
    l.emission = f4(glm::vec3(intensity));
    return l;
}

struct AimSamples {
    std::vector<dev::float4> raw;  // (wi, pdf), (weight, 0, 0, 0)
    glm::dvec3 wi(size_t k) const { return d3(raw[2 * k]); }
    double pdf(size_t k) const { return raw[2 * k].w; }
    double weight(size_t k) const { return raw[2 * k + 1].x; }
};

AimSamples sampleAim(ocl::Context& ctx, const dev::Medium& m, const std::vector<dev::Light>& lights, glm::vec3 x,
                     glm::vec3 wo, uint32_t seed, uint32_t n) {
    ocl::Buffer mb(ctx, sizeof(m), &m), lb = ocl::Buffer::fromVector(ctx, lights),
        out(ctx, 2 * (size_t)n * sizeof(dev::float4));
    ctx.kernel(kProgram, "test_media_aim_sample")
        .arg(0, mb).arg(1, lb).arg(2, (uint32_t)lights.size()).arg(3, f4(x)).arg(4, f4(wo)).arg(5, seed).arg(6, out)
        .arg(7, n).run(n);
    return {out.readVector<dev::float4>(2 * (size_t)n)};
}

// The aimed pdf in double, written from the formula in media/aim.cl's header: point lights before
// the first triangle, weights I / r^2, (1 - q) HG + q sum_l s_l [a_l < pi/2] / (pi^2 sin a_l).
double aimPdfRef(const std::vector<dev::Light>& lights, glm::dvec3 x, glm::dvec3 wo, glm::dvec3 wi, double g) {
    double total = 0, aim = 0;
    for (const dev::Light& l : lights) {
        if (l.type == LIGHT_TRIANGLE) break;
        if (l.type != LIGHT_POINT) continue;
        glm::dvec3 to = d3(l.position) - x;
        double w = luminance(d3(l.emission)) / glm::dot(to, to);
        total += w;
        if (glm::dot(wi, to) > 0) aim += w / (M_PI * M_PI * glm::length(glm::cross(wi, glm::normalize(to))));
    }
    double q = MEDIA_AIM_PROB, hg = hgRef(-glm::dot(wo, wi), g);
    return total > 0 ? (1 - q) * hg + q * aim / total : hg;
}

// Per sample: wi is a unit vector, the returned pdf is the double formula's (relative 1e-3, away
// from a light's direction and its hemisphere's edge) and the weight is HG / pdf (relative 1e-3).
// Over the samples E[weight] = 1 (the throughput stays unbiased: HG integrates to 1) and
// E[1 / pdf] = 4 pi (the pdf is normalised where samples fall), each within 4 standard errors.
void expectAimConsistent(const AimSamples& s, const std::vector<dev::Light>& lights, glm::vec3 x, glm::vec3 wo,
                         double g, uint32_t n) {
    size_t notUnit = 0, pdfNeRef = 0, weightNeRef = 0;
    std::vector<double> weights(n), inversePdf(n);
    for (uint32_t k = 0; k < n; ++k) {
        glm::dvec3 wi = s.wi(k);
        if (!(std::abs(glm::length(wi) - 1.0) < 1e-5)) ++notUnit;
        // Where float cannot tell the formula's cases apart: wi within 1e-3 rad of a light (sin a
        // loses digits) or of the hemisphere's edge (a = pi/2, where the aimed pdf starts).
        bool nearLight = false;
        for (const dev::Light& l : lights) {
            if (l.type != LIGHT_POINT) continue;
            glm::dvec3 axis = glm::normalize(d3(l.position) - glm::dvec3(x));
            if (glm::length(glm::cross(wi, axis)) < 1e-3 || std::abs(glm::dot(wi, axis)) < 1e-3) nearLight = true;
        }
        double ref = aimPdfRef(lights, x, wo, wi, g);
        if (!nearLight && !(std::abs(s.pdf(k) / ref - 1.0) <= 1e-3)) ++pdfNeRef;
        double weightRef = hgRef(-glm::dot(glm::dvec3(wo), wi), g) / s.pdf(k);
        if (!(std::abs(s.weight(k) / weightRef - 1.0) <= 1e-3)) ++weightNeRef;
        weights[k] = s.weight(k);
        inversePdf[k] = 1.0 / s.pdf(k);
    }
    EXPECT_EQ(notUnit, 0u);
    EXPECT_EQ(pdfNeRef, 0u);
    EXPECT_EQ(weightNeRef, 0u);
    MeanSe w = meanSe(weights), ip = meanSe(inversePdf);
    EXPECT_LT(std::abs(w.mean - 1.0), 4.0 * w.se) << "mean weight " << w.mean << " +- " << w.se;
    EXPECT_LT(std::abs(ip.mean - 4 * M_PI), 4.0 * ip.se) << "mean 1 / pdf " << ip.mean << " +- " << ip.se;
}

// ∫ f(dir(a, phi)) sin a da dphi over [a0, a1] x [p0, p1], midpoint rule on m x m points.
template <class F>
double cellIntegral(const AxisFrame& fr, double a0, double a1, double p0, double p1, int m, F f) {
    double sum = 0, da = (a1 - a0) / m, dp = (p1 - p0) / m;
    for (int i = 0; i < m; ++i)
        for (int j = 0; j < m; ++j) {
            double a = a0 + (i + 0.5) * da, phi = p0 + (j + 0.5) * dp;
            sum += f(fr.dir(a, phi)) * std::sin(a);
        }
    return sum * da * dp;
}

// 10^6 directions from a collision at x (wo toward the previous vertex, HG g = 0.6) with a distant
// light, point lights L1 (I 3 at distance 2) and L2 (I 0.5 at distance 0.5: weights 0.75 and 2)
// and a triangle light after them in the list, as render/scene_arrays.cpp orders them:
//  - L1 opposite L2: in the frame of the direction u toward L2, L2's aimed pdf is uniform in
//    (a, phi) on a < pi/2 and L1's on a > pi/2, so chi-square over 32 x 16 (a, phi) cells against
//    (1 - q) x HG integrated over each cell (midpoint rule, 8 x 8) + q s_l x the cell's (a, phi)
//    area / pi^2 (l: the light on the cell's side);
//  - L1 at 90 degrees from L2: the fraction of directions within 0.3 rad of u is q (s_2 0.6 / pi
//    + the cap's integral of s_1 [a_1 < pi/2] / (pi^2 sin a_1)) + (1 - q) x the cap's HG integral,
//    within 4 binomial standard errors: this one tells the lights' selection weights apart;
//  - both: expectAimConsistent;
//  - a grid medium whose box holds x but not the lights: no aiming (every weight 1, pdf = HG);
//    with one light moved into the box, aiming again (weights other than 1).
TEST(MediaSampling, AimedDirectionsMatchTheirPdf) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t N = 1000000;
    const double g = 0.6, q = MEDIA_AIM_PROB;
    const glm::vec3 x(0.1f, 0.2f, 0.3f), wo = glm::normalize(glm::vec3(0.3f, -0.5f, 0.8f));
    const glm::vec3 u = glm::normalize(glm::vec3(1.0f, 0.4f, -0.3f)), v = glm::normalize(glm::cross(u, glm::vec3(0, 0, 1)));
    dev::Medium homog{};
    homog.type = MEDIUM_HOMOGENEOUS;
    homog.g = (float)g;
    dev::Light distant{}, triangle{};
    distant.type = LIGHT_DISTANT;
    distant.position = f4(glm::vec3(0, 0, 1));
    distant.emission = f4(glm::vec3(1));
    triangle.type = LIGHT_TRIANGLE;
    triangle.position = f4(x + 0.1f * v);  // not a point light: no weight, however near
    triangle.emission = f4(glm::vec3(100));
    const double s1 = 0.75 / 2.75, s2 = 2.0 / 2.75;
    const AxisFrame fr{glm::dvec3(u)};
    auto hg = [&](glm::dvec3 w) { return hgRef(-glm::dot(glm::dvec3(wo), w), g); };
    {
        SCOPED_TRACE("L1 opposite L2");
        std::vector<dev::Light> lights = {distant, pointLight(x - 2.0f * u, 3.0f), pointLight(x + 0.5f * u, 0.5f), triangle};
        AimSamples s = sampleAim(ctx, homog, lights, x, wo, 71, N);
        expectAimConsistent(s, lights, x, wo, g, N);
        const int aBins = 32, pBins = 16;
        std::vector<double> observed((size_t)aBins * pBins, 0.0), expected(observed.size());
        for (uint32_t k = 0; k < N; ++k) {
            glm::dvec3 wi = glm::normalize(s.wi(k));
            int i = std::min(aBins - 1, (int)(fr.angle(wi) / M_PI * aBins));
            int j = std::min(pBins - 1, (int)(fr.azimuth(wi) / (2 * M_PI) * pBins));
            observed[(size_t)i * pBins + j] += 1.0;
        }
        const double da = M_PI / aBins, dp = 2 * M_PI / pBins;
        for (int i = 0; i < aBins; ++i)
            for (int j = 0; j < pBins; ++j)
                expected[(size_t)i * pBins + j] =
                    N * ((1 - q) * cellIntegral(fr, i * da, (i + 1) * da, j * dp, (j + 1) * dp, 8, hg) +
                         q * (i < aBins / 2 ? s2 : s1) * da * dp / (M_PI * M_PI));
        test::Chi2Result r = test::chi2Test(observed, expected);
        EXPECT_GT(r.pValue, kAlpha) << "chi2 " << r.statistic << " dof " << r.dof;
    }
    {
        SCOPED_TRACE("L1 at 90 degrees from L2");
        std::vector<dev::Light> lights = {distant, pointLight(x + 2.0f * v, 3.0f), pointLight(x + 0.5f * u, 0.5f), triangle};
        AimSamples s = sampleAim(ctx, homog, lights, x, wo, 72, N);
        expectAimConsistent(s, lights, x, wo, g, N);
        const double cap = 0.3;
        size_t inCap = 0;
        for (uint32_t k = 0; k < N; ++k) inCap += fr.angle(glm::normalize(s.wi(k))) < cap;
        const glm::dvec3 toL1(v);
        double l1 = cellIntegral(fr, 0, cap, 0, 2 * M_PI, 200, [&](glm::dvec3 w) {
            return glm::dot(w, toL1) > 0 ? 1.0 / (M_PI * M_PI * glm::length(glm::cross(w, toL1))) : 0.0;
        });
        double p = q * (s2 * 2 * cap / M_PI + s1 * l1) + (1 - q) * cellIntegral(fr, 0, cap, 0, 2 * M_PI, 200, hg);
        double se = std::sqrt(p * (1 - p) / N);
        EXPECT_LT(std::abs(double(inCap) / N - p), 4 * se) << "fraction within " << cap << " rad of L2: " << double(inCap) / N
                                                             << ", expected " << p << " +- " << se;
    }
    {
        SCOPED_TRACE("grid medium: lights outside its box");
        dev::Medium grid{};
        grid.type = MEDIUM_GRID;
        grid.g = (float)g;
        // grid = 2 (world - c): the box [0, 1]^3 in grid coordinates is c + [0, 0.5]^3 in the world.
        const glm::vec3 c(1.0f, -1.0f, 0.5f), mid = c + glm::vec3(0.25f);
        grid.grid_from_world[0] = {2, 0, 0, -2 * c.x};
        grid.grid_from_world[1] = {0, 2, 0, -2 * c.y};
        grid.grid_from_world[2] = {0, 0, 2, -2 * c.z};
        grid.grid_lo = f4(glm::vec3(0.0f));
        grid.grid_hi = f4(glm::vec3(1.0f));
        // Outside: beyond the box, and at (0.75, 0.75, 0.75), which a test ignoring the transform
        // would find inside.
        std::vector<dev::Light> lights = {pointLight(glm::vec3(5.0f), 3.0f), pointLight(glm::vec3(0.75f, 0.75f, 0.75f), 1.0f)};
        const uint32_t n = 10000;
        AimSamples s = sampleAim(ctx, grid, lights, mid, wo, 73, n);
        size_t notOne = 0, pdfNeHg = 0;
        for (uint32_t k = 0; k < n; ++k) {
            notOne += s.weight(k) != 1.0f;
            double h = hgRef(-glm::dot(glm::dvec3(wo), s.wi(k)), g);
            pdfNeHg += !(std::abs(s.pdf(k) / h - 1.0) <= 1e-3);
        }
        EXPECT_EQ(notOne, 0u);
        EXPECT_EQ(pdfNeHg, 0u);
        lights[1].position = f4(c + glm::vec3(0.25f, 0.25f, 0.45f));
        AimSamples inside = sampleAim(ctx, grid, lights, mid, wo, 74, n);
        size_t aimed = 0;
        for (uint32_t k = 0; k < n; ++k) aimed += inside.weight(k) != 1.0f;
        EXPECT_GT(aimed, n / 2) << "a light inside the box is aimed at (weights other than 1)";
    }
}

// --- Media on the host ----------------------------------------------------------------------------

struct HostMedium {
    dev::Medium m{};
    std::vector<float> density{0.0f};  // one dummy sample for a homogeneous medium
};

HostMedium homogeneous(glm::vec3 sigmaA, glm::vec3 sigmaS, float majorantScale = 1.0f) {
    HostMedium h;
    h.m.sigma_a = f4(sigmaA);
    h.m.sigma_s = f4(sigmaS);
    h.m.type = MEDIUM_HOMOGENEOUS;
    glm::vec3 st = sigmaA + sigmaS;
    h.m.majorant = std::max(st.x, std::max(st.y, st.z)) * majorantScale;
    return h;
}

// A 4 x 5 x 3 grid of densities in [0.2, 1.2] (fixed pseudo-random), pbrt's uniformgrid box
// [-0.5, n - 0.5] in grid coordinates, grid = S world + offset (S = 2, 2.5, 1.5): a non-trivial
// affine map, so t in world units differs from grid units.
HostMedium grid(glm::vec3 sigmaA, glm::vec3 sigmaS) {
    HostMedium h;
    h.m.sigma_a = f4(sigmaA);
    h.m.sigma_s = f4(sigmaS);
    h.m.type = MEDIUM_GRID;
    h.m.nx = 4;
    h.m.ny = 5;
    h.m.nz = 3;
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> U(0.2f, 1.2f);
    h.density.resize((size_t)h.m.nx * h.m.ny * h.m.nz);
    for (float& v : h.density) v = U(rng);
    h.m.grid_from_world[0] = {2.0f, 0.0f, 0.0f, 1.0f};
    h.m.grid_from_world[1] = {0.0f, 2.5f, 0.0f, 1.5f};
    h.m.grid_from_world[2] = {0.0f, 0.0f, 1.5f, 0.75f};
    h.m.grid_lo = {-0.5f, -0.5f, -0.5f, 0.0f};
    h.m.grid_hi = {h.m.nx - 0.5f, h.m.ny - 0.5f, h.m.nz - 0.5f, 0.0f};
    float maxD = *std::max_element(h.density.begin(), h.density.end());
    glm::vec3 st = sigmaA + sigmaS;
    h.m.majorant = std::nextafter(std::max(st.x, std::max(st.y, st.z)) * maxD, INFINITY);
    return h;
}

// An 8^3 grid of zero density, one voxel per world unit (samples at integer coordinates, the box
// [-0.5, 7.5]^3): the caller fills in densities, majorant and majorant cells.
HostMedium unitVoxelGrid8(glm::vec3 sigmaA, glm::vec3 sigmaS) {
    HostMedium h;
    h.m.type = MEDIUM_GRID;
    h.m.sigma_a = f4(sigmaA);
    h.m.sigma_s = f4(sigmaS);
    h.m.nx = h.m.ny = h.m.nz = 8;
    h.m.grid_from_world[0] = {1, 0, 0, 0};
    h.m.grid_from_world[1] = {0, 1, 0, 0};
    h.m.grid_from_world[2] = {0, 0, 1, 0};
    h.m.grid_lo = {-0.5f, -0.5f, -0.5f, 0.0f};
    h.m.grid_hi = {7.5f, 7.5f, 7.5f, 0.0f};
    h.density.assign(512, 0.0f);
    return h;
}

// Majorant cells for unitVoxelGrid8: 2 per axis (4 voxels each), values x index fastest.
void addMajorantCells(HostMedium& h, const std::vector<float>& cells) {
    ASSERT_EQ(MEDIUM_MAJORANT_CELL, 4.0f);
    ASSERT_EQ(cells.size(), 8u);
    h.m.mx = h.m.my = h.m.mz = 2;
    h.m.cell_size = MEDIUM_MAJORANT_CELL;
    h.m.majorant_offset = (uint32_t)h.density.size();
    h.density.insert(h.density.end(), cells.begin(), cells.end());
}

// Trilinear density at grid coordinate p, samples at integer coordinates, 0 beyond (types.h).
double hostDensity(const HostMedium& h, glm::dvec3 p) {
    glm::dvec3 f = glm::floor(p), w = p - f;
    double sum = 0;
    for (int k = 0; k < 2; ++k)
        for (int j = 0; j < 2; ++j)
            for (int i = 0; i < 2; ++i) {
                int x = (int)f.x + i, y = (int)f.y + j, z = (int)f.z + k;
                if (x < 0 || y < 0 || z < 0 || x >= (int)h.m.nx || y >= (int)h.m.ny || z >= (int)h.m.nz) continue;
                double wt = (i ? w.x : 1 - w.x) * (j ? w.y : 1 - w.y) * (k ? w.z : 1 - w.z);
                sum += wt * h.density[((size_t)z * h.m.ny + y) * h.m.nx + x];
            }
    return sum;
}

// The ray o + t d in grid coordinates, its box interval, and its exact optical depth per unit
// sigma_t: along a ray the trilinear density is a cubic between the crossings of integer planes,
// so 3-point Gauss-Legendre on each piece is exact (to rounding).
struct HostGridRay {
    const HostMedium* h;
    glm::dvec3 go, gd;
    double t0 = 0, t1 = 0;  // inside the box (clipped to [0, inf))
    std::vector<double> breaks;

    HostGridRay(const HostMedium& hm, glm::vec3 o, glm::vec3 d) : h(&hm) {
        for (int r = 0; r < 3; ++r) {
            const dev::float4& row = hm.m.grid_from_world[r];
            go[r] = row.x * double(o.x) + row.y * double(o.y) + row.z * double(o.z) + row.w;
            gd[r] = row.x * double(d.x) + row.y * double(d.y) + row.z * double(d.z);
        }
        const double lo[3] = {hm.m.grid_lo.x, hm.m.grid_lo.y, hm.m.grid_lo.z}, hi[3] = {hm.m.grid_hi.x, hm.m.grid_hi.y, hm.m.grid_hi.z};
        t0 = 0;
        t1 = INFINITY;
        for (int a = 0; a < 3; ++a) {
            double ta = (lo[a] - go[a]) / gd[a], tb = (hi[a] - go[a]) / gd[a];
            t0 = std::max(t0, std::min(ta, tb));
            t1 = std::min(t1, std::max(ta, tb));
        }
        breaks = {t0, t1};
        for (int a = 0; a < 3; ++a)
            for (int k = -1; k <= 6; ++k) {
                double t = (k - go[a]) / gd[a];
                if (t > t0 && t < t1) breaks.push_back(t);
            }
        std::sort(breaks.begin(), breaks.end());
    }
    double density(double t) const { return (t >= t0 && t <= t1) ? hostDensity(*h, go + t * gd) : 0.0; }
    // The integral of the density over [0, t].
    double depth(double t) const {
        static const double x[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)}, w[3] = {5.0 / 9, 8.0 / 9, 5.0 / 9};
        double sum = 0;
        for (size_t i = 0; i + 1 < breaks.size(); ++i) {
            double a = breaks[i], b = std::min(breaks[i + 1], t);
            if (!(b > a)) break;
            double c = 0.5 * (a + b), r = 0.5 * (b - a);
            for (int q = 0; q < 3; ++q) sum += w[q] * r * hostDensity(*h, go + (c + r * x[q]) * gd);
        }
        return sum;
    }
};

double mean3(glm::vec3 v) { return (double(v.x) + v.y + v.z) / 3.0; }
glm::dvec3 sigmaT(const dev::Medium& m) { return glm::dvec3(d3(m.sigma_a) + d3(m.sigma_s)); }

struct DistanceSamples {
    std::vector<dev::float4> raw;  // (scattered, t, 0, 0), (weight, 0)
    bool scattered(size_t k) const { return raw[2 * k].x != 0.0f; }
    float t(size_t k) const { return raw[2 * k].y; }
    glm::dvec3 weight(size_t k) const { return d3(raw[2 * k + 1]); }
};

DistanceSamples sampleDistance(ocl::Context& ctx, const HostMedium& h, glm::vec3 o, glm::vec3 d, float tmax, uint32_t seed,
                               uint32_t n) {
    ocl::Buffer mb(ctx, sizeof(h.m), &h.m), db = ocl::Buffer::fromVector(ctx, h.density),
        out(ctx, 2 * (size_t)n * sizeof(dev::float4));
    ctx.kernel(kProgram, "test_medium_distance")
        .arg(0, mb).arg(1, db).arg(2, f4(o)).arg(3, f4(d)).arg(4, tmax).arg(5, seed).arg(6, out).arg(7, n).run(n);
    return {out.readVector<dev::float4>(2 * (size_t)n)};
}

std::vector<float> distancePdf(ocl::Context& ctx, const HostMedium& h, glm::vec3 o, glm::vec3 d, const std::vector<float>& ts) {
    uint32_t n = (uint32_t)ts.size();
    ocl::Buffer mb(ctx, sizeof(h.m), &h.m), db = ocl::Buffer::fromVector(ctx, h.density),
        tb = ocl::Buffer::fromVector(ctx, ts), out(ctx, n * sizeof(float));
    ctx.kernel(kProgram, "test_medium_distance_pdf")
        .arg(0, mb).arg(1, db).arg(2, f4(o)).arg(3, f4(d)).arg(4, tb).arg(5, out).arg(6, n).run(n);
    return out.readVector<float>(n);
}

// Transmittance estimates by ratio tracking or (TRANSMITTANCE_SERIES) the unbiased ray march.
std::vector<dev::float4> transmittance(ocl::Context& ctx, const HostMedium& h, glm::vec3 o, glm::vec3 d, float ta, float tb,
                                       uint32_t seed, uint32_t n, uint32_t estimator = TRANSMITTANCE_RATIO) {
    ocl::Buffer mb(ctx, sizeof(h.m), &h.m), db = ocl::Buffer::fromVector(ctx, h.density), out(ctx, (size_t)n * sizeof(dev::float4));
    ctx.kernel(kProgram, "test_medium_transmittance")
        .arg(0, mb).arg(1, db).arg(2, f4(o)).arg(3, f4(d)).arg(4, ta).arg(5, tb).arg(6, seed).arg(7, estimator)
        .arg(8, out).arg(9, n).run(n);
    return out.readVector<dev::float4>(n);
}

// Chi-square of collision distances on [0, tmax] (bins uniform in t, plus one cell for passing
// through) against cdf(t) = P(collision before t).
template <typename Cdf>
test::Chi2Result collisionChi2(const DistanceSamples& s, uint32_t n, double lo, double hi, int bins, Cdf cdf) {
    std::vector<double> observed(bins + 1, 0.0), expected(bins + 1, 0.0);
    const double w = (hi - lo) / bins;
    for (uint32_t k = 0; k < n; ++k) {
        if (!s.scattered(k)) { observed[bins] += 1.0; continue; }
        int b = (int)std::floor((s.t(k) - lo) / w);
        observed[std::max(0, std::min(bins - 1, b))] += 1.0;
    }
    for (int i = 0; i < bins; ++i) expected[i] = n * (cdf(lo + (i + 1) * w) - cdf(lo + i * w));
    expected[bins] = n * (1.0 - cdf(hi));
    return test::chi2Test(observed, expected);
}

// medium_majorant_depth_end, where mis cuts equi-angular sampling's part of a segment: where the
// majorant's optical depth from ta reaches the limit, by hand. Homogeneous (max sigma_t 1.3):
// ta + limit / 1.3, also toward infinity; tb where the depth stays below the limit; tb (infinite)
// without extinction. A grid of 2 x 2 x 2 majorant cells of 4 voxels, set by hand to 0.5 (x < 3.5)
// and 2 (beyond) or to 0 and 2, a ray along x from x = -0.5: through the cells' boundary, inside
// the first cell, from a later ta, never reached.
TEST(MediaSampling, MajorantDepthEndMatchesByHand) {
    ocl::Context& ctx = test::deviceContext();
    auto ends = [&](const HostMedium& h, glm::vec3 o, glm::vec3 d, const std::vector<dev::float4>& q) {
        ocl::Buffer mb(ctx, sizeof(h.m), &h.m), db = ocl::Buffer::fromVector(ctx, h.density),
            qb = ocl::Buffer::fromVector(ctx, q), out(ctx, q.size() * sizeof(float));
        ctx.kernel(kProgram, "test_majorant_depth_end")
            .arg(0, mb).arg(1, db).arg(2, f4(o)).arg(3, f4(d)).arg(4, qb).arg(5, out).arg(6, (uint32_t)q.size())
            .run(q.size());
        return out.readVector<float>(q.size());
    };
    const glm::vec3 o(-0.5f, 1.0f, 1.0f), d(1.0f, 0.0f, 0.0f);
    {
        HostMedium h = homogeneous(glm::vec3(0.2f, 0.4f, 0.1f), glm::vec3(0.8f, 0.9f, 0.3f));
        std::vector<float> e = ends(h, o, d, {{0.5f, 10.0f, 4.0f, 0}, {0.5f, INFINITY, 4.0f, 0}, {0.5f, 2.0f, 4.0f, 0}});
        EXPECT_NEAR(e[0], 0.5 + 4.0 / 1.3, 1e-5);
        EXPECT_NEAR(e[1], 0.5 + 4.0 / 1.3, 1e-5);
        EXPECT_EQ(e[2], 2.0f);
        HostMedium clear = homogeneous(glm::vec3(0.0f), glm::vec3(0.0f));
        EXPECT_EQ(ends(clear, o, d, {{0.0f, INFINITY, 4.0f, 0}})[0], INFINITY);
    }
    for (float first : {0.5f, 0.0f}) {
        HostMedium g = unitVoxelGrid8(glm::vec3(0.1f), glm::vec3(0.9f));
        g.m.majorant = 2.0f;
        std::vector<float> cells;
        for (int c = 0; c < 8; ++c) cells.push_back(c % 2 == 0 ? first : 2.0f);
        addMajorantCells(g, cells);
        std::vector<float> e = ends(g, o, d, {{0.0f, 8.0f, 4.0f, 0}, {0.0f, 8.0f, 1.0f, 0}, {1.0f, 8.0f, 4.0f, 0},
                                              {0.0f, 8.0f, 20.0f, 0}});
        const double depth0 = 4.0 * first;  // over the first cell, t in [0, 4]
        double expect0 = depth0 >= 4.0 ? 4.0 / first : 4.0 + (4.0 - depth0) / 2.0;
        double expect1 = depth0 >= 1.0 ? 1.0 / first : 4.0 + (1.0 - depth0) / 2.0;
        double rest = 3.0 * first;  // over [1, 4]
        double expect2 = rest >= 4.0 ? 1.0 + 4.0 / first : 4.0 + (4.0 - rest) / 2.0;
        EXPECT_NEAR(e[0], expect0, 1e-5) << "first cell " << first;
        EXPECT_NEAR(e[1], expect1, 1e-5) << "first cell " << first;
        EXPECT_NEAR(e[2], expect2, 1e-5) << "first cell " << first;
        EXPECT_EQ(e[3], 8.0f) << "first cell " << first;
    }
}

// --- Delta tracking -------------------------------------------------------------------------------

// A grey homogeneous medium (sigma_t 1.3, albedo 1/1.3), tmax 2, majorant sigma_t and 2.5 sigma_t
// (null collisions): chi-square of the collision distances against sigma_t e^{-sigma_t t} on
// [0, tmax] plus the pass-through cell e^{-sigma_t tmax}; every collision's weight is the albedo,
// every pass-through's 1; the pass-through fraction within 4 SE of e^{-sigma_t tmax}; the kernel's
// medium_distance_pdf equals sigma_t e^{-sigma_t t} (relative 1e-5).
TEST(MediaSampling, DeltaTrackingHomogeneousGrey) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t N = 1000000;
    const float tmax = 2.0f;
    const glm::vec3 o(0.3f, -1.0f, 0.2f), d = glm::normalize(glm::vec3(0.2f, 1.0f, 0.1f));
    const double st = 1.3, albedo = 1.0 / 1.3;
    uint32_t seed = 70;
    for (float scale : {1.0f, 2.5f}) {
        SCOPED_TRACE("majorant x" + std::to_string(scale));
        HostMedium h = homogeneous(glm::vec3(0.3f), glm::vec3(1.0f), scale);
        DistanceSamples s = sampleDistance(ctx, h, o, d, tmax, seed++, N);
        size_t badWeight = 0, passed = 0, outside = 0;
        for (uint32_t k = 0; k < N; ++k) {
            glm::dvec3 w = s.weight(k);
            double expect = s.scattered(k) ? albedo : 1.0;
            if (!(glm::length(w - glm::dvec3(expect)) < 1e-5)) ++badWeight;
            if (!s.scattered(k)) ++passed;
            else if (!(s.t(k) >= 0.0f && s.t(k) < tmax)) ++outside;
        }
        EXPECT_EQ(badWeight, 0u);
        EXPECT_EQ(outside, 0u);
        double pPass = std::exp(-st * tmax), se = std::sqrt(pPass * (1 - pPass) / N);
        EXPECT_LT(std::abs(double(passed) / N - pPass), 4 * se) << passed;
        test::Chi2Result r = collisionChi2(s, N, 0.0, tmax, 50, [&](double t) { return 1.0 - std::exp(-st * t); });
        EXPECT_GT(r.pValue, kAlpha) << "chi2 " << r.statistic << " dof " << r.dof;
    }
    HostMedium h = homogeneous(glm::vec3(0.3f), glm::vec3(1.0f));
    std::vector<float> ts;
    for (int i = 0; i <= 100; ++i) ts.push_back(0.05f * i);
    std::vector<float> pdf = distancePdf(ctx, h, o, d, ts);
    for (size_t i = 0; i < ts.size(); ++i)
        EXPECT_NEAR(pdf[i] / (st * std::exp(-st * ts[i])), 1.0, 1e-5) << "t " << ts[i];
}

// A chromatic homogeneous medium, sigma_t = (1.0, 0.8, 1.6), tmax 1.5, majorant max(sigma_t) and
// 2 max(sigma_t): per channel c, E[weight_c 1{pass}] = e^{-sigma_t,c tmax} (the mean weight of
// pass-through events times their probability) and E[weight_c 1{collision}] =
// sigma_s,c / sigma_t,c (1 - e^{-sigma_t,c tmax}), each within 4 SE; the collision distances
// follow medium_sample_homogeneous's density, the channels' exponentials averaged,
// mean_c sigma_c e^{-sigma_c t} (chi-square, the majorant x1 run; a homogeneous medium ignores
// the majorant); the kernel's medium_distance_pdf is that density (relative 1e-5), and integrated
// over each bin (Simpson) it matches the empirical collision counts (chi-square, the x2 run).
TEST(MediaSampling, DeltaTrackingChromaticWeights) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t N = 1000000;
    const float tmax = 1.5f;
    const glm::vec3 o(0.0f), d(0.0f, 0.0f, 1.0f);
    const glm::vec3 sa(0.2f, 0.5f, 1.0f), ss(0.8f, 0.3f, 0.6f);
    const glm::dvec3 st = glm::dvec3(sa) + glm::dvec3(ss);
    auto density = [&](double t) {
        return (st.x * std::exp(-st.x * t) + st.y * std::exp(-st.y * t) + st.z * std::exp(-st.z * t)) / 3.0;
    };
    auto cdfOf = [&](double t) { return 1.0 - (std::exp(-st.x * t) + std::exp(-st.y * t) + std::exp(-st.z * t)) / 3.0; };
    uint32_t seed = 90;
    for (float scale : {1.0f, 2.0f}) {
        SCOPED_TRACE("majorant x" + std::to_string(scale));
        HostMedium h = homogeneous(sa, ss, scale);
        DistanceSamples s = sampleDistance(ctx, h, o, d, tmax, seed++, N);
        for (int c = 0; c < 3; ++c) {
            std::vector<double> pass(N), coll(N);
            for (uint32_t k = 0; k < N; ++k) {
                double w = s.weight(k)[c];
                pass[k] = s.scattered(k) ? 0.0 : w;
                coll[k] = s.scattered(k) ? w : 0.0;
            }
            MeanSe p = meanSe(pass), q = meanSe(coll);
            double expectPass = std::exp(-st[c] * tmax), expectColl = ss[c] / st[c] * (1.0 - expectPass);
            EXPECT_LT(std::abs(p.mean - expectPass), 4 * p.se) << "channel " << c << ": pass " << p.mean << " +- " << p.se << ", exact " << expectPass;
            EXPECT_LT(std::abs(q.mean - expectColl), 4 * q.se) << "channel " << c << ": collision " << q.mean << " +- " << q.se << ", exact " << expectColl;
        }
        const int bins = 40;
        if (scale == 1.0f) {
            test::Chi2Result r = collisionChi2(s, N, 0.0, tmax, bins, cdfOf);
            EXPECT_GT(r.pValue, kAlpha) << "chi2 against the channel-averaged density: " << r.statistic << " dof " << r.dof;
        } else {
            // The kernel's medium_distance_pdf, Simpson on 8 intervals per bin, as the expected counts.
            const int sub = 8;
            const double w = tmax / bins;
            std::vector<float> ts;
            for (int i = 0; i <= bins * sub; ++i) ts.push_back((float)(i * w / sub));
            std::vector<float> pdf = distancePdf(ctx, h, o, d, ts);
            for (size_t i = 0; i < ts.size(); ++i)
                EXPECT_NEAR(pdf[i] / density(ts[i]), 1.0, 1e-5) << "t " << ts[i];
            double cum = 0;
            std::vector<double> cdf{0.0};
            // Simpson over pairs of intervals: nodes i0, i0 + 1, i0 + 2 (sub is even).
            for (int b = 0; b < bins; ++b) {
                for (int j = 0; j < sub; j += 2) {
                    size_t i0 = (size_t)b * sub + j;
                    cum += (w / sub) / 3.0 * (pdf[i0] + 4.0 * pdf[i0 + 1] + pdf[i0 + 2]);
                }
                cdf.push_back(cum);
            }
            test::Chi2Result r = collisionChi2(s, N, 0.0, tmax, bins, [&](double t) {
                int b = (int)std::lround(t / w);
                return cdf[std::max(0, std::min(bins, b))];
            });
            EXPECT_GT(r.pValue, kAlpha) << "chi2 against the kernel's medium_distance_pdf: " << r.statistic << " dof " << r.dof;
        }
    }
}

// A grey 4 x 5 x 3 grid (sigma_t 2 per unit density, albedo 0.75) on an oblique ray that enters the
// box at t0 > 0 and leaves it before tmax: the kernel's trilinear density equals the host's at 500
// points (relative 1e-5; corners, faces, outside the box); the collision distances on [0, tmax]
// plus pass-through follow the exact cdf 1 - exp(-sigma_t tau(t)) (tau the exact trilinear optical
// depth; chi-square); no collision outside the box; collisions weigh the albedo, pass-throughs 1;
// medium_distance_pdf matches the exact collision density sigma_t rho(t) exp(-sigma_t tau(t)) within
// the deterministic quadrature error of its midpoint optical depth (at most twice what the same
// midpoint rule gives in double on the host, plus 1e-4 relative; and below 5% everywhere), and is 0
// outside the box (past the box's exit too, where the trilinear density of a uniformgrid has not
// yet reached 0 but delta tracking never collides).
TEST(MediaSampling, DeltaTrackingGridMatchesExactDepth) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t N = 1000000;
    HostMedium h = grid(glm::vec3(0.5f), glm::vec3(1.5f));
    const double st = 2.0, albedo = 0.75;
    const glm::vec3 o(-1.2f, -0.3f, 0.1f), d = glm::normalize(glm::vec3(1.0f, 0.45f, 0.2f));
    const float tmax = 4.0f;
    HostGridRay ray(h, o, d);
    ASSERT_GT(ray.t0, 0.2);
    ASSERT_LT(ray.t1, tmax - 0.2);

    // Density: the kernel against the host (points spanning the box and beyond, integer points).
    std::mt19937 rng(8);
    std::uniform_real_distribution<float> U(-1.5f, 5.5f);
    std::vector<dev::float4> pts;
    for (int i = 0; i < 500; ++i) {
        glm::vec3 p(U(rng), U(rng), U(rng));
        if (i % 5 == 0) p = glm::floor(p);   // on sample points
        if (i % 5 == 1) p.y = std::floor(p.y);  // on a face
        pts.push_back(f4(p));
    }
    {
        ocl::Buffer mb(ctx, sizeof(h.m), &h.m), db = ocl::Buffer::fromVector(ctx, h.density),
            pb = ocl::Buffer::fromVector(ctx, pts), out(ctx, pts.size() * sizeof(float));
        ctx.kernel(kProgram, "test_medium_density").arg(0, mb).arg(1, db).arg(2, pb).arg(3, out).arg(4, (uint32_t)pts.size()).run(pts.size());
        std::vector<float> dens = out.readVector<float>(pts.size());
        for (size_t i = 0; i < pts.size(); ++i) {
            double ref = hostDensity(h, d3(pts[i]));
            EXPECT_NEAR(dens[i], ref, 1e-5 * std::max(1.0, ref)) << "at " << pts[i].x << " " << pts[i].y << " " << pts[i].z;
        }
    }

    DistanceSamples s = sampleDistance(ctx, h, o, d, tmax, 123u, N);
    size_t badWeight = 0, outside = 0;
    for (uint32_t k = 0; k < N; ++k) {
        double expect = s.scattered(k) ? albedo : 1.0;
        if (!(glm::length(s.weight(k) - glm::dvec3(expect)) < 1e-5)) ++badWeight;
        if (s.scattered(k) && !(s.t(k) >= ray.t0 - 1e-5 && s.t(k) <= ray.t1 + 1e-5)) ++outside;
    }
    EXPECT_EQ(badWeight, 0u);
    EXPECT_EQ(outside, 0u);
    test::Chi2Result r = collisionChi2(s, N, 0.0, tmax, 80, [&](double t) { return 1.0 - std::exp(-st * ray.depth(t)); });
    EXPECT_GT(r.pValue, kAlpha) << "chi2 " << r.statistic << " dof " << r.dof << ", tau " << st * ray.depth(tmax);

    // medium_distance_pdf against the exact density, within its midpoint rule's error.
    std::vector<float> ts;
    for (int i = 0; i <= 400; ++i) ts.push_back(tmax * i / 400.0f);
    std::vector<float> pdf = distancePdf(ctx, h, o, d, ts);
    const double perVoxel = glm::length(ray.gd);
    double worst = 0, worstQuad = 0, firstOutside = 0;
    float worstOutside = 0.0f;
    size_t nonzeroOutside = 0;
    for (size_t i = 0; i < ts.size(); ++i) {
        double t = ts[i];
        double rho = ray.density(t), exact = st * rho * std::exp(-st * ray.depth(t));
        if (t < ray.t0 || t > ray.t1) {
            // The trilinear density is nonzero up to half a voxel beyond a uniformgrid box
            // (samples reach n - 1, the box ends at n - 0.5), but tracking never collides there.
            if (pdf[i] != 0.0f) {
                ++nonzeroOutside;
                worstOutside = std::max(worstOutside, pdf[i]);
                if (nonzeroOutside == 1) firstOutside = t;
            }
            continue;
        }
        // The host's double midpoint sum with the kernel's step rule (MEDIUM_PDF_STEP_VOXELS 0.5;
        // this grid has no majorant cells, so the kernel's march is one cell with that rule).
        double t1 = std::min(t, ray.t1);
        int n = std::max(1, (int)std::ceil((t1 - ray.t0) * perVoxel / 0.5));
        double hstep = (t1 - ray.t0) / n, tauMid = 0;
        for (int j = 0; j < n; ++j) tauMid += ray.density(ray.t0 + (j + 0.5) * hstep) * hstep;
        double quadErr = std::abs(std::exp(-st * (tauMid - ray.depth(t))) - 1.0);
        double err = std::abs(pdf[i] / exact - 1.0);
        worst = std::max(worst, err);
        worstQuad = std::max(worstQuad, quadErr);
        EXPECT_LE(err, 2.0 * quadErr + 1e-4) << "t " << t << ": kernel " << pdf[i] << ", exact " << exact;
    }
    EXPECT_EQ(nonzeroOutside, 0u) << "medium_distance_pdf > 0 outside the box [" << ray.t0 << ", " << ray.t1
                                  << "]: first at t " << firstOutside << ", up to " << worstOutside;
    EXPECT_LT(worst, 0.05) << "quadrature error of the midpoint depth up to " << worstQuad;
    std::printf("[ info ] grid medium_distance_pdf: worst relative error %.2e (midpoint rule in double: %.2e)\n", worst, worstQuad);
}

// --- Ratio tracking -------------------------------------------------------------------------------

// A chromatic grid (sigma_t = (1.3, 1.5, 0.6) per unit density) on the whole ray (box entry to
// exit, tau = 3.0, 3.5, 1.4), a sub-interval [ta, tb] that starts inside the box, and the whole
// ray with the coefficients doubled (tau up to 7: every channel's estimate falls below the Russian
// roulette threshold 0.1, so roulette's 1 / q is tested), with the majorant x1, x2 and x4: the mean ratio-tracking
// estimate of each channel equals exp(-sigma_t,c tau) within 4 SE (tau the exact trilinear optical
// depth), and the x1 and x2 means agree within 4 SE of their difference (no trend with the
// majorant). Homogeneous media are exact: exp(-sigma_t L) to 1e-6.
// The chromatic grid, ray and intervals of the transmittance tests (not copyable: `ray` points
// at `base`).
struct TransmittanceSetup {
    struct Interval {
        const char* name;
        float ta, tb;
        float sigmaScale;  // the coefficients' scale
    };
    const glm::vec3 sa{0.3f, 0.6f, 0.1f}, ss{1.0f, 0.9f, 0.5f};
    const glm::dvec3 st = glm::dvec3(sa) + glm::dvec3(ss);
    const HostMedium base = grid(sa, ss);
    const glm::vec3 o{-1.2f, -0.3f, 0.1f}, d = glm::normalize(glm::vec3(1.0f, 0.45f, 0.2f));
    const HostGridRay ray{base, o, d};
    TransmittanceSetup() = default;
    TransmittanceSetup(const TransmittanceSetup&) = delete;
    std::vector<Interval> intervals() const {
        return {{"whole ray", 0.0f, 4.0f, 1.0f},
                {"sub-interval", (float)(0.6 * ray.t0 + 0.4 * ray.t1), (float)(0.2 * ray.t0 + 0.8 * ray.t1), 1.0f},
                {"whole ray, dense", 0.0f, 4.0f, 2.0f}};
    }
};

TEST(MediaSampling, RatioTrackingMatchesExactTransmittance) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t N = 200000;
    const TransmittanceSetup setup;
    const glm::vec3 &sa = setup.sa, &ss = setup.ss, &o = setup.o, &d = setup.d;
    const glm::dvec3& st = setup.st;
    const HostGridRay& ray = setup.ray;
    uint32_t seed = 200;
    for (const TransmittanceSetup::Interval& iv : setup.intervals()) {
        const double tau = (ray.depth(iv.tb) - ray.depth(iv.ta)) * iv.sigmaScale;
        const HostMedium scaled = grid(sa * iv.sigmaScale, ss * iv.sigmaScale);
        glm::dvec3 mean1[2];
        glm::dvec3 se1[2];
        int slot = 0;
        for (float scale : {1.0f, 2.0f, 4.0f}) {
            SCOPED_TRACE(std::string(iv.name) + ", majorant x" + std::to_string(scale));
            HostMedium h = scaled;
            h.m.majorant = scaled.m.majorant * scale;
            std::vector<dev::float4> T = transmittance(ctx, h, o, d, iv.ta, iv.tb, seed++, N);
            for (int c = 0; c < 3; ++c) {
                std::vector<double> x(N);
                size_t bad = 0;
                for (uint32_t k = 0; k < N; ++k) {
                    x[k] = (&T[k].x)[c];
                    bad += !(std::isfinite(x[k]) && x[k] >= 0.0);
                }
                EXPECT_EQ(bad, 0u);
                MeanSe m = meanSe(x);
                double exact = std::exp(-st[c] * tau);
                EXPECT_LT(std::abs(m.mean - exact), 4 * m.se) << "channel " << c << ": " << m.mean << " +- " << m.se << ", exact " << exact
                                                               << " (tau " << st[c] * tau << ")";
                if (slot < 2) {
                    mean1[slot][c] = m.mean;
                    se1[slot][c] = m.se;
                }
            }
            ++slot;
        }
        for (int c = 0; c < 3; ++c) {
            double diff = mean1[1][c] - mean1[0][c], se = std::sqrt(se1[0][c] * se1[0][c] + se1[1][c] * se1[1][c]);
            EXPECT_LT(std::abs(diff), 4 * se) << iv.name << " channel " << c << ": majorant x2 minus x1 = " << diff;
        }
    }
    HostMedium hom = homogeneous(sa, ss);
    std::vector<dev::float4> T = transmittance(ctx, hom, o, d, 0.5f, 2.0f, 1u, 64);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR((&T[7].x)[c], std::exp(-st[c] * 1.5), 1e-6);
}

// --- Unbiased ray march -----------------------------------------------------------------------------

// The unbiased ray march (TRANSMITTANCE_SERIES) on RatioTrackingMatchesExactTransmittance's
// chromatic grid and intervals, plus the coefficients x6 (tau up to 21: the pivot's Russian
// roulette, and terms s (c - X) of order one): each channel's mean within 4 SE of exp(-sigma_t,c
// tau), every estimate finite. Its point: on the whole ray its standard deviation is under a
// fifth of ratio tracking's (measured 0.02x-0.1x). Homogeneous media are exact.
TEST(MediaSampling, UnbiasedMarchMatchesExactTransmittance) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t N = 200000;
    const TransmittanceSetup setup;
    const glm::vec3 &sa = setup.sa, &ss = setup.ss, &o = setup.o, &d = setup.d;
    const glm::dvec3& st = setup.st;
    const HostGridRay& ray = setup.ray;
    std::vector<TransmittanceSetup::Interval> intervals = setup.intervals();
    intervals.push_back({"whole ray, very dense", 0.0f, 4.0f, 6.0f});
    uint32_t seed = 900;
    for (const TransmittanceSetup::Interval& iv : intervals) {
        SCOPED_TRACE(iv.name);
        const double tau = (ray.depth(iv.tb) - ray.depth(iv.ta)) * iv.sigmaScale;
        const HostMedium h = grid(sa * iv.sigmaScale, ss * iv.sigmaScale);
        std::vector<dev::float4> T = transmittance(ctx, h, o, d, iv.ta, iv.tb, seed++, N, TRANSMITTANCE_SERIES);
        std::vector<dev::float4> R = transmittance(ctx, h, o, d, iv.ta, iv.tb, seed++, N);
        for (int c = 0; c < 3; ++c) {
            std::vector<double> x(N), r(N);
            size_t bad = 0;
            for (uint32_t k = 0; k < N; ++k) {
                x[k] = (&T[k].x)[c];
                r[k] = (&R[k].x)[c];
                bad += !std::isfinite(x[k]);
            }
            EXPECT_EQ(bad, 0u);
            MeanSe m = meanSe(x), mr = meanSe(r);
            double exact = std::exp(-st[c] * tau);
            EXPECT_LT(std::abs(m.mean - exact), 4 * m.se) << "channel " << c << ": " << m.mean << " +- " << m.se << ", exact "
                                                           << exact << " (tau " << st[c] * tau << ")";
            if (iv.sigmaScale == 1.0f && iv.ta == 0.0f)
                EXPECT_LT(m.se, 0.2 * mr.se) << "channel " << c << ": no less noisy than ratio tracking";
            std::printf("[ info ] %s, channel %d: SD %.3g (ratio tracking %.3g), exact %.4g\n", iv.name, c,
                        m.se * std::sqrt((double)N), mr.se * std::sqrt((double)N), exact);
        }
    }
    HostMedium hom = homogeneous(sa, ss);
    std::vector<dev::float4> T = transmittance(ctx, hom, o, d, 0.5f, 2.0f, 1u, 64, TRANSMITTANCE_SERIES);
    for (const dev::float4& t : T)
        for (int c = 0; c < 3; ++c) EXPECT_NEAR((&t.x)[c], std::exp(-st[c] * 1.5), 1e-6);
}

// Where the march's samples can miss the density: an 8^3 grid, empty for x <= 3 and 1 from x = 4
// on (the trilinear density rises from 0 to 1 over [3, 4]), majorant cells of 4 voxels, identity
// transform. The ray along x at y = z = 3.5 over [-0.5, 3.5] (one cell) meets density only on
// (3, 3.5], D = 1/8; the march's six steps of 2/3 voxel (majorant depth 5.2 over the cell) miss
// it for a quarter of their offsets. The mean
// must still be exp(-sigma_t D) within 4 SE (a pivot of 0 read as "no density" was 3-4% too
// bright); and a segment with no density on the way is exactly 1.
TEST(MediaSampling, UnbiasedMarchWhereItsSamplesMissTheDensity) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t N = 200000;
    HostMedium h = unitVoxelGrid8(glm::vec3(0.2f, 0.4f, 0.1f), glm::vec3(0.8f, 0.9f, 0.3f));
    for (int z = 0; z < 8; ++z)
        for (int y = 0; y < 8; ++y)
            for (int x = 4; x < 8; ++x) h.density[(z * 8 + y) * 8 + x] = 1.0f;
    const float stMax = 1.3f;  // the largest sigma_t channel, times the largest density (1)
    h.m.majorant = std::nextafter(stMax, INFINITY);
    // Cells of 4 voxels over [-0.5, 7.5]: 2 per axis; every cell reads a sample at x >= 4.
    addMajorantCells(h, std::vector<float>(8, h.m.majorant));
    const glm::vec3 o(-0.5f, 3.5f, 3.5f), d(1.0f, 0.0f, 0.0f);
    const double D = 0.125, stc[3] = {1.0, 1.3, 0.4};
    std::vector<dev::float4> T = transmittance(ctx, h, o, d, 0.0f, 4.0f, 31u, N, TRANSMITTANCE_SERIES);
    for (int c = 0; c < 3; ++c) {
        std::vector<double> x(N);
        for (uint32_t k = 0; k < N; ++k) x[k] = (&T[k].x)[c];
        MeanSe m = meanSe(x);
        double exact = std::exp(-stc[c] * D);
        EXPECT_LT(std::abs(m.mean - exact), 4 * m.se + 1e-6) << "channel " << c << ": " << m.mean << " +- " << m.se
                                                              << ", exact " << exact;
    }
    // x in [-0.5, 2.9]: a non-empty cell, but no density on the way: exactly 1.
    std::vector<dev::float4> E = transmittance(ctx, h, o, d, 0.0f, 3.4f, 32u, 4096, TRANSMITTANCE_SERIES);
    for (const dev::float4& t : E) ASSERT_EQ(t.x, 1.0f);

    // The MIS distance pdf through the majorant cells against the exact collision density
    // mean(sigma_t) rho(x) exp(-mean(sigma_t) D(x)) along the same ray (rho = 0, x - 3, 1, 8 - x
    // on x < 3, [3, 4], [4, 7], [7, 7.5]): 0 where rho is, else within 5%. The midpoint sum of a
    // piecewise linear density errs only in steps holding a kink, by at most h^2 / 8 per unit
    // change of slope (h <= 1/2 voxel): 0.03 in D per kink, 3% of the pdf for mean sigma_t 0.9.
    const double stMean = (1.0 + 1.3 + 0.4) / 3.0;
    auto rhoAt = [](double x) { return x <= 3 ? 0.0 : x <= 4 ? x - 3 : x <= 7 ? 1.0 : 8 - x; };
    auto depthTo = [](double x) {
        return x <= 3 ? 0.0 : x <= 4 ? 0.5 * (x - 3) * (x - 3) : x <= 7 ? 0.5 + (x - 4) : 3.5 + (x - 7) - 0.5 * (x - 7) * (x - 7);
    };
    std::vector<float> ts;
    for (int i = 0; i <= 70; ++i) ts.push_back(0.05f + 0.11f * i);  // x from -0.45 to 7.25
    std::vector<float> pdf = distancePdf(ctx, h, o, d, ts);
    double worst = 0;
    for (size_t i = 0; i < ts.size(); ++i) {
        double x = -0.5 + ts[i], rho = rhoAt(x);
        double exact = stMean * rho * std::exp(-stMean * depthTo(x));
        if (rho == 0.0) EXPECT_EQ(pdf[i], 0.0f) << "x " << x;
        else EXPECT_NEAR(pdf[i], exact, 0.05 * exact) << "x " << x;
        if (rho > 0.0) worst = std::max(worst, std::abs(pdf[i] / exact - 1.0));
    }
    std::printf("[ info ] distance pdf through majorant cells: worst relative error %.2e\n", worst);
}

}  // namespace
}  // namespace kettle
