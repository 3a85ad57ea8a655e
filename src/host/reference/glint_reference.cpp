// Double-precision glint P-NDF reference; conventions and API in glint_reference.h.
//
// Element model. For element i the footprint and the element's spatial Gaussian multiply to a
// scaled Gaussian in u (the standard product identity, valid for singular Sigma_p):
//     N(u; u_p, Sigma_p) N(u; u_i, sigma_h² I) = N(u_p - u_i; 0, S) N(u; u_i + K (u_p - u_i), Sigma_u)
//     S = sigma_h² I + Sigma_p,  K = sigma_h² S⁻¹,  Sigma_u = K Sigma_p = L Lᵀ.
// With u = mu_i + L z (z standard normal in R²) the remaining factor is N(s; m_i + P z, sigma_r² I),
// m_i = n_i + J_i K (u_p - u_i), P = J_i L. Rotating z by the right and s by the left singular
// vectors of P (P = U diag(sigma_1, sigma_2) Vᵀ) leaves the isotropic Gaussians isotropic and
// splits the 2D integral exactly into two 1D ones,
//     ∫ φ2(z) N(s; m_i + P z, sigma_r² I) dz = R(t_1; sigma_1) R(t_2; sigma_2),  t = Uᵀ (s - m_i),
//     R(t; sigma) = ∫ φ(z) N(t; sigma z, sigma_r²) dz,
// and each R is integrated by adaptive Gauss-Kronrod with breakpoints around the ridge
// z = t / sigma (width sigma_r / sigma, down to 1e-5 here). The closed form of R is never used
// here (only in the tests, to check the integrator).
//
// Interpolant. The Catmull-Rom bicubic is a polynomial on each lattice cell, held as a 4x4
// tensor Bezier patch per component, so its range over any sub-rectangle is bounded by the
// control points (convex hull property). The footprint window is covered by cells; each is
// subdivided adaptively, skipping sub-patches whose normal bound is more than 10 sigma_r from s
// or whose footprint weight is below 1e-14 of the peak, until a patch spans at most
// kappa sigma_r in n and one footprint standard deviation; such leaves get a tensor
// Gauss-Legendre rule. Where n is nearly affine but changes fast in one direction only (the strip
// a brushed map's ridge draws), a "ridge leaf" integrates across the strip adaptively instead
// (see ridgeLeaf). The integrand never straddles a cell edge (where Catmull-Rom is only C¹).
// Special routes: a point footprint is one evaluation; a rank-1 (or far thinner than the ridge)
// footprint is a 1D integral along its line, split at the cell edges and subdivided the same
// way; a footprint covering the map more than 4 times integrates one period of the map against
// the periodised footprint (exact image sum or Poisson sum, whichever is shorter).
#include "reference/gauss_kronrod.h"
#include "reference/gauss_legendre.h"
#include "reference/glint_reference.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace kettle::reference {
namespace {

constexpr double kPi = 3.14159265358979323846;
const double kNaN = std::numeric_limits<double>::quiet_NaN();
// Spatial cut: weights below 1e-14 of the peak, i.e. Mahalanobis distance² above 2 ln 1e14.
const double kMahal2Max = 2.0 * std::log(1e14);
// A patch of the interpolant whose normal bound is this many sigma_r from s carries at most
// exp(-50) of the peak density: skipped.
constexpr double kNormalCut = 10.0;
// Eigenvalues below this fraction of the largest are rounding noise of a rank-deficient input.
constexpr double kRankEps = 1e-15;

// --- Gauss-Kronrod 7/15 (reference/gauss_kronrod.h) -------------------------------------------

using Panel = GkPanel;

constexpr int kMaxPanels = 2000;

// Global adaptive bisection of the panel with the largest error estimate. |K15 - G7| is a
// pessimistic estimate for smooth integrands (K15 is far more accurate than G7 once converged).
template <class F>
double adaptiveGK(F& f, const double* bp, int nbp, double relTol, double absTol, int* evals) {
    Panel local[64];
    std::vector<Panel> heap;
    Panel* panels = local;
    int count = 0, capacity = 64;
    auto push = [&](const Panel& p) {
        if (count == capacity) {
            heap.assign(panels, panels + count);
            heap.resize(static_cast<size_t>(capacity) * 2);
            capacity *= 2;
            panels = heap.data();
        }
        panels[count++] = p;
    };
    int n = 0;
    for (int i = 0; i + 1 < nbp; ++i) {
        if (!(bp[i + 1] > bp[i])) continue;
        push(gk15(f, bp[i], bp[i + 1]));
        n += 15;
    }
    double value = 0;
    while (true) {
        value = 0;
        double error = 0;
        int worst = 0;
        for (int i = 0; i < count; ++i) {
            value += panels[i].value;
            error += panels[i].error;
            if (panels[i].error > panels[worst].error) worst = i;
        }
        if (count == 0 || error <= std::max(relTol * std::fabs(value), absTol) || count >= kMaxPanels) break;
        const Panel w = panels[worst];
        const double mid = 0.5 * (w.a + w.b);
        if (!(mid > w.a && mid < w.b)) break;  // cannot bisect further in double
        panels[worst] = gk15(f, w.a, mid);
        push(gk15(f, mid, w.b));
        n += 30;
    }
    if (evals) *evals += n;
    return value;
}


// --- Symmetric 2x2 eigen-decomposition ----------------------------------------------------------

struct Eig2 {
    double l1 = 0, l2 = 0;  // l1 >= l2 >= 0
    double c = 1, s = 0;    // major axis e1 = (c, s), minor e2 = (-s, c)
    bool valid = false;
};

Eig2 eigSym(double a, double b, double d) {
    Eig2 e;
    if (!std::isfinite(a) || !std::isfinite(b) || !std::isfinite(d)) return e;
    const double half = 0.5 * (a + d);
    const double rad = std::hypot(0.5 * (a - d), b);
    const double theta = 0.5 * std::atan2(2 * b, a - d);
    e.c = std::cos(theta);
    e.s = std::sin(theta);
    e.l1 = half + rad;
    if (e.l1 < 0) return e;
    if (e.l1 == 0) {
        e.l2 = 0;
        e.valid = a >= 0 && d >= 0;
        return e;
    }
    e.l2 = (a * d - b * b) / e.l1;  // no cancellation, unlike half - rad
    if (e.l2 < -1e-12 * e.l1) return e;
    if (e.l2 <= kRankEps * e.l1) e.l2 = 0;
    e.valid = a >= 0 && d >= 0;
    return e;
}

// --- Map access ----------------------------------------------------------------------------------

bool mapValid(const NormalMapD& m) {
    return m.width > 0 && m.height > 0 &&
           m.nxy.size() == static_cast<size_t>(m.width) * static_cast<size_t>(m.height) * 2;
}

inline std::int64_t wrapIndex(std::int64_t i, std::int64_t n) {
    std::int64_t r = i % n;
    return r < 0 ? r + n : r;
}

// n.xy at unwrapped lattice point (i + 0.5, j + 0.5).
inline const double* texel(const NormalMapD& m, std::int64_t i, std::int64_t j) {
    const std::int64_t c = wrapIndex(i, m.width);
    const std::int64_t r = m.height - 1 - wrapIndex(j, m.height);
    return &m.nxy[static_cast<size_t>(2 * (r * m.width + c))];
}

// --- Catmull-Rom cell as a tensor Bezier patch -------------------------------------------------
// Cell (i0, j0) spans lattice points i0..i0+1, j0..j0+1; local x = U - (i0 + 0.5), y likewise.
// A Catmull-Rom segment between p1 and p2 is the cubic Hermite segment with tangents
// (p2 - p0)/2 and (p3 - p1)/2, i.e. Bezier points p1, p1 + (p2 - p0)/6, p2 - (p3 - p1)/6, p2.

struct Bez {
    double c[2][4][4];  // [component][x index][y index]
};

inline void crToBezier(const double p[4], double q[4]) {
    q[0] = p[1];
    q[1] = p[1] + (p[2] - p[0]) / 6.0;
    q[2] = p[2] - (p[3] - p[1]) / 6.0;
    q[3] = p[2];
}

Bez cellBezier(const NormalMapD& m, std::int64_t i0, std::int64_t j0) {
    double p[2][4][4];
    for (int a = 0; a < 4; ++a)
        for (int b = 0; b < 4; ++b) {
            const double* t = texel(m, i0 - 1 + a, j0 - 1 + b);
            p[0][a][b] = t[0];
            p[1][a][b] = t[1];
        }
    Bez z;
    for (int k = 0; k < 2; ++k) {
        double q[4][4];  // x converted, y still Catmull-Rom samples
        for (int b = 0; b < 4; ++b) {
            double in[4] = {p[k][0][b], p[k][1][b], p[k][2][b], p[k][3][b]}, out[4];
            crToBezier(in, out);
            for (int a = 0; a < 4; ++a) q[a][b] = out[a];
        }
        for (int a = 0; a < 4; ++a) crToBezier(q[a], z.c[k][a]);
    }
    return z;
}

inline void bern3(double t, double b[4]) {
    const double u = 1 - t;
    b[0] = u * u * u;
    b[1] = 3 * t * u * u;
    b[2] = 3 * t * t * u;
    b[3] = t * t * t;
}
inline void bern2(double t, double b[3]) {
    const double u = 1 - t;
    b[0] = u * u;
    b[1] = 2 * t * u;
    b[2] = t * t;
}

void bezEval(const Bez& z, double x, double y, double n[2], double jac[4]) {
    double bx[4], by[4];
    bern3(x, bx);
    bern3(y, by);
    for (int k = 0; k < 2; ++k) {
        double v = 0;
        for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 4; ++b) v += bx[a] * by[b] * z.c[k][a][b];
        n[k] = v;
    }
    if (!jac) return;
    double dx[3], dy[3];
    bern2(x, dx);
    bern2(y, dy);
    for (int k = 0; k < 2; ++k) {
        double gx = 0, gy = 0;
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 4; ++b) gx += 3 * dx[a] * by[b] * (z.c[k][a + 1][b] - z.c[k][a][b]);
        for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 3; ++b) gy += 3 * bx[a] * dy[b] * (z.c[k][a][b + 1] - z.c[k][a][b]);
        jac[2 * k] = gx;
        jac[2 * k + 1] = gy;
    }
}

