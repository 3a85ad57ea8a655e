// The double-precision single-scattering references (src/host/reference/media_reference.h)
// against independent evaluations written here from the definitions: the phase function's
// normalisation by a 2D quadrature, the point light against 1e6-point composite Simpson rules in
// t, the closed σt → 0 limit and its symmetries, the triangle against a brute-force Monte Carlo,
// the closed-form solid angle (σt = 0, isotropic), a Richardson-extrapolated sum of point lights
// over a subdivision, and the small-triangle limit. No device needed.
#include "reference/media_reference.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <random>
#include <vector>

namespace kettle::reference {
namespace {

constexpr double kPi = 3.14159265358979323846;

double relErr(double got, double want) { return std::fabs(got - want) / std::fabs(want); }
// Relative difference that takes two zeros as equal.
double relDiff(double a, double b) {
    const double m = std::max(std::fabs(a), std::fabs(b));
    return m == 0 ? 0 : std::fabs(a - b) / m;
}

Vec3d sub(const Vec3d& a, const Vec3d& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3d add(const Vec3d& a, const Vec3d& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec3d mul(const Vec3d& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot(const Vec3d& a, const Vec3d& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3d cross(const Vec3d& a, const Vec3d& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double len(const Vec3d& a) { return std::sqrt(dot(a, a)); }
Vec3d unit(const Vec3d& a) { return mul(a, 1 / len(a)); }

// The phase function literally as the header states it.
double hgLiteral(double mu, double g) { return (1 - g * g) / (4 * kPi * std::pow(1 + g * g - 2 * g * mu, 1.5)); }

// Composite Simpson with n (even) intervals.
double simpson(const std::function<double(double)>& f, double a, double b, int n) {
    const double h = (b - a) / n;
    double s = f(a) + f(b);
    for (int i = 1; i < n; ++i) s += (i & 1 ? 4 : 2) * f(a + i * h);
    return s * h / 3;
}

// The point-light integrand in t, from the definition.
double pointIntegrand(const PointLightSetup& s, double t) {
    const Vec3d w = unit(s.w);
    const Vec3d x = add(s.o, mul(w, t));
    const Vec3d d = sub(x, s.c);
    const double r = len(d);
    const double mu = dot(mul(d, 1 / r), mul(w, -1));
    double I = s.I;
    if (len(s.cosineAxis) > 0) I *= std::max(0.0, dot(unit(s.cosineAxis), mul(d, 1 / r)));
    return std::exp(-s.sigma_t * t) * s.sigma_s * hgLiteral(mu, s.g) * I * std::exp(-s.sigma_t * r) / (r * r);
}
double pointSimpson(const PointLightSetup& s, int n = 1000000) {
    return simpson([&](double t) { return pointIntegrand(s, t); }, 0, s.L, n);
}

// A light at offset Delta along the ray and distance D from it, towards the unit vector perp.
Vec3d lightAt(const Vec3d& o, const Vec3d& w, double Delta, double D, const Vec3d& perp) {
    return add(add(o, mul(unit(w), Delta)), mul(perp, D));
}
// A unit vector perpendicular to w.
Vec3d perpendicular(const Vec3d& w, const Vec3d& hint) {
    const Vec3d u = unit(w);
    return unit(sub(hint, mul(u, dot(hint, u))));
}

PointLightSetup pointSetup(double Delta, double D, double sigmaT, double g) {
    PointLightSetup s;
    s.o = {0.1, -0.2, 0.3};
    s.w = unit(Vec3d{1, 2, -0.5});
    s.L = 3;
    s.c = lightAt(s.o, s.w, Delta, D, perpendicular(s.w, {0, 0, 1}));
    s.I = 2.5;
    s.sigma_s = 0.7 * sigmaT + 0.01;
    s.sigma_t = sigmaT;
    s.g = g;
    return s;
}

// Δ and D of a setup, recomputed from its coordinates (a light placed at distance D lands there
// only to within rounding, which matters at D = 1e-8).
void deltaD(const PointLightSetup& s, double* Delta, double* D) {
    const Vec3d w = unit(s.w), co = sub(s.c, s.o);
    *Delta = dot(co, w);
    *D = len(sub(co, mul(w, *Delta)));
}

// θd of the segment at the light (the design note's robust form).
double subtendedAngle(double Delta, double D, double L) {
    const double xa = -Delta, xb = L - Delta;
    return std::atan2(D * L, D * D + xa * xb);
}

TEST(MediaReference, HenyeyGreensteinIntegratesToOne) {
    // ∫ hg(dot(ω, axis)) dω over the sphere in (θ, φ) about a tilted pole, so the integrand depends
    // on both angles: Simpson in θ (2000), the periodic trapezoid in φ (2000).
    const Vec3d axis = unit(Vec3d{std::sin(0.7) * std::cos(1.1), std::sin(0.7) * std::sin(1.1), std::cos(0.7)});
    for (double g : {0.0, 0.3, -0.5, 0.8, -0.9, 0.95}) {
        const int nTheta = 2000, nPhi = 2000;
        auto ring = [&](double th) {
            const double st = std::sin(th), ct = std::cos(th);
            double s = 0;
            for (int j = 0; j < nPhi; ++j) {
                const double ph = 2 * kPi * j / nPhi;
                s += henyeyGreenstein(st * std::cos(ph) * axis[0] + st * std::sin(ph) * axis[1] + ct * axis[2], g);
            }
            return s * (2 * kPi / nPhi) * st;
        };
        const double total = simpson(ring, 0, kPi, nTheta);
        EXPECT_NEAR(total, 1.0, 1e-7) << "g = " << g;
    }
    // The formula and its orientation: g > 0 peaks at mu = 1.
    for (double g : {-0.7, 0.0, 0.4, 0.99})
        for (double mu : {-1.0, -0.3, 0.0, 0.5, 1.0}) EXPECT_NEAR(henyeyGreenstein(mu, g), hgLiteral(mu, g), 1e-12 * hgLiteral(mu, g));
    EXPECT_GT(henyeyGreenstein(1, 0.8), henyeyGreenstein(-1, 0.8));
    EXPECT_TRUE(std::isnan(henyeyGreenstein(0.2, 1.0)));
}

TEST(MediaReference, PointLightTransparentLimit) {
    // sigma_t = 0, isotropic: L = sigma_s I θd / (4 π D), θd the angle the segment subtends.
    struct Case { double Delta, D; };
    for (const Case& c : {Case{1.2, 0.4}, Case{-0.3, 0.05}, Case{3.5, 0.2}, Case{5.0, 1e-4}, Case{1.5, 1e-7},
                          Case{-40.0, 3.0}, Case{0.0, 2.0}}) {
        PointLightSetup s = pointSetup(c.Delta, c.D, 0.0, 0.0);
        s.sigma_s = 0.3;
        double Delta, D;
        deltaD(s, &Delta, &D);
        const double want = s.sigma_s * s.I * subtendedAngle(Delta, D, s.L) / (4 * kPi * D);
        EXPECT_LT(relErr(singleScatterPointLight(s), want), 1e-12) << c.Delta << " " << c.D;
        // sigma_t -> 0: the correction is first order in sigma_t times the distances involved.
        s.sigma_t = 1e-9;
        EXPECT_LT(relErr(singleScatterPointLight(s), want), 1e-7) << c.Delta << " " << c.D;
    }
}

TEST(MediaReference, PointLightMatchesSimpson) {
    struct Geometry { double Delta, D; };
    // Inside the segment (θ route); just off its start (θ route); well beyond its end (t route).
    const Geometry geoms[] = {{1.2, 0.4}, {-0.2, 0.5}, {5.0, 0.5}};
    int cases = 0;
    for (int gi = 0; gi < 3; ++gi)
        for (double sigmaT : {0.01, 0.5, 5.0})
            for (double g : {0.0, 0.8, -0.5}) {
                if (gi > 0 && g != 0.8 && sigmaT != 0.5) continue;  // the full grid on the first geometry
                const PointLightSetup s = pointSetup(geoms[gi].Delta, geoms[gi].D, sigmaT, g);
                const double got = singleScatterPointLight(s), want = pointSimpson(s);
                EXPECT_LT(relErr(got, want), 1e-10) << "Delta " << geoms[gi].Delta << " sigma_t " << sigmaT << " g " << g;
                ++cases;
            }
    EXPECT_EQ(cases, 9 + 5 + 5);
}

TEST(MediaReference, PointLightCosineLobeMatchesSimpson) {
    // A one-sided cosine lobe whose zero crosses the segment (a kink in the integrand).
    PointLightSetup s = pointSetup(1.0, 0.6, 0.5, 0.3);
    s.cosineAxis = add(mul(unit(s.w), 1.0), mul(perpendicular(s.w, {0, 0, 1}), -0.4));
    const double got = singleScatterPointLight(s);
    EXPECT_GT(got, 0);
    EXPECT_LT(relErr(got, pointSimpson(s, 2000000)), 1e-10);
    // The lobe never reaches a segment behind it.
    s.cosineAxis = mul(perpendicular(s.w, {0, 0, 1}), 1.0);  // faces away from the ray (light at +D perp)
    EXPECT_EQ(singleScatterPointLight(s), 0.0);
}

TEST(MediaReference, PointLightNearlyOnTheRayOffTheSegment) {
    for (double g : {0.0, 0.8}) {
        for (double Delta : {3.5, -0.5}) {  // beyond the end, before the start
            PointLightSetup s = pointSetup(Delta, 1e-6, 0.5, g);
            const double near = singleScatterPointLight(s);
            EXPECT_LT(relErr(near, pointSimpson(s)), 1e-10) << g << " " << Delta;
            // On the line (D = 0 to rounding) it is finite and differs by O(D²) only: the phase
            // moves by ~3 g (1 - mu) / (1 - g)² with 1 - mu ~ D² / (2 dist²), 2e-10 at most here.
            s.c = add(s.o, mul(unit(s.w), Delta));
            const double on = singleScatterPointLight(s);
            EXPECT_TRUE(std::isfinite(on));
            EXPECT_LT(relErr(on, near), 1e-9);
            EXPECT_LT(relErr(on, pointSimpson(s, 200000)), 1e-10);
        }
    }
    // Either side of where the θ form hands over to the t form (distance to the segment = D).
    for (double g : {0.0, -0.5, 0.9}) {
        const double dist = 0.7, L = 3;
        for (double f : {1 - 1e-9, 1 + 1e-9}) {
            const PointLightSetup a = pointSetup(L + dist, dist * f, 0.5, g);
            EXPECT_LT(relErr(singleScatterPointLight(a), pointSimpson(a, 200000)), 1e-11) << g << " " << f;
        }
    }
}

TEST(MediaReference, PointLightSymmetries) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> U(-1, 1);
    int nonzero = 0;
    for (int k = 0; k < 8; ++k) {
        PointLightSetup s;
        s.o = {U(rng), U(rng), U(rng)};
        s.w = unit(Vec3d{U(rng), U(rng), U(rng)});
        s.L = 2 + U(rng);
        s.c = {2 * U(rng), 2 * U(rng), 2 * U(rng)};
        s.sigma_s = 0.4;
        s.sigma_t = 0.9;
        s.g = 0.6 * U(rng);
        if (k & 1) s.cosineAxis = {U(rng), U(rng), U(rng)};
        const double v = singleScatterPointLight(s);
        // Mirror the light (and its lobe) through the ray's line: the same value.
        const Vec3d foot = add(s.o, mul(s.w, dot(sub(s.c, s.o), s.w)));
        PointLightSetup m = s;
        m.c = sub(mul(foot, 2), s.c);
        m.cosineAxis = sub(mul(s.w, 2 * dot(s.cosineAxis, s.w)), s.cosineAxis);
        EXPECT_LT(relDiff(singleScatterPointLight(m), v), 1e-12) << k;
        // And against the definition.
        EXPECT_LT(relDiff(v, pointSimpson(s, 200000)), 1e-9) << k;
        if (v > 0) ++nonzero;
    }
    EXPECT_GE(nonzero, 6);
    // No extinction and an isotropic phase: reversing the ray changes nothing.
    PointLightSetup s = pointSetup(0.8, 0.3, 0.0, 0.0);
    s.sigma_s = 0.5;
    PointLightSetup r = s;
    r.o = add(s.o, mul(s.w, s.L));
    r.w = mul(s.w, -1);
    EXPECT_LT(relErr(singleScatterPointLight(r), singleScatterPointLight(s)), 1e-12);
}

TEST(MediaReference, PointLightOnTheSegmentDiverges) {
    for (double Delta : {1.3, 0.0, 3.0}) {  // inside and at both ends
        PointLightSetup s = pointSetup(0, 0, 0.5, 0.3);
        s.c = add(s.o, mul(s.w, Delta));
        const double v = singleScatterPointLight(s);
        EXPECT_TRUE(std::isinf(v) && v > 0) << Delta;
    }
    // Just off the ray it is finite and follows 1 / D.
    PointLightSetup s = pointSetup(1.3, 1e-8, 0.0, 0.0);
    s.sigma_s = 1;
    double Delta, D;
    deltaD(s, &Delta, &D);
    const double want = s.I * subtendedAngle(Delta, D, s.L) / (4 * kPi * D);
    EXPECT_LT(relErr(singleScatterPointLight(s), want), 1e-12);
}

TEST(MediaReference, InvalidInputIsNaN) {
    PointLightSetup s = pointSetup(1, 1, 0.5, 0.2);
    PointLightSetup bad = s;
    bad.g = 1;
    EXPECT_TRUE(std::isnan(singleScatterPointLight(bad)));
    bad = s;
    bad.L = -1;
    EXPECT_TRUE(std::isnan(singleScatterPointLight(bad)));
    bad = s;
    bad.w = {0, 0, 0};
    EXPECT_TRUE(std::isnan(singleScatterPointLight(bad)));
    bad = s;
    bad.sigma_t = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(std::isnan(singleScatterPointLight(bad)));
    TriangleLightSetup t;
    t.sigma_s = -1;
    EXPECT_TRUE(std::isnan(singleScatterTriangleLight(t)));
    t.sigma_s = 1;
    t.p2 = t.p1;  // degenerate: no area, no light
    EXPECT_EQ(singleScatterTriangleLight(t), 0.0);
}

// --- triangle ---------------------------------------------------------------------------------

TriangleLightSetup triangleSetup() {
    TriangleLightSetup s;
    s.o = {-1.0, 0.2, 0.5};
    s.w = unit(Vec3d{1.0, 0.1, 0.35});
    s.L = 3;
    s.p0 = {0.3, -0.4, 1.6};
    s.p1 = {1.2, -0.2, 1.9};
    s.p2 = {0.6, 0.5, 2.1};
    s.Le = 3;
    s.sigma_s = 0.4;
    s.sigma_t = 0.6;
    s.g = 0.5;
    return s;
}
Vec3d triNormal(const TriangleLightSetup& s) { return cross(sub(s.p1, s.p0), sub(s.p2, s.p0)); }
double triArea(const TriangleLightSetup& s) { return 0.5 * len(triNormal(s)); }

// The triangle integrand at (t, y), from the definition.
double triangleIntegrand(const TriangleLightSetup& s, double t, const Vec3d& y) {
    const Vec3d w = unit(s.w), x = add(s.o, mul(w, t)), d = sub(x, y);
    const double r = len(d);
    double c = dot(unit(triNormal(s)), mul(d, 1 / r));
    c = s.twoSided ? std::fabs(c) : std::max(0.0, c);
    const double mu = dot(mul(d, 1 / r), mul(w, -1));
    return std::exp(-s.sigma_t * t) * s.sigma_s * hgLiteral(mu, s.g) * s.Le * std::exp(-s.sigma_t * r) * c / (r * r);
}

// Point lights with cosine lobes at the centroids of the n² sub-triangles of a uniform
// subdivision (the centroid rule over the light, O(1/n²)).
double subdividedPointLights(const TriangleLightSetup& s, int n) {
    PointLightSetup p;
    p.o = s.o;
    p.w = s.w;
    p.L = s.L;
    p.sigma_s = s.sigma_s;
    p.sigma_t = s.sigma_t;
    p.g = s.g;
    p.cosineAxis = unit(triNormal(s));
    p.I = s.Le * triArea(s) / (double(n) * n);
    const Vec3d e1 = mul(sub(s.p1, s.p0), 1.0 / n), e2 = mul(sub(s.p2, s.p0), 1.0 / n);
    double sum = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; i + j < n; ++j) {
            const Vec3d base = add(s.p0, add(mul(e1, i), mul(e2, j)));
            p.c = add(base, mul(add(e1, e2), 1.0 / 3));  // upward sub-triangle
            sum += singleScatterPointLight(p, 1e-12);
            if (i + j + 1 < n) {  // downward one: vertices base+e1, base+e2, base+e1+e2
                p.c = add(base, mul(add(e1, e2), 2.0 / 3));
                sum += singleScatterPointLight(p, 1e-12);
            }
        }
    return sum;
}

TEST(MediaReference, TriangleMatchesSubdividedPointLights) {
    for (double g : {0.0, 0.7}) {
        TriangleLightSetup s = triangleSetup();
        std::swap(s.p1, s.p2);  // face the ray
        s.g = g;
        std::int64_t evals = 0;
        const double tri = singleScatterTriangleLight(s, 1e-8, &evals);
        const double s16 = subdividedPointLights(s, 16), s32 = subdividedPointLights(s, 32),
                     s64 = subdividedPointLights(s, 64);
        // The centroid rule's error runs in even powers of 1/n: successive differences fall by 4,
        // and two Richardson steps remove the 1/n² and 1/n⁴ terms.
        const double ratio = (s16 - s32) / (s32 - s64);
        EXPECT_NEAR(ratio, 4.0, 0.1) << g;
        const double r1a = (4 * s32 - s16) / 3, r1b = (4 * s64 - s32) / 3, rich = (16 * r1b - r1a) / 15;
        std::printf("g %.1f: triangle %.13g (%lld evals), centroid rule n=64 %.13g, Richardson %.13g, rel %.2e\n", g, tri,
                    static_cast<long long>(evals), s64, rich, relErr(tri, rich));
        EXPECT_LT(relErr(tri, rich), 1e-9) << g;
        EXPECT_GT(relErr(tri, r1a), 1e-8) << g;  // the test can tell even one step's residual apart
    }
}

// Solid angle of the triangle seen from x (Van Oosterom & Strackee) and its sign: > 0 when x is
// on the emitting side.
double solidAngle(const TriangleLightSetup& s, const Vec3d& x, double* side) {
    const Vec3d a = sub(s.p0, x), b = sub(s.p1, x), c = sub(s.p2, x);
    const double la = len(a), lb = len(b), lc = len(c);
    const double num = dot(a, cross(b, c));
    const double den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
    *side = -num;  // det(p_i - x) = n·(p0 - x)
    return 2 * std::atan2(std::fabs(num), den);
}

TEST(MediaReference, TriangleSolidAngleClosedForm) {
    // sigma_t = 0, g = 0: the inner integral is Le Ω(x) / (4π), Ω in closed form; the ray crosses
    // the light's plane inside the triangle (one-sided: a jump there, two-sided: a kink).
    TriangleLightSetup s = triangleSetup();
    s.sigma_t = 0;
    s.g = 0;
    const Vec3d centroid = mul(add(add(s.p0, s.p1), s.p2), 1.0 / 3);
    const Vec3d edgeMid = mul(add(s.p0, s.p1), 0.5);
    // Through the light off-centre; through its plane 0.01 outside an edge.
    for (const Vec3d& hit : {add(mul(centroid, 0.6), mul(s.p1, 0.4)), add(mul(edgeMid, 1.01), mul(centroid, -0.01))}) {
    s.o = {-0.4, 0.9, -0.2};
    s.w = unit(sub(hit, s.o));
    s.L = len(sub(hit, s.o)) * 1.8;
    const Vec3d n = unit(triNormal(s));
    const double tc = dot(sub(s.p0, s.o), n) / dot(s.w, n);
    for (bool twoSided : {false, true}) {
        s.twoSided = twoSided;
        auto f = [&](double t) {
            double side;
            return s.sigma_s * s.Le * solidAngle(s, add(s.o, mul(s.w, t)), &side) / (4 * kPi);
        };
        // Each piece on its own (the emitting one only, for one-sided), decided at its middle.
        double want = 0, side;
        solidAngle(s, add(s.o, mul(s.w, 0.5 * tc)), &side);
        if (twoSided || side > 0) want += simpson(f, 0, tc, 100000);
        solidAngle(s, add(s.o, mul(s.w, 0.5 * (tc + s.L))), &side);
        if (twoSided || side > 0) want += simpson(f, tc, s.L, 100000);
        EXPECT_LT(relErr(singleScatterTriangleLight(s), want), 1e-8) << twoSided;
    }
    // Each side separately: the one-sided light and the flipped one add up to the two-sided one.
    s.twoSided = false;
    const double front = singleScatterTriangleLight(s);
    TriangleLightSetup flipped = s;
    std::swap(flipped.p1, flipped.p2);
    const double back = singleScatterTriangleLight(flipped);
    s.twoSided = true;
    EXPECT_GT(front, 0);
    EXPECT_GT(back, 0);
    EXPECT_LT(relErr(front + back, singleScatterTriangleLight(s)), 1e-8);
    }
}

TEST(MediaReference, TriangleBackSideOneSidedVsTwoSided) {
    TriangleLightSetup s = triangleSetup();  // the ray runs below the light: on its back side
    const Vec3d n = unit(triNormal(s));
    ASSERT_LT(dot(sub(s.o, s.p0), n), 0);
    ASSERT_LT(dot(sub(add(s.o, mul(s.w, s.L)), s.p0), n), 0);
    EXPECT_EQ(singleScatterTriangleLight(s), 0.0);
    s.twoSided = true;
    const double two = singleScatterTriangleLight(s);
    EXPECT_GT(two, 0);
    // = the one-sided light seen from the mirror image of the ray in the light's plane
    TriangleLightSetup m = s;
    m.twoSided = false;
    m.o = sub(s.o, mul(n, 2 * dot(sub(s.o, s.p0), n)));
    m.w = sub(s.w, mul(n, 2 * dot(s.w, n)));
    EXPECT_LT(relErr(singleScatterTriangleLight(m), two), 1e-8);
    // = the one-sided light with its winding reversed
    TriangleLightSetup f = s;
    f.twoSided = false;
    std::swap(f.p1, f.p2);
    EXPECT_LT(relErr(singleScatterTriangleLight(f), two), 1e-8);
}

TEST(MediaReference, TriangleMatchesMonteCarlo) {
    TriangleLightSetup s = triangleSetup();
    s.g = 0.8;  // the light ahead of the ray's end: forward scattering toward the camera
    s.o = {-1.5, -1.0, 3.0};
    s.w = unit(Vec3d{1.0, 0.4, -0.45});
    s.L = 1.6;
    const double want = singleScatterTriangleLight(s);
    const Vec3d e1 = sub(s.p1, s.p0), e2 = sub(s.p2, s.p0);
    const double area = triArea(s);
    std::mt19937_64 rng(12345);
    std::uniform_real_distribution<double> U(0, 1);
    const int N = 2000000;
    double sum = 0, sum2 = 0;
    for (int i = 0; i < N; ++i) {
        const double t = s.L * U(rng);
        const double su = std::sqrt(U(rng)), v = U(rng);
        const Vec3d y = add(s.p0, add(mul(e1, su * (1 - v)), mul(e2, su * v)));
        const double est = s.L * area * triangleIntegrand(s, t, y);
        sum += est;
        sum2 += est * est;
    }
    const double mean = sum / N, se = std::sqrt((sum2 / N - mean * mean) / N);
    std::printf("Monte Carlo %.8g +- %.2g (%.2e relative), quadrature %.10g, %.2f standard errors\n", mean, se, se / mean,
                want, (want - mean) / se);
    EXPECT_LT(se / mean, 3e-3);  // enough power to see a wrong normalisation or phase convention
    EXPECT_LT(std::fabs(want - mean), 4 * se);
}

TEST(MediaReference, TinyTriangleMatchesCosinePointLight) {
    // A triangle of size s at distance ~d from the ray against a point light at its centroid with
    // I = Le A and the cosine lobe about its normal. The centroid rule's first-order term
    // vanishes, so the relative difference is O((s/d)²); bound used here: 2 (s/d)² with s the
    // largest vertex-centroid distance and d the smallest distance from the segment to the light.
    double diffs[2];
    int k = 0;
    for (double size : {2e-2, 2e-3}) {
        TriangleLightSetup s;
        s.o = {0, 0, 0};
        s.w = unit(Vec3d{1, 0.2, 0.1});
        s.L = 2;
        const Vec3d c = {1.5, 1.2, 1.4};
        const Vec3d a = unit(Vec3d{0.3, -1, -0.6}), b = unit(cross(a, Vec3d{1, 0, 0}));
        s.p0 = add(c, mul(a, size));
        s.p1 = add(c, mul(add(mul(a, -0.5), mul(b, 0.8)), size));
        s.p2 = add(c, mul(add(mul(a, -0.5), mul(b, -0.9)), size));
        const Vec3d n = unit(triNormal(s));
        if (dot(sub(s.o, c), n) < 0) std::swap(s.p1, s.p2);  // face the ray
        s.Le = 1;
        s.sigma_s = 0.5;
        s.sigma_t = 0.8;
        s.g = 0.6;
        PointLightSetup p;
        p.o = s.o;
        p.w = s.w;
        p.L = s.L;
        p.sigma_s = s.sigma_s;
        p.sigma_t = s.sigma_t;
        p.g = s.g;
        p.c = mul(add(add(s.p0, s.p1), s.p2), 1.0 / 3);
        p.I = s.Le * triArea(s);
        p.cosineAxis = unit(triNormal(s));
        const double tri = singleScatterTriangleLight(s, 1e-10), pt = singleScatterPointLight(p);
        double smax = 0;
        for (const Vec3d& q : {s.p0, s.p1, s.p2}) smax = std::max(smax, len(sub(q, p.c)));
        double dmin = 1e300;  // distance from the segment to the centroid (the light is far)
        const double tp = std::clamp(dot(sub(p.c, s.o), s.w), 0.0, s.L);
        dmin = len(sub(p.c, add(s.o, mul(s.w, tp))));
        diffs[k] = relErr(tri, pt);
        const double bound = 2 * (smax / dmin) * (smax / dmin);
        std::printf("size %.0e: triangle %.12g point %.12g rel diff %.3e bound %.3e\n", size, tri, pt, diffs[k], bound);
        EXPECT_LT(diffs[k], bound) << size;
        ++k;
    }
    // Second order: ten times smaller, a hundred times closer.
    EXPECT_GT(diffs[0] / diffs[1], 70.0);
    EXPECT_LT(diffs[0] / diffs[1], 130.0);
}

}  // namespace
}  // namespace kettle::reference
