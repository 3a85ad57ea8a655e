// Double-precision single-scattering references for homogeneous media; conventions and API in
// media_reference.h.
//
// Point light. With Δ = (c - o)·w, P = c - o - Δ w (the perpendicular from the ray's line to
// the light), D = |P| and u = t - Δ, the light travels along x - c = u w - P, r² = u² + D², and
//     mu = dot(normalize(x - c), -w) = -u / r.
// The substitution u = D tan θ turns dt / r² into dθ / D, so on a segment that passes the light
// closely the integrand is bounded and smooth:
//     L_ss = (sigma_s I / D) ∫_{θa}^{θb} hg(-sin θ) a(θ) exp(-sigma_t (t + r)) dθ,
// θa = atan2(-Δ, D), θb = atan2(L - Δ, D), t = Δ + D tan θ, r = D sec θ, a the cosine factor.
// (t + r is a sum of non-negative terms: no overflow from e^{-σt Δ} e^{-σt D(tan+sec)}.)
// Far off the segment (distance to the segment > D) θ crowds against ±π/2, where double has
// only absolute resolution, so the t form is integrated instead; it is smooth there on the scale
// of the distance. 1 - mu and 1 + mu are formed without cancellation: for u < 0,
// 1 - mu = (r + u) / r = D² / (r (r - u)), and symmetrically for u > 0.
//
// Triangle. cos θ_y dA / r² is the solid angle element at x, so the inner integral is
//     S(x) = ∫_{Ω(tri)} hg(mu(ω)) e^{-sigma_t r(ω)} dω,
// bounded by 4π max hg. Around the foot point p of x on the light's plane (x = p + h n̂; on a
// one-sided light h <= 0 gives 0, and cos θ_y = |h| / r for every point of the plane), a
// direction is (φ, α): azimuth φ in the plane, polar angle α from -sign(h) n̂, dω = sin α dα dφ,
// and the ray from p along φ meets the triangle in [ρ1(φ), ρ2(φ)] (clipping against the three
// edges), i.e. α in [atan(ρ1 / |h|), atan(ρ2 / |h|)]. φ spans the full circle with breakpoints
// at the vertices when p is inside, otherwise the wedge of the vertex directions (< π). The α
// interval is parametrised by its offset from α1 with the width from the atan2 difference
// identity and cos/sin by angle addition, so it keeps its relative precision as x nears the
// plane (α → π/2). The t integral is clipped to the emitting half-space; the breakpoint where
// the ray crosses the plane catches the jump (one-sided) or kink of S there.
#include "reference/gauss_kronrod.h"
#include "reference/media_reference.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace kettle::reference {
namespace {

constexpr double kPi = 3.14159265358979323846;
const double kNaN = std::numeric_limits<double>::quiet_NaN();
const double kInf = std::numeric_limits<double>::infinity();

// --- small vector helpers --------------------------------------------------------------------

Vec3d sub(const Vec3d& a, const Vec3d& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3d add(const Vec3d& a, const Vec3d& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Vec3d scale(const Vec3d& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot(const Vec3d& a, const Vec3d& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3d cross(const Vec3d& a, const Vec3d& b) {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Vec3d& a) { return std::hypot(a[0], a[1], a[2]); }
bool finite3(const Vec3d& a) { return std::isfinite(a[0]) && std::isfinite(a[1]) && std::isfinite(a[2]); }

// hg from om = 1 - mu and op = 1 + mu: 1 + g² - 2 g mu = (1 - g)² + 2 g om = (1 + g)² - 2 g op,
// the form whose second term is non-negative.
double hgOmOp(double om, double op, double g) {
    const double q = g >= 0 ? (1 - g) * (1 - g) + 2 * g * om : (1 + g) * (1 + g) - 2 * g * op;
    return (1 - g * g) / (4 * kPi * q * std::sqrt(q));
}

// --- adaptive Gauss-Kronrod 7/15 (the rule: reference/gauss_kronrod.h) --------------------------

using Panel = GkPanel;

// Global adaptive bisection of the panel with the largest |K15 - G7| until their sum is
// <= relTol |value| (or maxPanels, or the worst panel cannot be halved in double). bp: ascending
// breakpoints, first and last the interval's ends; empty pieces are skipped.
template <class F>
double integrate(F&& f, std::vector<double> bp, double relTol, int maxPanels, std::int64_t& evals) {
    std::sort(bp.begin(), bp.end());
    std::vector<Panel> heap;
    heap.reserve(64);
    double value = 0, error = 0;
    for (size_t i = 0; i + 1 < bp.size(); ++i) {
        if (!(bp[i + 1] > bp[i])) continue;
        heap.push_back(gk15(f, bp[i], bp[i + 1]));
        value += heap.back().value;
        error += heap.back().error;
        evals += 15;
    }
    std::make_heap(heap.begin(), heap.end());
    while (!heap.empty() && static_cast<int>(heap.size()) < maxPanels && error > relTol * std::fabs(value)) {
        std::pop_heap(heap.begin(), heap.end());
        const Panel w = heap.back();
        const double mid = 0.5 * (w.a + w.b);
        if (!(mid > w.a && mid < w.b)) {  // the worst panel is at double resolution: give up
            std::push_heap(heap.begin(), heap.end());
            break;
        }
        const Panel left = gk15(f, w.a, mid), right = gk15(f, mid, w.b);
        heap.back() = left;
        std::push_heap(heap.begin(), heap.end());
        heap.push_back(right);
        std::push_heap(heap.begin(), heap.end());
        evals += 30;
        value += left.value + right.value - w.value;
        error += left.error + right.error - w.error;
        if (heap.size() % 256 == 0) {  // exact totals now and then: no drift from the updates
            value = error = 0;
            for (const Panel& p : heap) {
                value += p.value;
                error += p.error;
            }
        }
    }
    double sum = 0;
    for (const Panel& p : heap) sum += p.value;
    return sum;
}

bool validMedium(double sigma_s, double sigma_t, double g) {
    return std::isfinite(sigma_s) && std::isfinite(sigma_t) && std::isfinite(g) && sigma_s >= 0 && sigma_t >= 0 &&
           std::fabs(g) < 1;
}

}  // namespace

double henyeyGreenstein(double mu, double g) {
    if (!std::isfinite(mu) || !std::isfinite(g) || std::fabs(g) >= 1) return kNaN;
    return hgOmOp(1 - mu, 1 + mu, g);
}

// --- point light -----------------------------------------------------------------------------

double singleScatterPointLight(const PointLightSetup& s, double relTol, std::int64_t* evals) {
    if (!finite3(s.o) || !finite3(s.w) || !finite3(s.c) || !finite3(s.cosineAxis) || !std::isfinite(s.L) ||
        !std::isfinite(s.I) || s.L < 0 || s.I < 0 || !validMedium(s.sigma_s, s.sigma_t, s.g))
        return kNaN;
    const double wn = norm(s.w);
    if (!(wn > 0)) return kNaN;
    const Vec3d w = scale(s.w, 1 / wn);
    const double an = norm(s.cosineAxis);
    const bool cosine = an > 0;
    const Vec3d a = cosine ? scale(s.cosineAxis, 1 / an) : Vec3d{0, 0, 0};
    const double L = s.L, sigt = s.sigma_t, g = s.g;
    if (L == 0 || s.sigma_s == 0 || s.I == 0) return 0;

    const Vec3d co = sub(s.c, s.o);
    const double Delta = dot(co, w);
    const Vec3d P = sub(co, scale(w, Delta));
    const double D = norm(P);
    // Cosine factor: dot(a, x - c) / r = (u a·w - a·P) / r.
    const double aw = dot(a, w), aP = dot(a, P);

    // The light on the segment's line to within the rounding of the coordinates (c = o + Δ w
    // built in double lands ~1e-16 |c| off the line) counts as on it.
    const double onLine = 1e-14 * std::max({norm(s.o), norm(s.c), norm(co), L});
    if (D <= onLine && Delta >= -onLine && Delta <= L + onLine) {
        // ∫ du / u² through u = 0. The light's cosine factor along ±w is max(0, ±a·w).
        if (cosine && aw == 0) return 0;
        return kInf;
    }

    // The integrand at offset u = t - Δ with r = |x - c|, less the 1/r² (t form) or 1/D (θ form).
    auto core = [&](double u, double r) {
        double om, op;  // 1 - mu, 1 + mu with mu = -u / r
        if (u >= 0) {
            om = 1 + u / r;
            op = D * D / (r * (r + u));
        } else {
            om = D * D / (r * (r - u));
            op = 1 - u / r;
        }
        double f = hgOmOp(om, op, g) * std::exp(-sigt * ((Delta + u) + r));
        if (cosine) f *= std::max(0.0, (u * aw - aP) / r);
        return f;
    };
    // Where the cosine factor changes sign: u = a·P / a·w.
    const bool hasZero = cosine && aw != 0;
    const double uz = hasZero ? aP / aw : 0;

    std::int64_t n = 0;
    double result;
    const double dist = Delta < 0 ? -Delta : Delta - L;  // > 0: the light is off the segment
    if (dist > D) {
        std::vector<double> bp{0.0, L};
        if (hasZero && Delta + uz > 0 && Delta + uz < L) bp.push_back(Delta + uz);
        auto f = [&](double t) {
            const double u = t - Delta, r = std::hypot(u, D);
            return core(u, r) / (r * r);
        };
        result = s.sigma_s * s.I * integrate(f, bp, relTol, 5000, n);
    } else {
        const double ta = std::atan2(-Delta, D), tb = std::atan2(L - Delta, D);
        std::vector<double> bp{ta, tb};
        if (ta < 0 && tb > 0) bp.push_back(0.0);
        if (hasZero) {
            const double tz = std::atan2(uz, D);
            if (tz > ta && tz < tb) bp.push_back(tz);
        }
        auto f = [&](double th) {
            const double cs = std::cos(th);
            return core(D * std::tan(th), D / cs);
        };
        result = s.sigma_s * s.I / D * integrate(f, bp, relTol, 5000, n);
    }
    if (evals) *evals += n;
    return result;
}

// --- triangle light --------------------------------------------------------------------------

namespace {

struct Tri {
    Vec3d p[3];
    Vec3d n, e1, e2;  // unit normal (emitting side) and an orthonormal frame of the plane
};

struct Medium {
    Vec3d w;
    double sigt, g;
    bool twoSided;
    double tolPhi, tolAlpha;
};

double cross2(double ax, double ay, double bx, double by) { return ax * by - ay * bx; }

// S(x) = ∫ over the directions from x to the light of hg(mu) e^{-sigma_t r} dω (see the top).
double solidAngleIntegral(const Tri& T, const Vec3d& x, const Medium& m, std::int64_t& n) {
    const double h = dot(T.n, sub(x, T.p[0]));
    if (h == 0 || (!m.twoSided && h < 0)) return 0;
    const double ah = std::fabs(h), sh = h > 0 ? 1.0 : -1.0;
    // Vertices in the plane frame, relative to the foot point (p_i - x has no n̂ part beyond -h).
    double vx[3], vy[3];
    for (int i = 0; i < 3; ++i) {
        const Vec3d d = sub(T.p[i], x);
        vx[i] = dot(d, T.e1);
        vy[i] = dot(d, T.e2);
    }
    // Edges i -> i+1; the triangle is counter-clockwise in (e1, e2): interior on the left,
    // cross2(edge, y - v_i) >= 0.
    double ex[3], ey[3], em[3];
    bool inside = true;
    for (int i = 0; i < 3; ++i) {
        const int j = (i + 1) % 3;
        ex[i] = vx[j] - vx[i];
        ey[i] = vy[j] - vy[i];
        em[i] = cross2(ex[i], ey[i], vx[i], vy[i]);  // condition at y = ρ u: ρ cross2(e, u) - em >= 0
        if (!(-em[i] > 0)) inside = false;
    }
    std::vector<double> bp;
    if (inside) {
        const double f0 = std::atan2(vy[0], vx[0]);
        bp.push_back(f0);
        bp.push_back(f0 + 2 * kPi);
        for (int i = 1; i < 3; ++i) {
            double d = std::atan2(vy[i], vx[i]) - f0;
            while (d < 0) d += 2 * kPi;
            while (d >= 2 * kPi) d -= 2 * kPi;
            bp.push_back(f0 + d);
        }
    } else {
        const double cx = (vx[0] + vx[1] + vx[2]) / 3, cy = (vy[0] + vy[1] + vy[2]) / 3;
        const double base = std::atan2(cy, cx);
        for (int i = 0; i < 3; ++i)
            bp.push_back(base + std::atan2(cross2(cx, cy, vx[i], vy[i]), cx * vx[i] + cy * vy[i]));
    }

    auto alphaIntegral = [&](double phi) {
        const double ux = std::cos(phi), uy = std::sin(phi);
        double r1 = 0, r2 = kInf;
        for (int i = 0; i < 3; ++i) {
            const double k = cross2(ex[i], ey[i], ux, uy);
            if (k > 0)
                r1 = std::max(r1, em[i] / k);
            else if (k < 0)
                r2 = std::min(r2, em[i] / k);
            else if (em[i] > 0)
                return 0.0;
        }
        if (!(r2 > r1) || !std::isfinite(r2)) return 0.0;
        const double q1 = std::hypot(ah, r1);
        const double c1 = ah / q1, s1 = r1 / q1;
        const double width = std::atan2(ah * (r2 - r1), ah * ah + r1 * r2);
        const Vec3d u3 = add(scale(T.e1, ux), scale(T.e2, uy));
        auto f = [&](double sa) {
            const double cs = std::cos(sa), ss = std::sin(sa);
            const double ca = c1 * cs - s1 * ss, sn = s1 * cs + c1 * ss;
            if (!(ca > 0)) return 0.0;
            // Direction the light travels, from y to x: sign(h) cos α n̂ - sin α u.
            Vec3d d = sub(scale(T.n, sh * ca), scale(u3, sn));
            const Vec3d dp = add(d, m.w), dm = sub(d, m.w);
            const double om = 0.5 * dot(dp, dp), op = 0.5 * dot(dm, dm);  // 1 - mu, 1 + mu
            return hgOmOp(om, op, m.g) * std::exp(-m.sigt * (ah / ca)) * sn;
        };
        return integrate(f, {0.0, width}, m.tolAlpha, 500, n);
    };
    return integrate(alphaIntegral, bp, m.tolPhi, 1000, n);
}

}  // namespace

double singleScatterTriangleLight(const TriangleLightSetup& s, double relTol, std::int64_t* evals) {
    if (!finite3(s.o) || !finite3(s.w) || !finite3(s.p0) || !finite3(s.p1) || !finite3(s.p2) ||
        !std::isfinite(s.L) || !std::isfinite(s.Le) || s.L < 0 || s.Le < 0 ||
        !validMedium(s.sigma_s, s.sigma_t, s.g))
        return kNaN;
    const double wn = norm(s.w);
    if (!(wn > 0)) return kNaN;
    const Vec3d w = scale(s.w, 1 / wn);
    const double L = s.L;
    if (L == 0 || s.sigma_s == 0 || s.Le == 0) return 0;

    Tri T;
    T.p[0] = s.p0;
    T.p[1] = s.p1;
    T.p[2] = s.p2;
    const Vec3d e01 = sub(s.p1, s.p0), nRaw = cross(e01, sub(s.p2, s.p0));
    const double nn = norm(nRaw), ln = norm(e01);
    if (!(nn > 0) || !(ln > 0)) return 0;  // degenerate triangle: no area
    T.n = scale(nRaw, 1 / nn);
    T.e1 = scale(e01, 1 / ln);
    T.e2 = cross(T.n, T.e1);

    const Medium m{w, s.sigma_t, s.g, s.twoSided, relTol / 10, relTol / 100};

    // h(t) = h0 + t hw: the signed height of x(t) above the light's plane.
    const double h0 = dot(T.n, sub(s.o, s.p0)), hw = dot(T.n, w);
    double t0 = 0, t1 = L;
    std::vector<double> bp;
    if (hw != 0) {
        const double tc = -h0 / hw;
        if (s.twoSided) {
            if (tc > 0 && tc < L) bp.push_back(tc);
        } else if (hw > 0) {
            t0 = std::max(0.0, tc);
        } else {
            t1 = std::min(L, tc);
        }
    } else if (!s.twoSided && !(h0 > 0)) {
        return 0;
    }
    if (!(t1 > t0)) return 0;
    bp.push_back(t0);
    bp.push_back(t1);
    const Vec3d centroid = scale(add(add(s.p0, s.p1), s.p2), 1.0 / 3);
    for (const Vec3d& q : {s.p0, s.p1, s.p2, centroid}) {
        const double tq = dot(sub(q, s.o), w);
        if (tq > t0 && tq < t1) bp.push_back(tq);
    }

    std::int64_t n = 0;
    const double sigt = s.sigma_t;
    auto f = [&](double t) {
        const Vec3d x = add(s.o, scale(w, t));
        return std::exp(-sigt * t) * solidAngleIntegral(T, x, m, n);
    };
    const double result = s.sigma_s * s.Le * integrate(f, bp, relTol, 2000, n);
    if (evals) *evals += n;
    return result;
}

}  // namespace kettle::reference