// Bezier points of a cubic restricted to [t0, t1] (blossom values f(t0,t0,t0) ... f(t1,t1,t1)).
inline double blossom(const double c[4], double t1, double t2, double t3) {
    double a0 = c[0] + t1 * (c[1] - c[0]), a1 = c[1] + t1 * (c[2] - c[1]), a2 = c[2] + t1 * (c[3] - c[2]);
    double b0 = a0 + t2 * (a1 - a0), b1 = a1 + t2 * (a2 - a1);
    return b0 + t3 * (b1 - b0);
}
inline void restrict1(const double c[4], double t0, double t1, double out[4]) {
    out[0] = blossom(c, t0, t0, t0);
    out[1] = blossom(c, t0, t0, t1);
    out[2] = blossom(c, t0, t1, t1);
    out[3] = blossom(c, t1, t1, t1);
}
Bez restrictBez(const Bez& z, double x0, double x1, double y0, double y1) {
    Bez r;
    for (int k = 0; k < 2; ++k) {
        double q[4][4];
        for (int b = 0; b < 4; ++b) {
            double in[4] = {z.c[k][0][b], z.c[k][1][b], z.c[k][2][b], z.c[k][3][b]}, out[4];
            restrict1(in, x0, x1, out);
            for (int a = 0; a < 4; ++a) q[a][b] = out[a];
        }
        for (int a = 0; a < 4; ++a) restrict1(q[a], y0, y1, r.c[k][a]);
    }
    return r;
}

// Halves along x (axis 0) or y (axis 1) by de Casteljau at 1/2.
void splitBez(const Bez& z, int axis, Bez& lo, Bez& hi) {
    for (int k = 0; k < 2; ++k)
        for (int o = 0; o < 4; ++o) {
            double p[4];
            for (int i = 0; i < 4; ++i) p[i] = axis == 0 ? z.c[k][i][o] : z.c[k][o][i];
            const double a0 = 0.5 * (p[0] + p[1]), a1 = 0.5 * (p[1] + p[2]), a2 = 0.5 * (p[2] + p[3]);
            const double b0 = 0.5 * (a0 + a1), b1 = 0.5 * (a1 + a2), c0 = 0.5 * (b0 + b1);
            const double L[4] = {p[0], a0, b0, c0}, H[4] = {c0, b1, a2, p[3]};
            for (int i = 0; i < 4; ++i) {
                (axis == 0 ? lo.c[k][i][o] : lo.c[k][o][i]) = L[i];
                (axis == 0 ? hi.c[k][i][o] : hi.c[k][o][i]) = H[i];
            }
        }
}

struct Box {
    double lo[2], hi[2];
};
Box bezBox(const Bez& z) {
    Box b;
    for (int k = 0; k < 2; ++k) {
        double lo = z.c[k][0][0], hi = lo;
        for (int a = 0; a < 4; ++a)
            for (int q = 0; q < 4; ++q) {
                lo = std::min(lo, z.c[k][a][q]);
                hi = std::max(hi, z.c[k][a][q]);
            }
        b.lo[k] = lo;
        b.hi[k] = hi;
    }
    return b;
}
inline double boxDist2(const Box& b, double sx, double sy) {
    const double dx = std::max({0.0, b.lo[0] - sx, sx - b.hi[0]});
    const double dy = std::max({0.0, b.lo[1] - sy, sy - b.hi[1]});
    return dx * dx + dy * dy;
}
inline double boxExtent(const Box& b) { return std::max(b.hi[0] - b.lo[0], b.hi[1] - b.lo[1]); }

// Total variation of the control polygon along x (axis 0) or y, maximised over rows and
// components: bounds how much n changes along that axis over the patch.
double bezVariation(const Bez& z, int axis) {
    double best = 0;
    for (int k = 0; k < 2; ++k)
        for (int o = 0; o < 4; ++o) {
            double tv = 0;
            for (int i = 0; i < 3; ++i)
                tv += axis == 0 ? std::fabs(z.c[k][i + 1][o] - z.c[k][i][o]) : std::fabs(z.c[k][o][i + 1] - z.c[k][o][i]);
            best = std::max(best, tv);
        }
    return best;
}

// Minimum over the box [x0,x1]x[y0,y1] of q(d) = dᵀ M d (M positive definite): 0 if the box
// holds the origin, else on an edge, where q is a clamped 1D quadratic.
double boxMinQuad(double m00, double m01, double m11, double x0, double x1, double y0, double y1) {
    if (x0 <= 0 && 0 <= x1 && y0 <= 0 && 0 <= y1) return 0;
    auto q = [&](double x, double y) { return m00 * x * x + 2 * m01 * x * y + m11 * y * y; };
    double best = std::numeric_limits<double>::infinity();
    for (double x : {x0, x1}) {
        const double y = std::clamp(-m01 * x / m11, y0, y1);
        best = std::min(best, q(x, y));
    }
    for (double y : {y0, y1}) {
        const double x = std::clamp(-m01 * y / m00, x0, x1);
        best = std::min(best, q(x, y));
    }
    return best;
}

constexpr double kWindowZ = 20;  // see ridgeIntegral

// ∫ φ over [-20, 20] by the same quadrature, once.
double phiMass() {
    static const double mass = [] {
        auto f = [](double z) { return std::exp(-0.5 * z * z) / std::sqrt(2 * kPi); };
        const double bp[] = {-kWindowZ, -6, -3, -1.5, 1.5, 3, 6, kWindowZ};
        return adaptiveGK(f, bp, 8, 1e-14, 0.0, nullptr);
    }();
    return mass;
}

// The 1D ridge integral with its window and breakpoints.
double ridgeIntegral(double t, double sigma, double sigmaR, double relTol, int* evals) {
    const double norm = 1.0 / (2 * kPi * sigmaR);
    const double invSr = 1.0 / sigmaR;
    // A ridge with no slope (sigma = 0: a zero singular value of J L, e.g. a point or line
    // footprint, J = 0, a brushed J) is a constant times φ: factor it out and use the cached ∫ φ.
    // Up to sigma = 1e-14 sigma_r that moves the integrand by < 20 |t|/sigma_r 1e-14 relative,
    // < 1e-11 wherever the value has not underflowed (|t| < 40 sigma_r).
    if (sigma <= 1e-14 * sigmaR) {
        const double r = t * invSr;
        if (evals) *evals += 1;
        return std::sqrt(2 * kPi) * norm * std::exp(-0.5 * r * r) * phiMass();
    }
    auto f = [&](double z) {
        const double r = (t - sigma * z) * invSr;
        return norm * std::exp(-0.5 * (z * z + r * r));
    };
    // φ carries mass 5.5e-89 beyond |z| = 20, the ridge the same beyond 20 of its widths: the
    // window is the intersection. It holds the mass while |t| < ~19 sqrt(sigma² + sigma_r²)
    // (tested), i.e. down to exp(-180) of the peak; beyond that the result may be 0.
    constexpr double Z = kWindowZ;
    double lo = -Z, hi = Z, centre = 0, width = 1;
    const double delta = sigma > 0 ? sigmaR / sigma : std::numeric_limits<double>::infinity();
    if (delta < 1e6) {
        const double zr = t / sigma;
        lo = std::max(lo, zr - Z * delta);
        hi = std::min(hi, zr + Z * delta);
        if (!(lo < hi)) return 0;
        if (delta < 1) {
            centre = zr;
            width = delta;
        }
    }
    // Breakpoints around the narrower factor; adaptivity does the rest (e.g. a ridge in φ's tail,
    // where the product peaks between the two centres).
    double bp[9];
    int nbp = 0;
    bp[nbp++] = lo;
    for (double k : {-6.0, -3.0, -1.5, 1.5, 3.0, 6.0}) {
        const double x = centre + k * width;
        if (x > bp[nbp - 1] && x < hi) bp[nbp++] = x;
    }
    bp[nbp++] = hi;
    return adaptiveGK(f, bp, nbp, relTol, 0.0, evals);
}

bool finite(std::initializer_list<double> v) {
    for (double x : v)
        if (!std::isfinite(x)) return false;
    return true;
}

}  // namespace

// --- Public building blocks -------------------------------------------------------------------

NormalMapD normalMapFromRgb(const std::vector<float>& rgb, int width, int height) {
    if (width <= 0 || height <= 0 || rgb.size() != static_cast<size_t>(width) * static_cast<size_t>(height) * 3)
        throw std::invalid_argument("normalMapFromRgb: rgb must hold 3 floats per texel");
    NormalMapD m;
    m.width = width;
    m.height = height;
    m.nxy.resize(static_cast<size_t>(width) * height * 2);
    for (size_t t = 0; t < static_cast<size_t>(width) * height; ++t) {
        const double x = 2.0 * rgb[3 * t] - 1.0, y = 2.0 * rgb[3 * t + 1] - 1.0, z = 2.0 * rgb[3 * t + 2] - 1.0;
        const double len = std::sqrt(x * x + y * y + z * z);
        m.nxy[2 * t] = len > 0 ? x / len : 0.0;
        m.nxy[2 * t + 1] = len > 0 ? y / len : 0.0;
    }
    return m;
}

LatticeElement latticeElement(const NormalMapD& m, std::int64_t i, std::int64_t j) {
    LatticeElement e;
    if (!mapValid(m)) {
        e.nx = e.ny = e.j00 = e.j01 = e.j10 = e.j11 = kNaN;
        return e;
    }
    const double* n = texel(m, i, j);
    const double *xp = texel(m, i + 1, j), *xm = texel(m, i - 1, j);
    const double *yp = texel(m, i, j + 1), *ym = texel(m, i, j - 1);  // j + 1 is +V (row r - 1)
    e.nx = n[0];
    e.ny = n[1];
    e.j00 = 0.5 * (xp[0] - xm[0]);
    e.j01 = 0.5 * (yp[0] - ym[0]);
    e.j10 = 0.5 * (xp[1] - xm[1]);
    e.j11 = 0.5 * (yp[1] - ym[1]);
    return e;
}

void interpolantAt(const NormalMapD& m, double U, double V, double n[2], double jac[4]) {
    if (!mapValid(m) || !finite({U, V})) {
        n[0] = n[1] = kNaN;
        if (jac) jac[0] = jac[1] = jac[2] = jac[3] = kNaN;
        return;
    }
    const double fu = std::floor(U - 0.5), fv = std::floor(V - 0.5);
    const Bez z = cellBezier(m, static_cast<std::int64_t>(fu), static_cast<std::int64_t>(fv));
    bezEval(z, (U - 0.5) - fu, (V - 0.5) - fv, n, jac);
}

double ridgeIntegral1D(double t, double sigma, double sigmaR, double relTol, int* evals) {
    if (!finite({t, sigma, sigmaR}) || sigmaR <= 0 || sigma < 0) return kNaN;
    return ridgeIntegral(t, sigma, sigmaR, relTol, evals);
}

double integrateAdaptive(const std::function<double(double)>& f, const std::vector<double>& breakpoints,
                         double relTol, double absTol, int* evals) {
    if (breakpoints.size() < 2) return 0;
    auto g = [&](double x) { return f(x); };
    return adaptiveGK(g, breakpoints.data(), static_cast<int>(breakpoints.size()), relTol, absTol, evals);
}

// --- Element model -----------------------------------------------------------------------------

double pndfElements(const NormalMapD& map, const FootprintD& fp, double sx, double sy, double sigmaR,
                    double sigmaH) {
    ElementOptions o;
    o.sigmaH = sigmaH;
    return pndfElements(map, fp, sx, sy, sigmaR, o, nullptr);
}

double pndfElements(const NormalMapD& map, const FootprintD& fp, double sx, double sy, double sigmaR,
                    const ElementOptions& opt, QueryStats* stats) {
    const double sh = opt.sigmaH;
    if (!mapValid(map) || !finite({fp.u, fp.v, sx, sy, sigmaR, sh}) || !(sigmaR > 0) || !(sh > 0)) return kNaN;
    const Eig2 E = eigSym(fp.s00, fp.s01, fp.s11);
    if (!E.valid) return kNaN;
    const double h2 = sh * sh;
    const double lam[2] = {E.l1, E.l2};
    const double e[2][2] = {{E.c, E.s}, {-E.s, E.c}};  // e[k] = k-th principal axis
    // Per principal axis k: S has h2 + lam, K has h2 / (h2 + lam), Sigma_u has h2 lam / (h2 + lam).
    double sInv[3] = {0, 0, 0}, K[3] = {0, 0, 0}, L[2][2];
    double detS = 1;
    for (int k = 0; k < 2; ++k) {
        const double sk = h2 + lam[k];
        detS *= sk;
        const double ik = 1.0 / sk, kk = h2 / sk;
        sInv[0] += ik * e[k][0] * e[k][0];
        sInv[1] += ik * e[k][0] * e[k][1];
        sInv[2] += ik * e[k][1] * e[k][1];
        K[0] += kk * e[k][0] * e[k][0];
        K[1] += kk * e[k][0] * e[k][1];
        K[2] += kk * e[k][1] * e[k][1];
        const double lk = std::sqrt(h2 * lam[k] / sk);
        L[0][k] = lk * e[k][0];  // column k of L
        L[1][k] = lk * e[k][1];
    }
    const double wNorm = 1.0 / (2 * kPi * std::sqrt(detS));
    const double S11 = h2 + lam[0] * e[0][1] * e[0][1] + lam[1] * e[1][1] * e[1][1];

    // u_p = (ip + fx, jp + fy); lattice point (ip + k + 0.5, jp + l + 0.5); Δ = u_p - u_i exact.
    const double ipd = std::floor(fp.u), jpd = std::floor(fp.v);
    const double fx = fp.u - ipd, fy = fp.v - jpd;
    const auto ip = static_cast<std::int64_t>(ipd), jp = static_cast<std::int64_t>(jpd);

    struct Cand {
        double bound, w, t1, t2, s1, s2;
    };
    std::vector<Cand> cands;
    const double ymax = std::sqrt(kMahal2Max * S11);
    const auto lLo = static_cast<std::int64_t>(std::ceil(fy - 0.5 - ymax));
    const auto lHi = static_cast<std::int64_t>(std::floor(fy - 0.5 + ymax));
    const double a = sInv[0], b = sInv[1], c = sInv[2];
    const double sr2 = sigmaR * sigmaR;
    for (std::int64_t l = lLo; l <= lHi; ++l) {
        const double dy = fy - 0.5 - static_cast<double>(l);
        const double disc = b * b * dy * dy - a * (c * dy * dy - kMahal2Max);
        if (disc < 0) continue;
        const double xlo = (-b * dy - std::sqrt(disc)) / a, xhi = (-b * dy + std::sqrt(disc)) / a;
        const auto kLo = static_cast<std::int64_t>(std::ceil(fx - 0.5 - xhi)) - 1;
        const auto kHi = static_cast<std::int64_t>(std::floor(fx - 0.5 - xlo)) + 1;
        for (std::int64_t k = kLo; k <= kHi; ++k) {
            const double dx = fx - 0.5 - static_cast<double>(k);
            const double q = a * dx * dx + 2 * b * dx * dy + c * dy * dy;
            if (q > kMahal2Max) continue;
            const double w = wNorm * std::exp(-0.5 * q);
            const LatticeElement el = latticeElement(map, ip + k, jp + l);
            // m = n + J K Δ
            const double kd0 = K[0] * dx + K[1] * dy, kd1 = K[1] * dx + K[2] * dy;
            const double mx = el.nx + el.j00 * kd0 + el.j01 * kd1;
            const double my = el.ny + el.j10 * kd0 + el.j11 * kd1;
            // P = J L and its singular values / left singular vectors (eigen of P Pᵀ)
            const double p00 = el.j00 * L[0][0] + el.j01 * L[1][0], p01 = el.j00 * L[0][1] + el.j01 * L[1][1];
            const double p10 = el.j10 * L[0][0] + el.j11 * L[1][0], p11 = el.j10 * L[0][1] + el.j11 * L[1][1];
            const double g00 = p00 * p00 + p01 * p01, g01 = p00 * p10 + p01 * p11, g11 = p10 * p10 + p11 * p11;
            // major eigenvector of P Pᵀ = [[g00, g01], [g01, g11]] without cancellation:
            // (l1 - g11, g01) when g00 >= g11, else (g01, l1 - g00)
            const double hd = 0.5 * (g00 - g11), rad = std::hypot(hd, g01);
            double cu = 1, su = 0;
            {
                const double ex = hd >= 0 ? hd + rad : g01, ey = hd >= 0 ? g01 : rad - hd;
                const double len = std::hypot(ex, ey);
                if (len > 0) {
                    cu = ex / len;
                    su = ey / len;
                }
            }
            const double s1 = std::sqrt(0.5 * (g00 + g11) + rad);
            const double s2 = s1 > 0 ? std::fabs(p00 * p11 - p01 * p10) / s1 : 0.0;
            const double rx = sx - mx, ry = sy - my;
            const double t1 = cu * rx + su * ry, t2 = -su * rx + cu * ry;
            // Rigorous bound on the normal-space factor: for any R, |z| <= R keeps |s - m - P z| >=
            // |s - m| - s1 R, and |z| > R holds mass exp(-R²/2); R = |s - m| / (s1 + sigma_r)
            // equalises the two exponents: factor <= 2 exp(-R²/2) / (2 pi sigma_r²).
            const double R = std::hypot(rx, ry) / (s1 + sigmaR);
            const double bound = w * std::min(1.0, 2 * std::exp(-0.5 * R * R)) / (2 * kPi * sr2);
            cands.push_back({bound, w, t1, t2, s1, s2});
        }
    }
    if (stats) stats->candidates += static_cast<std::int64_t>(cands.size());

    int evals = 0;
    double sum = 0;
    if (opt.prune) {
        // Integrate in order of decreasing bound; stop when all the rest together are bounded by
        // 1e-13 of the sum so far.
        std::sort(cands.begin(), cands.end(), [](const Cand& x, const Cand& y) { return x.bound > y.bound; });
        std::vector<double> rest(cands.size() + 1, 0.0);
        for (size_t i = cands.size(); i-- > 0;) rest[i] = rest[i + 1] + cands[i].bound;
        for (size_t i = 0; i < cands.size(); ++i) {
            if (rest[i] <= 1e-13 * sum) break;
            const Cand& cd = cands[i];
            sum += cd.w * ridgeIntegral(cd.t1, cd.s1, sigmaR, opt.relTol, &evals) *
                   ridgeIntegral(cd.t2, cd.s2, sigmaR, opt.relTol, &evals);
            if (stats) ++stats->evaluated;
        }
    } else {
        for (const Cand& cd : cands) {
            sum += cd.w * ridgeIntegral(cd.t1, cd.s1, sigmaR, opt.relTol, &evals) *
                   ridgeIntegral(cd.t2, cd.s2, sigmaR, opt.relTol, &evals);
            if (stats) ++stats->evaluated;
        }
    }
    if (stats) stats->integrandEvals += evals;
    return sum;
}

// --- Interpolant -------------------------------------------------------------------------------

namespace {

struct InterpQuery {
    const NormalMapD& map;
    double sx, sy, sigmaR;
    InterpolantOptions opt;
    GaussRule rule;
    QueryStats st;
    double inv2sr2, normR;
};

// Line footprint u = u_p + sigma tau dir, tau standard normal: ∫ φ(tau) N(s; n(u(tau)), sigma_r²) dtau.
double lineIntegral(InterpQuery& Q, double U, double V, double sigma, double dx, double dy) {
    const double Z = std::sqrt(kMahal2Max);  // φ below 1e-14 of its peak beyond
    const double ipd = std::floor(U), jpd = std::floor(V);
    const double fx = U - ipd, fy = V - jpd;
    const auto ip = static_cast<std::int64_t>(ipd), jp = static_cast<std::int64_t>(jpd);
    const double vx = sigma * dx, vy = sigma * dy;  // du/dtau
    // Split at the cell edges (lattice lines, U - ip = integer + 0.5).
    std::vector<double> taus = {-Z, Z};
    for (int axis = 0; axis < 2; ++axis) {
        const double v = axis == 0 ? vx : vy, f = axis == 0 ? fx : fy;
        if (v == 0) continue;
        const double e0 = f + v * -Z, e1 = f + v * Z;
        const double lo = std::min(e0, e1), hi = std::max(e0, e1);
        for (double g = std::ceil(lo - 0.5) + 0.5; g <= hi; g += 1.0) {
            const double tau = (g - f) / v;
            if (tau > -Z && tau < Z) taus.push_back(tau);
        }
    }
    std::sort(taus.begin(), taus.end());
    const double cut2 = kNormalCut * kNormalCut * Q.sigmaR * Q.sigmaR;
    const double ext = Q.opt.kappa * Q.sigmaR;
    const GaussRule& G = Q.rule;
    double sum = 0;
    for (size_t si = 0; si + 1 < taus.size(); ++si) {
        const double ta = taus[si], tb = taus[si + 1];
        if (!(tb > ta)) continue;
        const double tm = 0.5 * (ta + tb);
        const double cx = std::floor(fx + vx * tm - 0.5), cy = std::floor(fy + vy * tm - 0.5);
        const Bez cell = cellBezier(Q.map, ip + static_cast<std::int64_t>(cx), jp + static_cast<std::int64_t>(cy));
        // local cell coordinates along the line
        auto lx = [&](double tau) { return std::clamp(fx + vx * tau - 0.5 - cx, 0.0, 1.0); };
        auto ly = [&](double tau) { return std::clamp(fy + vy * tau - 0.5 - cy, 0.0, 1.0); };
        ++Q.st.candidates;
        std::vector<std::pair<double, double>> stack = {{ta, tb}};
        while (!stack.empty()) {
            const auto [a, b] = stack.back();
            stack.pop_back();
            const double xa = lx(a), xb = lx(b), ya = ly(a), yb = ly(b);
            const Bez sub = restrictBez(cell, std::min(xa, xb), std::max(xa, xb), std::min(ya, yb), std::max(ya, yb));
            const Box box = bezBox(sub);
            if (boxDist2(box, Q.sx, Q.sy) > cut2) continue;
            if ((boxExtent(box) > ext || b - a > 1.0) && b - a > 1e-12) {
                const double m = 0.5 * (a + b);
                stack.push_back({a, m});
                stack.push_back({m, b});
                continue;
            }
            ++Q.st.evaluated;
            for (size_t k = 0; k < G.x.size(); ++k) {
                const double tau = a + (b - a) * G.x[k];
                double n[2];
                bezEval(cell, lx(tau), ly(tau), n, nullptr);
                const double ddx = n[0] - Q.sx, ddy = n[1] - Q.sy;
                sum += G.w[k] * (b - a) * std::exp(-0.5 * tau * tau - (ddx * ddx + ddy * ddy) * Q.inv2sr2);
            }
            Q.st.integrandEvals += static_cast<std::int64_t>(G.x.size());
        }
    }
    return sum * Q.normR / std::sqrt(2 * kPi);
}

// Footprint weight exp(-q/2) (q = Δᵀ Sigma_p⁻¹ Δ, Δ = u - u_p), or its periodisation over the
// map's repeats when the window covers the map many times: then every image the texel sees is
// summed, either directly (images whose q stays within the 1e-14 cut) or, when that needs more
// terms, by the Poisson sum (the Fourier series of the periodised Gaussian; coefficients down to
// 1e-17 of the mean). Both are exact to ~1e-14; the mode only changes the cost.
struct FootprintWeight {
    double M[3];                                 // Sigma_p⁻¹
    enum Mode { Window, Images, Fourier } mode = Window;
    std::vector<std::array<double, 2>> images;   // offsets (kx W, ky H)
    struct Term {
        int m1, m2;
        double w;
    };
    std::vector<Term> fourier;  // m in a half plane (m2 > 0, or m2 = 0 and m1 > 0)
    double fourierMean = 0;     // the m = 0 term
    int m1Max = 0, m2Max = 0, W = 1, H = 1;
    mutable std::vector<double> p1re, p1im, p2re, p2im;  // powers of exp(2 pi i x / W), exp(2 pi i y / H)
    std::vector<std::array<double, 2>> active;   // images that reach the current leaf

    double q(double x, double y) const { return M[0] * x * x + 2 * M[1] * x * y + M[2] * y * y; }
    // min of q over the rectangle, over all images
    double minQ(double x0, double x1, double y0, double y1) const {
        if (mode == Window) return boxMinQuad(M[0], M[1], M[2], x0, x1, y0, y1);
        if (mode == Fourier) return 0;
        double best = std::numeric_limits<double>::infinity();
        for (const auto& o : images) best = std::min(best, boxMinQuad(M[0], M[1], M[2], x0 + o[0], x1 + o[0], y0 + o[1], y1 + o[1]));
        return best;
    }
    void prepareLeaf(double x0, double x1, double y0, double y1) {
        if (mode != Images) return;
        active.clear();
        for (const auto& o : images)
            if (boxMinQuad(M[0], M[1], M[2], x0 + o[0], x1 + o[0], y0 + o[1], y1 + o[1]) <= kMahal2Max) active.push_back(o);
    }
    // Weights on the tensor grid (X0 + w gx_k, Y0 + h gx_l) of a leaf, out[l * n + k] (Images and
    // Fourier modes; Window mode folds the weight into the integrand's exponent instead).
    void grid(double X0, double w, double Y0, double h, const std::vector<double>& gx, std::vector<double>& out) const {
        const int n = static_cast<int>(gx.size());
        out.assign(static_cast<size_t>(n) * n, 0.0);
        if (mode == Images) {
            for (int l = 0; l < n; ++l)
                for (int k = 0; k < n; ++k) {
                    double v = 0;
                    for (const auto& o : active) v += std::exp(-0.5 * q(X0 + w * gx[k] + o[0], Y0 + h * gx[l] + o[1]));
                    out[static_cast<size_t>(l) * n + k] = v;
                }
            return;
        }
        // Fourier: exp(2 pi i m1 x / W) and exp(2 pi i m2 y / H) per grid line, then the sum.
        const int n1 = 2 * m1Max + 1, n2 = m2Max + 1;
        std::vector<double> xr(static_cast<size_t>(n) * n1), xi(xr.size()), yr(static_cast<size_t>(n) * n2), yi(yr.size());
        for (int k = 0; k < n; ++k) {
            const double a = 2 * kPi * (X0 + w * gx[k]) / W, c = std::cos(a), sn = std::sin(a);
            double* re = &xr[static_cast<size_t>(k) * n1];
            double* im = &xi[static_cast<size_t>(k) * n1];
            re[m1Max] = 1;
            im[m1Max] = 0;
            for (int j = 1; j <= m1Max; ++j) {
                re[m1Max + j] = re[m1Max + j - 1] * c - im[m1Max + j - 1] * sn;
                im[m1Max + j] = re[m1Max + j - 1] * sn + im[m1Max + j - 1] * c;
                re[m1Max - j] = re[m1Max + j];
                im[m1Max - j] = -im[m1Max + j];
            }
            const double b = 2 * kPi * (Y0 + h * gx[k]) / H, cb = std::cos(b), sb = std::sin(b);
            double* r2 = &yr[static_cast<size_t>(k) * n2];
            double* i2 = &yi[static_cast<size_t>(k) * n2];
            r2[0] = 1;
            i2[0] = 0;
            for (int j = 1; j <= m2Max; ++j) {
                r2[j] = r2[j - 1] * cb - i2[j - 1] * sb;
                i2[j] = r2[j - 1] * sb + i2[j - 1] * cb;
            }
        }
        for (int l = 0; l < n; ++l)
            for (int k = 0; k < n; ++k) {
                const double* re = &xr[static_cast<size_t>(k) * n1];
                const double* im = &xi[static_cast<size_t>(k) * n1];
                const double* r2 = &yr[static_cast<size_t>(l) * n2];
                const double* i2 = &yi[static_cast<size_t>(l) * n2];
                double v = fourierMean;
                for (const Term& f : fourier) v += f.w * (re[m1Max + f.m1] * r2[f.m2] - im[m1Max + f.m1] * i2[f.m2]);
                out[static_cast<size_t>(l) * n + k] = v;
            }
    }
    // weight times exp(-e)
    double times(double x, double y, double e) const {
        if (mode == Window) return std::exp(-0.5 * q(x, y) - e);
        double w = 0;
        if (mode == Images) {
            for (const auto& o : active) w += std::exp(-0.5 * q(x + o[0], y + o[1]));
        } else {
            // Re Σ w_m exp(2 pi i (m1 x / W + m2 y / H)) from powers of the two base phases
            const double c1 = std::cos(2 * kPi * x / W), s1 = std::sin(2 * kPi * x / W);
            const double c2 = std::cos(2 * kPi * y / H), s2 = std::sin(2 * kPi * y / H);
            const int o = m1Max;
            p1re[o] = 1;
            p1im[o] = 0;
            for (int k = 1; k <= m1Max; ++k) {
                p1re[o + k] = p1re[o + k - 1] * c1 - p1im[o + k - 1] * s1;
                p1im[o + k] = p1re[o + k - 1] * s1 + p1im[o + k - 1] * c1;
                p1re[o - k] = p1re[o + k];
                p1im[o - k] = -p1im[o + k];
            }
            p2re[0] = 1;
            p2im[0] = 0;
            for (int k = 1; k <= m2Max; ++k) {
                p2re[k] = p2re[k - 1] * c2 - p2im[k - 1] * s2;
                p2im[k] = p2re[k - 1] * s2 + p2im[k - 1] * c2;
            }
            w = fourierMean;
            for (const Term& f : fourier)
                w += f.w * (p1re[o + f.m1] * p2re[f.m2] - p1im[o + f.m1] * p2im[f.m2]);
        }
        return w * std::exp(-e);
    }
};

// Full-rank footprint over the window's cells (or over one period of the map with the
// periodised weight), each subdivided adaptively.
double areaIntegral(InterpQuery& Q, double U, double V, const Eig2& E) {
    const double e[2][2] = {{E.c, E.s}, {-E.s, E.c}};
    const double lam[2] = {E.l1, E.l2};
    FootprintWeight FW;
    double* M = FW.M;
    double C[3] = {0, 0, 0};  // Sigma_p
    M[0] = M[1] = M[2] = 0;
    for (int k = 0; k < 2; ++k) {
        M[0] += e[k][0] * e[k][0] / lam[k];
        M[1] += e[k][0] * e[k][1] / lam[k];
        M[2] += e[k][1] * e[k][1] / lam[k];
        C[0] += e[k][0] * e[k][0] * lam[k];
        C[1] += e[k][0] * e[k][1] * lam[k];
        C[2] += e[k][1] * e[k][1] * lam[k];
    }
    const double normP = 1.0 / (2 * kPi * std::sqrt(lam[0] * lam[1]));
    const double ipd = std::floor(U), jpd = std::floor(V);
    const double fx = U - ipd, fy = V - jpd;
    const auto ip = static_cast<std::int64_t>(ipd), jp = static_cast<std::int64_t>(jpd);
    const int W = Q.map.width, H = Q.map.height;

    const double d2 = kMahal2Max;
    const double ymax = std::sqrt(d2 * C[2]), xmax = std::sqrt(d2 * C[0]);
    const double condVar = C[0] - C[1] * C[1] / C[2];  // var(x | y)
    // y of the leftmost / rightmost point of the ellipse
    const double yLeft = -std::sqrt(d2 / C[0]) * C[1], yRight = -yLeft;
    auto xEdge = [&](double y, double sign) {
        const double r = std::max(0.0, d2 - y * y / C[2]);
        return C[1] / C[2] * y + sign * std::sqrt(r * std::max(condVar, 0.0));
    };
    auto ellipseRowRange = [&](double v0, double v1, double& xl, double& xr) {
        v0 = std::max(v0, -ymax);
        v1 = std::min(v1, ymax);
        if (v0 > v1) return false;
        xl = xEdge(std::clamp(yLeft, v0, v1), -1.0);
        xr = xEdge(std::clamp(yRight, v0, v1), 1.0);
        return true;
    };

    // Cells the window touches (rows of cells with their ellipse extents).
    const auto jLo = static_cast<std::int64_t>(std::ceil(-ymax - 1.5 + fy)) - 1;
    const auto jHi = static_cast<std::int64_t>(std::floor(ymax - 0.5 + fy)) + 1;
    double windowCells = 0;
    for (std::int64_t jr = jLo; jr <= jHi; ++jr) {
        const double by0 = static_cast<double>(jr) + 0.5 - fy;
        double xl, xr;
        if (ellipseRowRange(by0, by0 + 1, xl, xr)) windowCells += xr - xl + 3;
    }
    // Base period: cells i0 - ip in [iB, iB + W), Δ within about ±(W/2 + 1).
    const std::int64_t iB = -(W / 2), jB = -(H / 2);
    if (Q.opt.periodise && windowCells > 4.0 * W * H) {
        // images whose shifted base period meets the ellipse
        const double bx0 = static_cast<double>(iB) + 0.5 - fx, by0 = static_cast<double>(jB) + 0.5 - fy;
        std::vector<std::array<double, 2>> images;
        const auto kyMax = static_cast<std::int64_t>(std::ceil((ymax + H + 2.0) / H));
        const auto kxMax = static_cast<std::int64_t>(std::ceil((xmax + W + 2.0) / W));
        for (std::int64_t ky = -kyMax; ky <= kyMax; ++ky)
            for (std::int64_t kx = -kxMax; kx <= kxMax; ++kx) {
                const double ox = static_cast<double>(kx) * W, oy = static_cast<double>(ky) * H;
                if (boxMinQuad(M[0], M[1], M[2], bx0 + ox, bx0 + ox + W, by0 + oy, by0 + oy + H) <= d2)
                    images.push_back({ox, oy});
            }
        // Poisson sum: G_per(Δ) = (1/WH) Σ_m exp(-2 π² νᵀ Sigma_p ν) cos(2 π ν·Δ), ν = (m1/W, m2/H)
        std::vector<FootprintWeight::Term> fourier;
        const double lnCut = std::log(1e17);
        // ν-ellipse 2 π² νᵀ C ν <= lnCut: |m1| <= W sqrt(lnCut C11 / (2 π² det C)), likewise m2
        const double detC = lam[0] * lam[1];
        const auto m1Max = static_cast<std::int64_t>(std::floor(W * std::sqrt(lnCut * C[2] / (2 * kPi * kPi * detC))));
        const auto m2Max = static_cast<std::int64_t>(std::floor(H * std::sqrt(lnCut * C[0] / (2 * kPi * kPi * detC))));
        bool fourierOk = static_cast<double>(m1Max) * static_cast<double>(m2Max) < 4.0 * images.size();
        if (fourierOk) {
            for (std::int64_t m2 = 0; m2 <= m2Max; ++m2)
                for (std::int64_t m1 = -m1Max; m1 <= m1Max; ++m1) {
                    if (m2 == 0 && m1 <= 0) continue;  // half plane; m = 0 separately
                    const double nx = static_cast<double>(m1) / W, ny = static_cast<double>(m2) / H;
                    const double ex = 2 * kPi * kPi * (C[0] * nx * nx + 2 * C[1] * nx * ny + C[2] * ny * ny);
                    if (ex > lnCut) continue;
                    // the weight is G_per / normP; cos(2 π ν·Δ) with Δ measured from u_p
                    fourier.push_back({static_cast<int>(m1), static_cast<int>(m2), 2 * std::exp(-ex) / (W * H * normP)});
                }
            fourierOk = fourier.size() < images.size();
        }
        if (fourierOk) {
            FW.mode = FootprintWeight::Fourier;
            FW.fourier = std::move(fourier);
            FW.fourierMean = 1.0 / (W * H * normP);
            FW.m1Max = static_cast<int>(m1Max);
            FW.m2Max = static_cast<int>(m2Max);
            FW.W = W;
            FW.H = H;
            FW.p1re.assign(2 * m1Max + 1, 0.0);
            FW.p1im.assign(2 * m1Max + 1, 0.0);
            FW.p2re.assign(m2Max + 1, 0.0);
            FW.p2im.assign(m2Max + 1, 0.0);
        } else {
            FW.mode = FootprintWeight::Images;
            FW.images = std::move(images);
        }
    }
    const bool periodic = FW.mode != FootprintWeight::Window;
    Q.st.path = FW.mode == FootprintWeight::Window ? "window" : FW.mode == FootprintWeight::Images ? "images" : "fourier";

    const double cut2 = kNormalCut * kNormalCut * Q.sigmaR * Q.sigmaR;
    const double ext = Q.opt.kappa * Q.sigmaR, mahMax = Q.opt.maxMahalanobis;
    const GaussRule& G = Q.rule;
    const int ng = static_cast<int>(G.x.size());
    std::vector<std::array<double, 4>> basis(ng);
    for (int k = 0; k < ng; ++k) bern3(G.x[k], basis[k].data());
    auto quad = [&](double x, double y) { return FW.q(x, y); };

    // Ridge leaf: a patch on which n is affine to within kappa sigma_r (the Bezier points'
    // deviation from their least-squares plane bounds it) and changes by at most kappa sigma_r
    // along the slow singular direction v2 of that plane's Jacobian G, however fast it changes
    // along v1 (a brushed map's strip, which axis-aligned patches could only isolate by becoming
    // tiny in both axes). Integrated across the ridge by adaptive Gauss-Kronrod in alpha (along
    // v1) with breakpoints at the corners' projections (where the chord length has kinks) and at
    // the crossing alpha* predicted by the plane ± 1.5 ... 20 ridge widths sigma_r / sigma_1; the
    // inner integral along the chord (direction v2, n nearly constant) is Gauss-Legendre. The
    // integrand is always the exact one.
    const GaussRule outer = gaussLegendre01(Q.opt.order + 2);
    auto ridgeLeaf = [&](const Bez& z, double X0, double X1, double Y0, double Y1, double& total) -> bool {
        const double w = X1 - X0, h = Y1 - Y0;
        double mean[2], g[2][2], rho = 0;
        for (int k = 0; k < 2; ++k) {
            double m0 = 0, sx_ = 0, sy_ = 0;
            for (int a = 0; a < 4; ++a)
                for (int b = 0; b < 4; ++b) {
                    m0 += z.c[k][a][b];
                    sx_ += (a - 1.5) * z.c[k][a][b];
                    sy_ += (b - 1.5) * z.c[k][a][b];
                }
            mean[k] = m0 / 16;
            g[k][0] = sx_ / (20.0 * w / 3.0);  // Greville abscissae x_a = X0 + a w / 3; Σ (a - 1.5)² = 20
            g[k][1] = sy_ / (20.0 * h / 3.0);
            for (int a = 0; a < 4; ++a)
                for (int b = 0; b < 4; ++b)
                    rho = std::max(rho, std::fabs(z.c[k][a][b] - mean[k] - g[k][0] * (a - 1.5) * w / 3.0 -
                                                  g[k][1] * (b - 1.5) * h / 3.0));
        }
        if (rho > ext) return false;
        const double t00 = g[0][0] * g[0][0] + g[1][0] * g[1][0], t01 = g[0][0] * g[0][1] + g[1][0] * g[1][1];
        const double t11 = g[0][1] * g[0][1] + g[1][1] * g[1][1];
        const double psi = 0.5 * std::atan2(2 * t01, t00 - t11);
        const double v1x = std::cos(psi), v1y = std::sin(psi), v2x = -v1y, v2y = v1x;
        const double s1 = std::sqrt(0.5 * (t00 + t11) + std::hypot(0.5 * (t00 - t11), t01));
        if (!(s1 > 0)) return false;
        const double s2 = std::fabs(g[0][0] * g[1][1] - g[0][1] * g[1][0]) / s1;
        if (s2 * std::hypot(w, h) > ext) return false;
        FW.prepareLeaf(X0, X1, Y0, Y1);
        const double u1x = (g[0][0] * v1x + g[0][1] * v1y) / s1, u1y = (g[1][0] * v1x + g[1][1] * v1y) / s1;
        const double cx = 0.5 * (X0 + X1), cy = 0.5 * (Y0 + Y1);
        // The plane puts the ridge at alpha* = u1·(s - n_c) / sigma_1 for every beta (G v2 ⊥ u1).
        const double aStar = (u1x * (Q.sx - mean[0]) + u1y * (Q.sy - mean[1])) / s1;
        const double width = Q.sigmaR / s1;
        double bp[16];
        int nbp = 0;
        const double cornerX[4] = {X0, X1, X0, X1}, cornerY[4] = {Y0, Y0, Y1, Y1};
        for (int k = 0; k < 4; ++k) bp[nbp++] = (cornerX[k] - cx) * v1x + (cornerY[k] - cy) * v1y;
        std::sort(bp, bp + 4);
        const double aMin = bp[0], aMax = bp[3];
        for (double k : {-20.0, -6.0, -3.0, -1.5, 1.5, 3.0, 6.0, 20.0}) {
            const double x = aStar + k * width;
            if (x > aMin && x < aMax) bp[nbp++] = x;
        }
        std::sort(bp, bp + nbp);
        int evals = 0;
        // F(alpha) = ∫ over the chord {c + alpha v1 + beta v2} inside the rectangle, d beta.
        auto F = [&](double alpha) {
            double bLo = -std::numeric_limits<double>::infinity(), bHi = -bLo;
            const double px = cx + alpha * v1x, py = cy + alpha * v1y;
            if (std::fabs(v2x) > 1e-300) {
                const double ta = (X0 - px) / v2x, tb = (X1 - px) / v2x;
                bLo = std::max(bLo, std::min(ta, tb));
                bHi = std::min(bHi, std::max(ta, tb));
            } else if (px < X0 || px > X1) {
                return 0.0;
            }
            if (std::fabs(v2y) > 1e-300) {
                const double ta = (Y0 - py) / v2y, tb = (Y1 - py) / v2y;
                bLo = std::max(bLo, std::min(ta, tb));
                bHi = std::min(bHi, std::max(ta, tb));
            } else if (py < Y0 || py > Y1) {
                return 0.0;
            }
            if (!(bHi > bLo)) return 0.0;
            double acc = 0;
            for (size_t kb = 0; kb < outer.x.size(); ++kb) {
                const double beta = bLo + (bHi - bLo) * outer.x[kb];
                const double ux = px + beta * v2x, uy = py + beta * v2y;
                double n[2];
                bezEval(z, std::clamp((ux - X0) / w, 0.0, 1.0), std::clamp((uy - Y0) / h, 0.0, 1.0), n, nullptr);
                const double ex = n[0] - Q.sx, ey = n[1] - Q.sy;
                acc += outer.w[kb] * FW.times(ux, uy, (ex * ex + ey * ey) * Q.inv2sr2);
            }
            evals += static_cast<int>(outer.x.size());
            return acc * (bHi - bLo);
        };
        int gkEvals = 0;
        const double acc = adaptiveGK(F, bp, nbp, 1e-7, 0.0, &gkEvals);
        ++Q.st.evaluated;
        Q.st.integrandEvals += evals;
        total += acc;
        return true;
    };

    struct Patch {
        double x0, x1, y0, y1;
        Bez z;
    };
    std::vector<Patch> stack;
    std::vector<double> gridW;
    double sum = 0;
    auto doCell = [&](std::int64_t ir, std::int64_t jr) {
        // cell (ip + ir, jp + jr) spans Δ = u - u_p in [bx0, bx0 + 1] x [by0, by0 + 1]
        const double bx0 = static_cast<double>(ir) + 0.5 - fx, by0 = static_cast<double>(jr) + 0.5 - fy;
        if (FW.minQ(bx0, bx0 + 1, by0, by0 + 1) > d2) return;
        const Bez cell = cellBezier(Q.map, ip + ir, jp + jr);
        if (boxDist2(bezBox(cell), Q.sx, Q.sy) > cut2) return;
        ++Q.st.candidates;
        stack.push_back({0, 1, 0, 1, cell});
        while (!stack.empty()) {
            const Patch p = stack.back();
            stack.pop_back();
            const double X0 = bx0 + p.x0, X1 = bx0 + p.x1, Y0 = by0 + p.y0, Y1 = by0 + p.y1;
            if (FW.minQ(X0, X1, Y0, Y1) > d2) continue;
            const Box box = bezBox(p.z);
            if (boxDist2(box, Q.sx, Q.sy) > cut2) continue;
            const double w = p.x1 - p.x0, h = p.y1 - p.y0;
            const double mah = std::sqrt(std::max(quad(w, h), quad(w, -h)));
            const bool tiny = std::max(w, h) < 1e-12;
            // A ridge leaf costs about as much as 16 tensor leaves: only where n spans > 4 kappa sigma_r.
            if (!tiny && mah <= mahMax && boxExtent(box) > 4 * ext && ridgeLeaf(p.z, X0, X1, Y0, Y1, sum)) continue;
            if (!tiny && (boxExtent(box) > ext || mah > mahMax)) {
                const double rx = std::max(bezVariation(p.z, 0) / ext, w * std::sqrt(M[0]) / mahMax);
                const double ry = std::max(bezVariation(p.z, 1) / ext, h * std::sqrt(M[2]) / mahMax);
                Patch lo = p, hi = p;
                if (rx >= ry) {
                    splitBez(p.z, 0, lo.z, hi.z);
                    lo.x1 = hi.x0 = 0.5 * (p.x0 + p.x1);
                } else {
                    splitBez(p.z, 1, lo.z, hi.z);
                    lo.y1 = hi.y0 = 0.5 * (p.y0 + p.y1);
                }
                stack.push_back(lo);
                stack.push_back(hi);
                continue;
            }
            ++Q.st.evaluated;
            FW.prepareLeaf(X0, X1, Y0, Y1);
            if (periodic) FW.grid(X0, w, Y0, h, G.x, gridW);
            double acc = 0;
            for (int ky = 0; ky < ng; ++ky) {
                const double* by = basis[ky].data();
                double col[2][4];
                for (int k = 0; k < 2; ++k)
                    for (int a = 0; a < 4; ++a)
                        col[k][a] = by[0] * p.z.c[k][a][0] + by[1] * p.z.c[k][a][1] + by[2] * p.z.c[k][a][2] +
                                    by[3] * p.z.c[k][a][3];
                const double dv = Y0 + h * G.x[ky];
                for (int kx = 0; kx < ng; ++kx) {
                    const double* bx = basis[kx].data();
                    const double nx = bx[0] * col[0][0] + bx[1] * col[0][1] + bx[2] * col[0][2] + bx[3] * col[0][3];
                    const double ny = bx[0] * col[1][0] + bx[1] * col[1][1] + bx[2] * col[1][2] + bx[3] * col[1][3];
                    const double du = X0 + w * G.x[kx];
                    const double ex = nx - Q.sx, ey = ny - Q.sy;
                    const double r2 = (ex * ex + ey * ey) * Q.inv2sr2;
                    acc += G.w[kx] * G.w[ky] *
                           (periodic ? gridW[static_cast<size_t>(ky) * ng + kx] * std::exp(-r2)
                                     : std::exp(-0.5 * quad(du, dv) - r2));
                }
            }
            Q.st.integrandEvals += ng * ng;
            sum += acc * w * h;
        }
    };
    if (periodic) {
        for (std::int64_t jr = jB; jr < jB + H; ++jr)
            for (std::int64_t ir = iB; ir < iB + W; ++ir) doCell(ir, jr);
    } else {
        for (std::int64_t jr = jLo; jr <= jHi; ++jr) {
            const double by0 = static_cast<double>(jr) + 0.5 - fy;
            double xl, xr;
            if (!ellipseRowRange(by0, by0 + 1, xl, xr)) continue;
            const auto iLo = static_cast<std::int64_t>(std::ceil(xl - 1.5 + fx)) - 1;
            const auto iHi = static_cast<std::int64_t>(std::floor(xr - 0.5 + fx)) + 1;
            for (std::int64_t ir = iLo; ir <= iHi; ++ir) doCell(ir, jr);
        }
    }
    return sum * normP * Q.normR;
}

// Bound on |dn/dt| along a unit direction t for the Catmull-Rom interpolant anywhere on the map:
// per component, |dn/dx| <= max 3 |Δ_x Bezier point| <= 3 (4/3) (5/3) max |n(i+1,j) - n(i,j)|.
double gradientBound(const NormalMapD& m, double tx, double ty) {
    double dxm = 0, dym = 0;
    for (int j = 0; j < m.height; ++j)
        for (int i = 0; i < m.width; ++i) {
            const double *n = texel(m, i, j), *a = texel(m, i + 1, j), *b = texel(m, i, j + 1);
            dxm = std::max({dxm, std::fabs(a[0] - n[0]), std::fabs(a[1] - n[1])});
            dym = std::max({dym, std::fabs(b[0] - n[0]), std::fabs(b[1] - n[1])});
        }
    return std::sqrt(2.0) * (20.0 / 3.0) * (std::fabs(tx) * dxm + std::fabs(ty) * dym);
}

}  // namespace

double pndfInterpolant(const NormalMapD& map, const FootprintD& fp, double sx, double sy, double sigmaR) {
    return pndfInterpolant(map, fp, sx, sy, sigmaR, InterpolantOptions{}, nullptr);
}

double pndfInterpolant(const NormalMapD& map, const FootprintD& fp, double sx, double sy, double sigmaR,
                       const InterpolantOptions& opt, QueryStats* stats) {
    if (!mapValid(map) || !finite({fp.u, fp.v, sx, sy, sigmaR}) || !(sigmaR > 0) || !(opt.kappa > 0) ||
        !(opt.maxMahalanobis > 0) || opt.order < 1)
        return kNaN;
    const Eig2 E = eigSym(fp.s00, fp.s01, fp.s11);
    if (!E.valid) return kNaN;
    InterpQuery Q{map, sx, sy, sigmaR, opt, gaussLegendre01(opt.order), {}, 0.5 / (sigmaR * sigmaR),
                  1.0 / (2 * kPi * sigmaR * sigmaR)};
    double result;
    if (E.l1 == 0) {  // point footprint
        double n[2];
        interpolantAt(map, fp.u, fp.v, n, nullptr);
        const double dx = n[0] - sx, dy = n[1] - sy;
        result = Q.normR * std::exp(-(dx * dx + dy * dy) * Q.inv2sr2);
        Q.st.integrandEvals = 1;
        Q.st.path = "point";
    } else {
        bool line = E.l2 == 0;
        // A full-rank footprint much thinner than the ridge: integrating across it changes D by
        // about (sigma_2 |dn/de2| / sigma_r)² / 2 relative, below 1e-6 here, so take the line.
        if (!line && E.l2 < 1e-4 * E.l1)
            line = std::sqrt(E.l2) * gradientBound(map, -E.s, E.c) <= 1e-3 * sigmaR;
        if (line) {
            Q.rule = gaussLegendre01(opt.order + 2);
            result = lineIntegral(Q, fp.u, fp.v, std::sqrt(E.l1), E.c, E.s);
            Q.st.path = "line";
        } else {
            result = areaIntegral(Q, fp.u, fp.v, E);
        }
    }
    if (stats) {
        stats->candidates += Q.st.candidates;
        stats->evaluated += Q.st.evaluated;
        stats->integrandEvals += Q.st.integrandEvals;
        stats->path = Q.st.path;
    }
    return result;
}

}  // namespace kettle::reference
