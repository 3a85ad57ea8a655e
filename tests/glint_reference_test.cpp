// The double-precision glint P-NDF reference (src/host/reference/glint_reference.h) against exact
// results: its 1D ridge quadrature against the analytic Gaussian convolution, constant and linear
// maps against closed forms (the element model's lattice ripple included, by the Poisson sum of
// the lattice), the element sum against a brute-force 2D quadrature of the definition, the
// interpolant against an independent dense grid, normalisation over s, pruning, wrapping and
// degenerate input. No device needed. Everything analytic lives here, not in the reference.
#include "reference/glint_reference.h"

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
constexpr double kSigmaH = kDefaultSigmaH;

double relErr(double got, double want) { return std::fabs(got - want) / std::fabs(want); }

struct Sym {
    double a = 0, b = 0, d = 0;  // [[a, b], [b, d]]
};
double det(const Sym& s) { return s.a * s.d - s.b * s.b; }
// 2D normal pdf of x with covariance C
double normal2(double x, double y, const Sym& C) {
    const double D = det(C);
    const double q = (C.d * x * x - 2 * C.b * x * y + C.a * y * y) / D;
    return std::exp(-0.5 * q) / (2 * kPi * std::sqrt(D));
}
double normalIso(double x, double y, double sr) { return normal2(x, y, {sr * sr, 0, sr * sr}); }

// Rotated anisotropic covariance: major std a along angle th, minor std b.
Sym rotated(double a, double b, double th) {
    const double c = std::cos(th), s = std::sin(th);
    return {a * a * c * c + b * b * s * s, (a * a - b * b) * c * s, a * a * s * s + b * b * c * c};
}
FootprintD footprint(double U, double V, const Sym& S) { return {U, V, S.a, S.b, S.d}; }

// Map from a function of the lattice point (U, V) = (c + 0.5, (H-1-r) + 0.5), written
// row-major from the top row exactly as the header specifies (independently of the reference).
NormalMapD makeMap(int W, int H, const std::function<void(double, double, double&, double&)>& f) {
    NormalMapD m;
    m.width = W;
    m.height = H;
    m.nxy.resize(static_cast<size_t>(W) * H * 2);
    for (int r = 0; r < H; ++r)
        for (int c = 0; c < W; ++c) {
            double x, y;
            f(c + 0.5, (H - 1 - r) + 0.5, x, y);
            m.nxy[2 * (r * W + c)] = x;
            m.nxy[2 * (r * W + c) + 1] = y;
        }
    return m;
}
// A smooth random map: a few wrapping sinusoids per component, amplitude amp.
NormalMapD smoothRandomMap(int W, int H, double amp, unsigned seed) {
    std::mt19937 g(seed);
    std::uniform_real_distribution<double> ph(0, 2 * kPi), a(-1, 1);
    struct Wave { int kx, ky; double phase, amp; };
    std::vector<Wave> w[2];
    for (int k = 0; k < 2; ++k)
        for (int i = 0; i < 4; ++i) w[k].push_back({int(g() % 3), int(g() % 3) - 1, ph(g), a(g)});
    return makeMap(W, H, [&](double U, double V, double& x, double& y) {
        double v[2] = {0, 0};
        for (int k = 0; k < 2; ++k)
            for (const Wave& q : w[k]) v[k] += q.amp * std::cos(2 * kPi * (q.kx * U / W + q.ky * V / H) + q.phase);
        x = amp * v[0] / 4;
        y = amp * v[1] / 4;
    });
}

// Texel lookups written literally from the conventions: column c, row r (0 = top), wrapping.
struct Tex {
    const NormalMapD& m;
    double n(int c, int r, int k) const {
        const int W = m.width, H = m.height;
        c = ((c % W) + W) % W;
        r = ((r % H) + H) % H;
        return m.nxy[2 * (r * W + c) + k];
    }
    // The element of texel (c, r): n and J = [[dnx/dU, dnx/dV], [dny/dU, dny/dV]]
    void element(int c, int r, double n0[2], double J[4]) const {
        for (int k = 0; k < 2; ++k) {
            n0[k] = n(c, r, k);
            J[2 * k] = 0.5 * (n(c + 1, r, k) - n(c - 1, r, k));
            J[2 * k + 1] = 0.5 * (n(c, r - 1, k) - n(c, r + 1, k));  // row r-1 is +V
        }
    }
    // Catmull-Rom at texel-space (U, V) from the weights of the cubic convolution kernel
    // (a = -1/2), independent of the reference's Bezier form.
    void catmullRom(double U, double V, double out[2]) const {
        const int H = m.height;
        const double x = U - 0.5, y = V - 0.5;
        const double fx = std::floor(x), fy = std::floor(y);
        const double tx = x - fx, ty = y - fy;
        auto wts = [](double t, double w[4]) {
            w[0] = 0.5 * (-t + 2 * t * t - t * t * t);
            w[1] = 0.5 * (2 - 5 * t * t + 3 * t * t * t);
            w[2] = 0.5 * (t + 4 * t * t - 3 * t * t * t);
            w[3] = 0.5 * (-t * t + t * t * t);
        };
        double wx[4], wy[4];
        wts(tx, wx);
        wts(ty, wy);
        for (int k = 0; k < 2; ++k) {
            double v = 0;
            for (int a = 0; a < 4; ++a)
                for (int b = 0; b < 4; ++b) {
                    const int c = int(fx) - 1 + a, j = int(fy) - 1 + b;  // lattice (c, j): row H-1-j
                    v += wx[a] * wy[b] * n(c, H - 1 - j, k);
                }
            out[k] = v;
        }
    }
};

// Σ_i N(u_p - u_i; 0, S) over all lattice points u_i = (i + 1/2, j + 1/2), by the Poisson sum
// (the lattice's theta series): Σ_m exp(-2 π² mᵀ S m) cos(2 π m · (u_p - 1/2)). Terms beyond
// |m| = 6 are below exp(-2 π² 0.18 36) = 1e-56 for S >= sigma_h² I.
double latticeSum(const Sym& S, double U, double V) {
    const double fu = U - std::floor(U) - 0.5, fv = V - std::floor(V) - 0.5;
    double sum = 0;
    for (int a = -6; a <= 6; ++a)
        for (int b = -6; b <= 6; ++b)
            sum += std::exp(-2 * kPi * kPi * (S.a * a * a + 2 * S.b * a * b + S.d * b * b)) *
                   std::cos(2 * kPi * (a * fu + b * fv));
    return sum;
}
Sym plusH(const Sym& S, double sh = kSigmaH) { return {S.a + sh * sh, S.b, S.d + sh * sh}; }

// --- The integrator itself ----------------------------------------------------------------------

TEST(GlintReference, AdaptiveGaussKronrodIsExactOnPolynomialsAndResolvesNarrowPeaks) {
    // G7 and K15 both integrate degree <= 13 exactly: one panel, estimate 0.
    for (int k = 0; k <= 13; ++k) {
        int evals = 0;
        const double v = integrateAdaptive([k](double x) { return std::pow(x, k); }, {0.0, 1.0}, 1e-14, 0, &evals);
        EXPECT_NEAR(v, 1.0 / (k + 1), 1e-15) << k;
        EXPECT_EQ(evals, 15) << k;
    }
    // Degree 20: G7 is not exact, K15 is; the estimate forces refinement, the answer stays exact.
    EXPECT_NEAR(integrateAdaptive([](double x) { return std::pow(x, 20); }, {-1.0, 1.0}, 1e-13), 2.0 / 21, 1e-15);
    // A peak 1e-4 wide, with breakpoints around it out to 20 widths (as the reference places
    // them): exact. Negative control: with the outer panels reaching far beyond the peak, every
    // Kronrod node of those misses the tails beyond 6 widths (2e-9 of the mass): the estimate sees
    // nothing. That is why the reference's window ends 20 widths out.
    const double c = 0.3, w = 1e-4;
    auto g = [&](double x) { return std::exp(-0.5 * (x - c) * (x - c) / (w * w)); };
    const double exact = w * std::sqrt(2 * kPi);
    const double v = integrateAdaptive(
        g, {c - 20 * w, c - 6 * w, c - 3 * w, c - 1.5 * w, c + 1.5 * w, c + 3 * w, c + 6 * w, c + 20 * w}, 1e-10);
    EXPECT_LT(relErr(v, exact), 1e-12);
    const double missed = integrateAdaptive(g, {-20.0, c - 6 * w, c - 1.5 * w, c + 1.5 * w, c + 6 * w, 20.0}, 1e-10);
    EXPECT_GT(relErr(missed, exact), 1e-9);
}

TEST(GlintReference, RidgeIntegralMatchesAnalyticConvolution) {
    // ∫ φ(z) N(t; σ z, σ_r²) dz = N(t; 0, σ² + σ_r²). Sweep: σ_r over the supported range, ridge
    // widths σ_r/σ from 1e-5 to infinity (σ = 0), t out to 19 combined standard deviations
    // (exp(-180) of the peak). Measured worst: 2.1e-10 (at 19 sd, the window edge); below 10 sd
    // it is ~3e-11, the conditioning of (t - σ z)/σ_r at σ_r = 1e-5.
    double worst = 0;
    long evals = 0, count = 0;
    for (double sr : {1e-5, 1e-4, 1e-3, 1e-2, 1e-1})
        for (double sg : {0.0, 1e-7, 1e-6, 3e-6, 1e-5, 3e-5, 1e-4, 1e-3, 0.01, 0.1, 0.3, 1.0, 3.0})
            for (double tn : {0.0, 0.3, 1.0, 1.7, 3.0, 5.0, 8.0, 11.0, 15.0, 19.0}) {
                const double v = sg * sg + sr * sr, t = tn * std::sqrt(v);
                int e = 0;
                const double got = ridgeIntegral1D(-t, sg, sr, ElementOptions{}.relTol, &e);
                const double want = std::exp(-0.5 * t * t / v) / std::sqrt(2 * kPi * v);
                worst = std::max(worst, relErr(got, want));
                evals += e;
                ++count;
            }
    EXPECT_LT(worst, 1e-9);
    std::printf("ridge 1D: worst relative error %.2e, %.0f integrand evaluations on average\n", worst,
                double(evals) / count);
    // Beyond the window the value is exactly 0 (documented floor), never garbage.
    EXPECT_EQ(ridgeIntegral1D(1.0, 1e-7, 1e-5), 0.0);
    EXPECT_TRUE(std::isnan(ridgeIntegral1D(0.0, 1.0, 0.0)));
}

// --- Conventions ----------------------------------------------------------------------------------

TEST(GlintReference, NormalMapFromRgbNormalises) {
    const std::vector<float> rgb = {1.0f, 0.5f, 0.5f, 0.5f, 0.5f, 1.0f, 0.75f, 0.25f, 1.0f, 0.5f, 0.5f, 0.5f};
    const NormalMapD m = normalMapFromRgb(rgb, 2, 2);
    ASSERT_EQ(m.nxy.size(), 8u);
    EXPECT_NEAR(m.nxy[0], 1.0, 1e-15);
    EXPECT_NEAR(m.nxy[1], 0.0, 1e-15);
    EXPECT_NEAR(m.nxy[2], 0.0, 1e-15);
    EXPECT_NEAR(m.nxy[3], 0.0, 1e-15);
    const double inv = 1 / std::sqrt(1.5);
    EXPECT_NEAR(m.nxy[4], 0.5 * inv, 1e-7);  // float input: 0.75 and 0.25 are exact
    EXPECT_NEAR(m.nxy[5], -0.5 * inv, 1e-7);
    EXPECT_EQ(m.nxy[6], 0.0);  // zero vector: n.xy = (0, 0)
    EXPECT_EQ(m.nxy[7], 0.0);
    EXPECT_THROW(normalMapFromRgb(rgb, 3, 2), std::invalid_argument);
}

TEST(GlintReference, LatticeElementsAndInterpolantFollowTheConventions) {
    // n.x grows with the column, n.y grows up the image (rows decreasing): J diagonal positive.
    const int W = 8, H = 6;
    const NormalMapD m = makeMap(W, H, [](double U, double V, double& x, double& y) {
        x = 0.01 * U;
        y = 0.02 * V;
    });
    const LatticeElement e = latticeElement(m, 3, 2);  // away from the seam
    EXPECT_NEAR(e.nx, 0.035, 1e-15);
    EXPECT_NEAR(e.ny, 0.05, 1e-15);
    EXPECT_NEAR(e.j00, 0.01, 1e-15);
    EXPECT_NEAR(e.j11, 0.02, 1e-15);
    EXPECT_NEAR(e.j01, 0.0, 1e-15);
    EXPECT_NEAR(e.j10, 0.0, 1e-15);
    // Element (i, j) is texel column i mod W, row H-1-(j mod H); the Jacobian wraps.
    std::mt19937 g(7);
    std::uniform_real_distribution<double> u(-0.6, 0.6);
    NormalMapD r;
    r.width = 5;
    r.height = 4;
    for (int i = 0; i < 40; ++i) r.nxy.push_back(u(g));
    const Tex T{r};
    for (int i = -7; i < 12; ++i)
        for (int j = -6; j < 9; ++j) {
            const int c = ((i % 5) + 5) % 5, row = 3 - ((j % 4) + 4) % 4;
            double n0[2], J[4];
            T.element(c, row, n0, J);
            const LatticeElement le = latticeElement(r, i, j);
            EXPECT_EQ(le.nx, n0[0]);
            EXPECT_EQ(le.ny, n0[1]);
            EXPECT_DOUBLE_EQ(le.j00, J[0]);
            EXPECT_DOUBLE_EQ(le.j01, J[1]);
            EXPECT_DOUBLE_EQ(le.j10, J[2]);
            EXPECT_DOUBLE_EQ(le.j11, J[3]);
            // Catmull-Rom interpolates and its gradient at a lattice point is the central difference.
            double n[2], jac[4];
            interpolantAt(r, i + 0.5, j + 0.5, n, jac);
            EXPECT_NEAR(n[0], n0[0], 1e-15);
            EXPECT_NEAR(n[1], n0[1], 1e-15);
            for (int k = 0; k < 4; ++k) EXPECT_NEAR(jac[k], J[k], 1e-15);
        }
    // Between lattice points it is the cubic-convolution Catmull-Rom (independent formula), and the
    // gradient is its derivative (central differences of the interpolant, step 1e-5).
    for (int k = 0; k < 200; ++k) {
        const double U = 40 * u(g), V = 40 * u(g);
        double n[2], jac[4], ref[2], px[2], mx[2], py[2], my[2];
        interpolantAt(r, U, V, n, jac);
        T.catmullRom(U, V, ref);
        EXPECT_NEAR(n[0], ref[0], 1e-14);
        EXPECT_NEAR(n[1], ref[1], 1e-14);
        const double h = 1e-5;
        T.catmullRom(U + h, V, px);
        T.catmullRom(U - h, V, mx);
        T.catmullRom(U, V + h, py);
        T.catmullRom(U, V - h, my);
        for (int c = 0; c < 2; ++c) {
            EXPECT_NEAR(jac[2 * c], (px[c] - mx[c]) / (2 * h), 1e-8);
            EXPECT_NEAR(jac[2 * c + 1], (py[c] - my[c]) / (2 * h), 1e-8);
        }
    }
}

// --- Constant map ---------------------------------------------------------------------------------

std::vector<Sym> footprintSet() {
    return {
        {0, 0, 0},                   // point
        rotated(2.0, 0.0, 0.0),      // rank 1 along U
        rotated(1.5, 0.0, 0.7),      // rank 1 rotated (λ2 is rounding noise)
        {0.09, 0, 0.09},             // sub-texel
        {1.0, 0, 1.0},               //
        rotated(4.0, 0.5, 2.1),      // anisotropic rotated
        rotated(30.0, 20.0, 0.4),    // large
    };
}

TEST(GlintReference, ConstantMapElementsAreTheLatticeSumTimesTheNormalGaussian) {
    const double n0x = 0.31, n0y = -0.12;
    const NormalMapD m = makeMap(16, 16, [&](double, double, double& x, double& y) {
        x = n0x;
        y = n0y;
    });
    double worst = 0;
    for (const Sym& S : footprintSet())
        for (double sr : {1e-4, 1e-2})
            for (double U : {3.3, 1e6 + 0.71}) {
                const double V = U * 0.37 + 0.05;
                const double sx = n0x + 1.3 * sr, sy = n0y - 0.4 * sr;
                const double got = pndfElements(m, footprint(U, V, S), sx, sy, sr);
                const double want = normalIso(sx - n0x, sy - n0y, sr) * latticeSum(plusH(S), U, V);
                worst = std::max(worst, relErr(got, want));
            }
    // Target 1e-6; what remains is the 1e-14 spatial cut and the quadrature (~1e-10).
    EXPECT_LT(worst, 1e-9);
    std::printf("constant map, elements: worst relative error %.2e\n", worst);
}

TEST(GlintReference, ConstantMapInterpolantIsTheNormalGaussian) {
    const double n0x = -0.2, n0y = 0.45;
    const NormalMapD m = makeMap(16, 8, [&](double, double, double& x, double& y) {
        x = n0x;
        y = n0y;
    });
    double worst = 0;
    for (const Sym& S : footprintSet())
        for (double sr : {1e-4, 1e-2}) {
            const double sx = n0x - 0.7 * sr, sy = n0y + 2.2 * sr;
            const double got = pndfInterpolant(m, footprint(1e6 + 0.3, 5.9, S), sx, sy, sr);
            worst = std::max(worst, relErr(got, normalIso(sx - n0x, sy - n0y, sr)));
        }
    // Exact but for the footprint's truncation (1e-14) and Gauss-Legendre on Gaussian leaves.
    EXPECT_LT(worst, 1e-9);
    std::printf("constant map, interpolant: worst relative error %.2e\n", worst);
}

// --- Linear map -------------------------------------------------------------------------------------
// n(u) = n0 + A (u - u0) on a 128² map, queried at its centre with footprints whose 1e-14
// windows (plus the 2-texel Catmull-Rom support) stay inside, so the wrap seam never enters.
// (Values of n far from the centre exceed 1 for the larger A: only the xy algebra matters here.)
//  - Interpolant: Catmull-Rom reproduces linear functions, so exactly
//        D = N(s; n(u_p), A Sigma_p Aᵀ + sigma_r² I).
//  - Elements: n_i + J_i (u - u_i) = n(u) for every element, so D_elem = ∫ G_p N(s; n(u)) W(u) du
//    with W(u) = Σ_i N(u; u_i, sigma_h²) the lattice ripple. G_p(u) N(s; n(u)) = D_interp N(u; mu*, Sigma*)
//    (Gaussian conditioning: mu* = u_p + Sigma_p Aᵀ C⁻¹ (s - n(u_p)), Sigma* = Sigma_p - Sigma_p Aᵀ C⁻¹ A Sigma_p),
//    and W has the Fourier series Σ_m exp(-2 π² sigma_h² |m|²) e^{2 π i m·(u - 1/2)}, so exactly
//        D_elem = D_interp Σ_m exp(-2 π² mᵀ (sigma_h² I + Sigma*) m) cos(2 π m·(mu* - 1/2)).
//    Note the damping is by Sigma*, the spread of u given s, NOT by Sigma_p: when sigma_r << |A| sigma_h
//    the ridge pins u and the ripple (±5.7% per axis) survives any footprint pointwise in s; only
//    integrals over s (energy) are damped by exp(-2 π² sigma_p²) (ElementsIntegrateOverS...).

struct LinearExpect {
    double interp, elem, elemWide;  // elemWide: sigma_h = 0.7 (the kernel's choice, GLINT_SIGMA_H)
};
constexpr double kWideSigmaH = 0.7;

// Footprint as a factor, Sigma_p = L Lᵀ with L = R(th) diag(a, b): the expectations below use L
// directly, so a rank-1 footprint (b = 0) is exactly rank 1 here while the reference sees the
// rounded entries (whose rounding-level minor eigenvalue it zeroes, see the header). With
// B = A L:  C = B Bᵀ + sr² I,  det C = sr⁴ + sr² |B|_F² + det(B)²,  rᵀ C⁻¹ r = (sr² |r|² + |Bᵀ r⊥|²) / det C,
// Sigma* = sr² L (BᵀB + sr² I)⁻¹ Lᵀ,  mu* = u_p + L (BᵀB + sr² I)⁻¹ Bᵀ r  (push-through forms,
// free of the cancellation that det(A Sigma_p Aᵀ + sr²) suffers at sr = 1e-5 and rank-1 Sigma_p).
struct Factor {
    double l[4];  // [[l00, l01], [l10, l11]]
    Sym sigma() const { return {l[0] * l[0] + l[1] * l[1], l[0] * l[2] + l[1] * l[3], l[2] * l[2] + l[3] * l[3]}; }
};
Factor factor(double a, double b, double th) {
    const double c = std::cos(th), s = std::sin(th);
    return {{c * a, -s * b, s * a, c * b}};
}

LinearExpect linearExpected(const double A[4], const Factor& F, double sr, double mx, double my, double U, double V,
                            double sx, double sy) {
    const double* L = F.l;
    const double B[4] = {A[0] * L[0] + A[1] * L[2], A[0] * L[1] + A[1] * L[3], A[2] * L[0] + A[3] * L[2],
                         A[2] * L[1] + A[3] * L[3]};
    const double sr2 = sr * sr;
    const double detB = B[0] * B[3] - B[1] * B[2];
    const double frob = B[0] * B[0] + B[1] * B[1] + B[2] * B[2] + B[3] * B[3];
    const double detC = sr2 * sr2 + sr2 * frob + detB * detB;
    const double rx = sx - mx, ry = sy - my;
    const double btx = B[0] * -ry + B[2] * rx, bty = B[1] * -ry + B[3] * rx;  // Bᵀ r⊥
    const double q = (sr2 * (rx * rx + ry * ry) + btx * btx + bty * bty) / detC;
    LinearExpect e;
    e.interp = std::exp(-0.5 * q) / (2 * kPi * std::sqrt(detC));
    // M = BᵀB + sr² I (SPD, det = detC), M⁻¹ = adj(M) / detC
    const double m00 = B[0] * B[0] + B[2] * B[2] + sr2, m01 = B[0] * B[1] + B[2] * B[3];
    const double m11 = B[1] * B[1] + B[3] * B[3] + sr2;
    const double i00 = m11 / detC, i01 = -m01 / detC, i11 = m00 / detC;
    const double brx = B[0] * rx + B[2] * ry, bry = B[1] * rx + B[3] * ry;  // Bᵀ r
    const double zx = i00 * brx + i01 * bry, zy = i01 * brx + i11 * bry;
    const double mux = U + L[0] * zx + L[1] * zy, muy = V + L[2] * zx + L[3] * zy;
    // L M⁻¹ Lᵀ
    const double t00 = L[0] * i00 + L[1] * i01, t01 = L[0] * i01 + L[1] * i11;
    const double t10 = L[2] * i00 + L[3] * i01, t11 = L[2] * i01 + L[3] * i11;
    const Sym Ss{sr2 * (t00 * L[0] + t01 * L[1]), sr2 * (t00 * L[2] + t01 * L[3]), sr2 * (t10 * L[2] + t11 * L[3])};
    e.elem = e.interp * latticeSum(plusH(Ss), mux, muy);
    e.elemWide = e.interp * latticeSum(plusH(Ss, kWideSigmaH), mux, muy);
    return e;
}

TEST(GlintReference, LinearMapMatchesClosedFormsIncludingTheLatticeRipple) {
    const int N = 128;
    const double u0x = 64.0, u0y = 64.0, n0x = 0.1, n0y = -0.2;
    std::mt19937 g(2024);
    std::normal_distribution<double> nd;
    std::uniform_real_distribution<double> ud(0, 1);
    double worstI = 0, worstE = 0, worstW = 0, maxRipple = 0, maxRippleWide = 0;
    int cases = 0;
    for (int trial = 0; trial < 12; ++trial) {
        const double scale = trial % 3 == 0 ? 0.3 : 0.03;
        double A[4] = {scale * nd(g), scale * nd(g), scale * nd(g), scale * nd(g)};
        if (trial % 4 == 1) {  // rank 1 (a brushed map): A = a bᵀ
            const double a0 = nd(g), a1 = nd(g), b0 = nd(g), b1 = nd(g);
            A[0] = scale * a0 * b0;
            A[1] = scale * a0 * b1;
            A[2] = scale * a1 * b0;
            A[3] = scale * a1 * b1;
        }
        const NormalMapD m = makeMap(N, N, [&](double U, double V, double& x, double& y) {
            x = n0x + A[0] * (U - u0x) + A[1] * (V - u0y);
            y = n0y + A[2] * (U - u0x) + A[3] * (V - u0y);
        });
        const std::vector<Factor> fps = {factor(1.0 + 1.5 * ud(g), 1.0 + 0.5 * ud(g), kPi * ud(g)),
                                         factor(0.5 + 1.5 * ud(g), 0.0, kPi * ud(g)), factor(0, 0, 0)};
        for (const Factor& F : fps)
            for (double sr : {1e-2, 1e-3, 1e-4, 1e-5}) {
                const double U = u0x + 3 * (ud(g) - 0.5), V = u0y + 3 * (ud(g) - 0.5);
                const double mx = n0x + A[0] * (U - u0x) + A[1] * (V - u0y);
                const double my = n0y + A[2] * (U - u0x) + A[3] * (V - u0y);
                // s ~ N(n(u_p), C) = n(u_p) + A L xi + sr eta, clipped to 2 sd per variate
                double xi[4];
                for (double& x : xi) x = std::clamp(nd(g), -2.0, 2.0);
                const double* L = F.l;
                const double lx = L[0] * xi[0] + L[1] * xi[1], ly = L[2] * xi[0] + L[3] * xi[1];
                const double sx = mx + A[0] * lx + A[1] * ly + sr * xi[2];
                const double sy = my + A[2] * lx + A[3] * ly + sr * xi[3];
                const LinearExpect e = linearExpected(A, F, sr, mx, my, U, V, sx, sy);
                const FootprintD fp = footprint(U, V, F.sigma());
                const double di = pndfInterpolant(m, fp, sx, sy, sr);
                const double de = pndfElements(m, fp, sx, sy, sr);
                const double dw = pndfElements(m, fp, sx, sy, sr, kWideSigmaH);
                worstI = std::max(worstI, relErr(di, e.interp));
                worstW = std::max(worstW, relErr(dw, e.elemWide));
                maxRippleWide = std::max(maxRippleWide, std::fabs(e.elemWide / e.interp - 1));
                worstE = std::max(worstE, relErr(de, e.elem));
                maxRipple = std::max(maxRipple, std::fabs(e.elem / e.interp - 1));
                ++cases;
            }
    }
    // Elements: target 1e-6; the reference's quadrature is ~1e-10 (RidgeIntegral test).
    EXPECT_LT(worstE, 1e-8);
    EXPECT_LT(worstW, 1e-8);
    // Interpolant: with n linear every leaf integrand is an exact Gaussian in u spanning <= 1
    // standard deviation, which 4x4 Gauss-Legendre integrates to ~1e-11 (measured); the general
    // (curved) accuracy is measured against a dense grid below.
    EXPECT_LT(worstI, 1e-8);
    // The ripple is real pointwise: it must show up (several % for full-rank A at small sigma_r).
    EXPECT_GT(maxRipple, 0.02);
    std::printf("linear map (%d cases): interpolant worst %.2e, elements worst %.2e (sigma_h 0.7: %.2e); "
                "D_elem/D_interp - 1 up to %.3f (sigma_h 0.7: %.1e)\n",
                cases, worstI, worstE, worstW, maxRipple, maxRippleWide);
}

// --- Element sum against the definition, by brute force --------------------------------------------

TEST(GlintReference, ElementsMatchBruteForceQuadratureOfTheDefinition) {
    // Each element's 2D integral over u of footprint x spatial Gaussian x normal Gaussian, on a
    // composite 6-point Gauss-Legendre grid over u_i ± 8.5 sigma_h (the spatial Gaussian is below
    // exp(-36) outside): no whitening, no SVD, no product identity; elements and Jacobians from the
    // raw array of a small wrapped map. sigma_r = 0.04 against |J| <~ 0.3: the ridge is >= 0.13
    // texel wide, panels are 0.14 (50 per axis; 80 changes the sums by < 1e-13, checked). Measured
    // agreement 3e-13.
    const NormalMapD m = smoothRandomMap(5, 4, 0.3, 11);
    const Tex T{m};
    const double sr = 0.04;
    const Sym P = rotated(0.6, 0.35, 0.8);
    const double U = 17.37, V = -3.81;
    double gx[6], gw[6];
    {
        const double x3[3] = {0.2386191860831969, 0.6612093864662645, 0.9324695142031521};
        const double w3[3] = {0.4679139345726910, 0.3607615730481386, 0.1713244923791704};
        for (int k = 0; k < 3; ++k) {
            gx[k] = -x3[k];
            gx[k + 3] = x3[k];
            gw[k] = gw[k + 3] = w3[k];
        }
    }
    const double Pd = det(P);
    auto Gp = [&](double du, double dv) {
        return std::exp(-0.5 * (P.d * du * du - 2 * P.b * du * dv + P.a * dv * dv) / Pd) / (2 * kPi * std::sqrt(Pd));
    };
    const int panels = 50;
    for (const auto& s : std::vector<std::pair<double, double>>{{0.05, -0.02}, {-0.1, 0.12}}) {
        double brute = 0;
        const double half = 8.5 * kSigmaH;
        const double ph = 2 * half / panels;
        const double wmax = 1 / (2 * kPi * std::sqrt(det(plusH(P))));
        for (int i = int(std::floor(U)) - 10; i <= int(std::floor(U)) + 10; ++i)
            for (int j = int(std::floor(V)) - 10; j <= int(std::floor(V)) + 10; ++j) {
                const double ux = i + 0.5, uy = j + 0.5;
                if (normal2(U - ux, V - uy, plusH(P)) < 1e-14 * wmax) continue;  // the reference's element set
                const int c = ((i % 5) + 5) % 5, r = 3 - ((j % 4) + 4) % 4;
                double n0[2], J[4];
                T.element(c, r, n0, J);
                double acc = 0;
                for (int pa = 0; pa < panels; ++pa)
                    for (int ka = 0; ka < 6; ++ka) {
                        const double x = -half + ph * (pa + 0.5 + 0.5 * gx[ka]);
                        for (int pb = 0; pb < panels; ++pb)
                            for (int kb = 0; kb < 6; ++kb) {
                                const double y = -half + ph * (pb + 0.5 + 0.5 * gx[kb]);
                                const double nx = n0[0] + J[0] * x + J[1] * y, ny = n0[1] + J[2] * x + J[3] * y;
                                acc += gw[ka] * gw[kb] * Gp(ux + x - U, uy + y - V) *
                                       std::exp(-0.5 * (x * x + y * y) / (kSigmaH * kSigmaH)) *
                                       normalIso(s.first - nx, s.second - ny, sr);
                            }
                    }
                brute += acc * (0.5 * ph) * (0.5 * ph) / (2 * kPi * kSigmaH * kSigmaH);
            }
        const double got = pndfElements(m, footprint(U, V, P), s.first, s.second, sr);
        EXPECT_LT(relErr(got, brute), 1e-10) << s.first << " " << s.second;
    }
}

TEST(GlintReference, PointFootprintElementsAreTheDirectSum) {
    // Sigma_p = 0: no integral is left, D = Σ_i N(u_p - u_i; 0, sigma_h²) N(s; n_i + J_i (u_p - u_i), sigma_r²).
    const NormalMapD m = smoothRandomMap(7, 6, 0.8, 5);
    const Tex T{m};
    const double fu = 2.25, fv = 0.625;  // binary fractions: fu + 999999 is exact
    ASSERT_EQ(std::floor(fu), 2.0);
    for (double sr : {1e-4, 1e-2}) {
        // s near the nearest element's prediction (element (2, 0): u_p - u_i = (-0.25, 0.125)), so
        // that at sigma_r = 1e-4 the value is not all exponentially small
        double nn[2], Jn[4];
        T.element(2, 5, nn, Jn);
        const double sx = nn[0] + Jn[0] * -0.25 + Jn[1] * 0.125 + 0.5 * sr;
        const double sy = nn[1] + Jn[2] * -0.25 + Jn[3] * 0.125;
        double want = 0;
        for (int i = -5; i <= 8; ++i)
            for (int j = -5; j <= 6; ++j) {
                const double dx = fu - (i + 0.5), dy = fv - (j + 0.5);
                const int c = ((i % 7) + 7) % 7, r = 5 - ((j % 6) + 6) % 6;
                double n0[2], J[4];
                T.element(c, r, n0, J);
                want += normalIso(dx, dy, kSigmaH) *
                        normalIso(sx - (n0[0] + J[0] * dx + J[1] * dy), sy - (n0[1] + J[2] * dx + J[3] * dy), sr);
            }
        EXPECT_LT(relErr(pndfElements(m, footprint(fu, fv, {}), sx, sy, sr), want), 1e-12) << sr;
        // the same point a whole number of maps away, near U = 1e6 (7 * 142857 = 999999)
        const double far = pndfElements(m, footprint(fu + 999999.0, fv - 6 * 83333.0, {}), sx, sy, sr);
        EXPECT_LT(relErr(far, want), 1e-12) << sr;
    }
}

// --- Normalisation, pruning, wrapping ---------------------------------------------------------------

TEST(GlintReference, ElementsIntegrateOverSToTheSpatialWeight) {
    // ∫_{R²} D_elem(s) ds = Σ_i w_i = latticeSum (each element's normal factor is a density in s).
    // Tensor quadrature over s: composite 8-point Gauss-Legendre, panels 3 sigma_r wide (error
    // ~1e-9 per panel on a Gaussian of width sigma_r, less on the wider ones), over the map's
    // normal range ± 0.6: element spreads sqrt(sigma_r² + |J|² eig(Sigma_u)) are <= 0.07, and
    // the means m_i = n_i + J_i K Δ_i leave the range by <= 0.15 |K Δ| <= 0.13 for the elements
    // within 2 Mahalanobis units (farther ones weigh < exp(-2) as much and shift < 0.45 at the
    // 1e-14 cut): > 6 spreads of margin for all that matters, tails < 1e-8.
    const NormalMapD m = smoothRandomMap(8, 8, 0.15, 3);
    const double sr = 0.05;
    const Sym P = rotated(0.5, 0.3, 0.4);
    const double U = 3.7, V = 5.2;
    double lo[2] = {1, 1}, hi[2] = {-1, -1};
    for (size_t t = 0; t < m.nxy.size(); ++t) {
        lo[t % 2] = std::min(lo[t % 2], m.nxy[t]);
        hi[t % 2] = std::max(hi[t % 2], m.nxy[t]);
    }
    const double x8[4] = {0.1834346424956498, 0.5255324099163290, 0.7966664774136267, 0.9602898564975363};
    const double w8[4] = {0.3626837833783620, 0.3137066458778873, 0.2223810344533745, 0.1012285362903763};
    std::vector<double> nodes[2], weights[2];
    for (int k = 0; k < 2; ++k) {
        const double a = lo[k] - 0.6, b = hi[k] + 0.6;
        const int panels = int(std::ceil((b - a) / (3 * sr)));
        const double h = (b - a) / panels;
        for (int p = 0; p < panels; ++p)
            for (int q = 0; q < 8; ++q) {
                const double x = q < 4 ? -x8[q] : x8[q - 4], w = q < 4 ? w8[q] : w8[q - 4];
                nodes[k].push_back(a + h * (p + 0.5 + 0.5 * x));
                weights[k].push_back(0.5 * h * w);
            }
    }
    double total = 0;
    for (size_t i = 0; i < nodes[0].size(); ++i)
        for (size_t j = 0; j < nodes[1].size(); ++j)
            total += weights[0][i] * weights[1][j] * pndfElements(m, footprint(U, V, P), nodes[0][i], nodes[1][j], sr);
    const double E = latticeSum(plusH(P), U, V);
    EXPECT_LT(relErr(total, E), 1e-6) << total << " vs " << E;
    std::printf("normalisation: ∫ D_elem ds = %.10f, lattice sum %.10f (ripple %.2e at this sub-texel footprint)\n",
                total, E, E - 1);
}

TEST(GlintReference, PruningChangesNothing) {
    const NormalMapD m = smoothRandomMap(32, 32, 0.6, 9);
    ElementOptions all;
    all.prune = false;
    std::mt19937 g(4);
    std::uniform_real_distribution<double> u(-0.3, 0.3);
    for (const Sym& P : {Sym{0, 0, 0}, rotated(2.0, 0.0, 0.3), rotated(3.0, 1.0, 1.0)})
        for (double sr : {1e-4, 1e-2}) {
            const double sx = u(g), sy = u(g);
            QueryStats a, b;
            const double pruned = pndfElements(m, footprint(7.1, 100.3, P), sx, sy, sr, ElementOptions{}, &a);
            const double full = pndfElements(m, footprint(7.1, 100.3, P), sx, sy, sr, all, &b);
            EXPECT_LE(std::fabs(pruned - full), 1e-12 * full) << pruned << " " << full;
            EXPECT_EQ(a.candidates, b.candidates);
        }
}

NormalMapD roll(const NormalMapD& m, int dc, int dr) {
    NormalMapD r = m;
    for (int row = 0; row < m.height; ++row)
        for (int c = 0; c < m.width; ++c)
            for (int k = 0; k < 2; ++k) {
                const int oc = ((c - dc) % m.width + m.width) % m.width, orow = ((row - dr) % m.height + m.height) % m.height;
                r.nxy[2 * (row * m.width + c) + k] = m.nxy[2 * (orow * m.width + oc) + k];
            }
    return r;
}

TEST(GlintReference, TilingAndRolledMapsGiveTheSameValue) {
    const NormalMapD m = smoothRandomMap(32, 16, 0.5, 21);
    const NormalMapD rolled = roll(m, 5, 3);  // texel (c, r) moves to (c + 5, r + 3): U + 5, V - 3
    for (const Sym& P : {Sym{0, 0, 0}, rotated(1.5, 0.0, 0.9), rotated(2.0, 0.7, 2.0)})
        for (double sr : {1e-4, 3e-3}) {
            // binary fractions, so that U + 1e6 is the same point exactly (a decimal 10.3 + 1e6 is
            // off by up to 6e-11 texel, which moves D by ~1e-7 relative at sigma_r = 1e-4)
            const double U = 10.25, V = 2.6875;
            double n[2];
            interpolantAt(m, U, V, n);
            const double sx = n[0] + 0.3 * sr, sy = n[1] - 0.2 * sr;
            const FootprintD a = footprint(U, V, P);
            const FootprintD far = footprint(U + 31250.0 * 32, V - 62500.0 * 16, P);  // U ~ 1e6
            const FootprintD moved = footprint(U + 5, V - 3, P);
            const double de = pndfElements(m, a, sx, sy, sr);
            EXPECT_LT(relErr(pndfElements(m, far, sx, sy, sr), de), 1e-12);
            EXPECT_LT(relErr(pndfElements(rolled, moved, sx, sy, sr), de), 1e-12);
            const double di = pndfInterpolant(m, a, sx, sy, sr);
            EXPECT_LT(relErr(pndfInterpolant(m, far, sx, sy, sr), di), 1e-12);
            EXPECT_LT(relErr(pndfInterpolant(rolled, moved, sx, sy, sr), di), 1e-12);
        }
}

// --- Interpolant against an independent dense grid --------------------------------------------------

TEST(GlintReference, InterpolantMatchesDenseGridQuadrature) {
    // D = ∫ G_p(u) N(s; n(u), sigma_r²) du on a composite 4-point Gauss-Legendre grid aligned with
    // the cells (Catmull-Rom is polynomial per cell), panel 1/16 texel, over u_p ± 8.1 sigma_p, with
    // the test's own cubic-convolution Catmull-Rom. sigma_r = 0.03 against |J| <= ~0.4: the ridge
    // is >= 0.07 texel wide, about one panel.
    const NormalMapD m = smoothRandomMap(6, 6, 0.8, 17);
    const Tex T{m};
    const double sr = 0.03, U = 2.2, V = 40.6;
    const Sym P = rotated(0.7, 0.5, 0.3);
    const double g4x[2] = {0.3399810435848563, 0.8611363115940526}, g4w[2] = {0.6521451548625461, 0.3478548451374538};
    const double Pd = det(P);
    const int sub = 16;
    const double R = 8.1 * 0.7;
    for (const auto& s : std::vector<std::pair<double, double>>{{0.0, 0.0}, {0.15, -0.1}, {-0.2, 0.25}}) {
        double sum = 0;
        for (int ci = int(std::floor(U - R)) - 1; ci <= int(std::floor(U + R)) + 1; ++ci)
            for (int cj = int(std::floor(V - R)) - 1; cj <= int(std::floor(V + R)) + 1; ++cj)
                for (int a = 0; a < sub; ++a)
                    for (int b = 0; b < sub; ++b)
                        for (int ka = 0; ka < 4; ++ka)
                            for (int kb = 0; kb < 4; ++kb) {
                                const double xa = ka < 2 ? -g4x[ka] : g4x[ka - 2], wa = g4w[ka % 2];
                                const double xb = kb < 2 ? -g4x[kb] : g4x[kb - 2], wb = g4w[kb % 2];
                                const double x = ci + 0.5 + (a + 0.5 + 0.5 * xa) / sub;
                                const double y = cj + 0.5 + (b + 0.5 + 0.5 * xb) / sub;
                                const double du = x - U, dv = y - V;
                                const double q = (P.d * du * du - 2 * P.b * du * dv + P.a * dv * dv) / Pd;
                                if (q > 2 * std::log(1e14)) continue;  // the reference's window
                                double n[2];
                                T.catmullRom(x, y, n);
                                sum += wa * wb * std::exp(-0.5 * q) * normalIso(s.first - n[0], s.second - n[1], sr);
                            }
        sum *= (0.5 / sub) * (0.5 / sub) / (2 * kPi * std::sqrt(Pd));
        // Defaults (kappa 3, 8x8 Gauss, <= 1 footprint sd per leaf): target 1e-3, measured
        // <= 9e-9. Tightened options converge onto the grid (itself converged to ~1e-11: they
        // agree to 9e-12).
        const double dflt = pndfInterpolant(m, footprint(U, V, P), s.first, s.second, sr);
        InterpolantOptions tight;
        tight.kappa = 0.25;
        tight.order = 6;
        tight.maxMahalanobis = 0.5;
        const double fine = pndfInterpolant(m, footprint(U, V, P), s.first, s.second, sr, tight);
        EXPECT_LT(relErr(dflt, sum), 1e-7) << s.first << " " << s.second;
        EXPECT_LT(relErr(fine, sum), 1e-10) << s.first << " " << s.second;
    }
}

TEST(GlintReference, BrushedMapAreaIntegralReducesToTheLineIntegral) {
    // n depends on U only (a curved brushed map: Catmull-Rom of a V-constant field stays
    // V-constant), so integrating over V leaves the footprint's U-marginal: D for any Sigma_p
    // equals D for the line footprint along U with variance Sigma_p,00. The two run through
    // different code (area patches with ridge leaves vs the 1D line path), down to sigma_r = 1e-5.
    const int W = 64;
    const NormalMapD m = makeMap(W, 8, [&](double U, double, double& x, double& y) {
        x = 0.35 * std::sin(2 * kPi * 3 * U / W) + 0.1 * std::cos(2 * kPi * 7 * U / W);
        y = 0.2 * std::cos(2 * kPi * 2 * U / W);
    });
    std::mt19937 g(99);
    std::uniform_real_distribution<double> ud(0, 1);
    double worst = 0;
    for (double sr : {1e-2, 1e-3, 1e-4, 1e-5})
        for (int k = 0; k < 3; ++k) {
            const Sym P = rotated(1.0 + 2.5 * ud(g), 0.5 + 0.5 * ud(g), kPi * ud(g));
            const double U = 100 * ud(g), V = 100 * ud(g);
            double n[2];
            interpolantAt(m, U + 0.7 * std::sqrt(P.a), V, n);
            const double sx = n[0] + sr * (ud(g) - 0.5), sy = n[1] + sr * (ud(g) - 0.5);
            const double area = pndfInterpolant(m, footprint(U, V, P), sx, sy, sr);
            const double line = pndfInterpolant(m, footprint(U, V, {P.a, 0, 0}), sx, sy, sr);
            worst = std::max(worst, relErr(area, line));
        }
    // Both paths are converged far below the interpolant's 1e-3 target; measured 1e-8 or better.
    EXPECT_LT(worst, 1e-6);
    std::printf("brushed map: area vs line footprint, worst relative difference %.2e\n", worst);
}

TEST(GlintReference, PeriodisedFootprintEqualsTheWindowSum) {
    // Footprints covering a 16x16 map many times: one period against the periodised weight (by
    // images or by the Poisson sum) against the plain sum over the whole window. The weights are
    // exact to ~1e-14, the subdivisions differ (the window path splits every image anew), each is
    // good to ~1e-8 at the defaults: tolerance 1e-7 (measured agreement 2e-14).
    const NormalMapD m = smoothRandomMap(16, 16, 0.3, 41);
    struct Case {
        Sym P;
        const char* path;
    };
    const Case cases[] = {{rotated(8.0, 6.0, 0.6), "fourier"}, {rotated(30.0, 0.4, 0.3), "images"}};
    InterpolantOptions window;
    window.periodise = false;
    for (const Case& c : cases)
        for (double sr : {0.03, 3e-3}) {
            double n[2];
            interpolantAt(m, 3.3, 7.1, n);
            QueryStats a, b;
            const double per = pndfInterpolant(m, footprint(1e6 + 3.3, 7.1, c.P), n[0], n[1], sr, InterpolantOptions{}, &a);
            const double win = pndfInterpolant(m, footprint(1e6 + 3.3, 7.1, c.P), n[0], n[1], sr, window, &b);
            EXPECT_STREQ(a.path, c.path);
            EXPECT_STREQ(b.path, "window");
            EXPECT_LT(relErr(per, win), 1e-7) << c.path << " " << sr;
        }
}

// --- Degenerate input ---------------------------------------------------------------------------------

TEST(GlintReference, DegenerateInputsAreFiniteAndContinuous) {
    const NormalMapD m = smoothRandomMap(16, 16, 0.6, 31);
    const Tex T{m};
    const double U = 4.4, V = 9.9;
    // Point footprint: the interpolant is the normal Gaussian at n(u_p). The two Catmull-Rom
    // evaluations differ by ~1e-16 in n, which moves the Gaussian by |s - n| 1e-16 / sigma_r²
    // ~ 1e-11 relative at sigma_r = 1e-5: tolerance 1e-10.
    double n[2];
    T.catmullRom(U, V, n);
    for (double sr : {1e-5, 1e-3}) {
        const double sx = n[0] + sr, sy = n[1] - 0.5 * sr;
        EXPECT_LT(relErr(pndfInterpolant(m, footprint(U, V, {}), sx, sy, sr), normalIso(sx - n[0], sy - n[1], sr)),
                  1e-10);
    }
    // Rank-1 footprint = limit of thin full-rank ones. The thin one's extra spread, eps = 2e-3
    // texel times |J| <= ~0.5, is <= 1e-3 against sigma_r = 0.05: D moves by O((1e-3/0.05)²) = 4e-4
    // relative at most. (Axis-aligned, so the full-rank path stays cheap.)
    {
        const double sr = 0.05;
        const double sx = n[0] + 0.02, sy = n[1];
        const double line = pndfInterpolant(m, footprint(U, V, {2.0, 0, 0}), sx, sy, sr);
        const double thin = pndfInterpolant(m, footprint(U, V, {2.0, 0, 4e-6}), sx, sy, sr);
        EXPECT_LT(relErr(thin, line), 4e-4);
        const double eLine = pndfElements(m, footprint(U, V, {2.0, 0, 0}), sx, sy, sr);
        const double eThin = pndfElements(m, footprint(U, V, {2.0, 0, 4e-6}), sx, sy, sr);
        EXPECT_LT(relErr(eThin, eLine), 4e-4);
        // Far thinner (sigma_2 = 1e-6, rotated): integrating across it would change D by
        // ~(1e-6 |J| / sigma_r)² ~ 1e-10, so the interpolant takes the line path (exactly the
        // rank-1 computation but for the eigen-decomposition's rounding).
        QueryStats st;
        const double rot = pndfInterpolant(m, footprint(U, V, rotated(1.4, 1e-6, 0.7)), sx, sy, sr, {}, &st);
        EXPECT_STREQ(st.path, "line");
        EXPECT_LT(relErr(rot, pndfInterpolant(m, footprint(U, V, rotated(1.4, 0.0, 0.7)), sx, sy, sr)), 1e-9);
    }
    // Finite and non-negative over awkward queries: tiny sigma_r, |s| at and beyond 1, huge and
    // singular footprints, J = 0 (a constant map).
    const NormalMapD flat = makeMap(4, 4, [](double, double, double& x, double& y) { x = y = 0; });
    for (const NormalMapD* map : {&m, &flat})
        for (const Sym& P : {Sym{}, rotated(3, 0, 0.2), rotated(100, 0, 1.1), rotated(5, 2, 0.5)})
            for (double sr : {1e-5, 1e-2})
                for (double s : {0.0, 0.999999, 1.0, 1.1}) {
                    const double de = pndfElements(*map, footprint(1e6 + 0.5, 3.25, P), s, 0.0, sr);
                    EXPECT_TRUE(std::isfinite(de) && de >= 0) << de;
                    const double di = pndfInterpolant(*map, footprint(1e6 + 0.5, 3.25, P), s, 0.0, sr);
                    EXPECT_TRUE(std::isfinite(di) && di >= 0) << di;
                }
    // Invalid input: NaN, never a silent number.
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_TRUE(std::isnan(pndfElements(m, footprint(nan, 0, {}), 0, 0, 0.01)));
    EXPECT_TRUE(std::isnan(pndfElements(m, footprint(0, 0, {1, 2, 1}), 0, 0, 0.01)));  // not PSD
    EXPECT_TRUE(std::isnan(pndfElements(m, footprint(0, 0, {}), 0, 0, 0.0)));
    EXPECT_TRUE(std::isnan(pndfInterpolant(m, footprint(0, nan, {}), 0, 0, 0.01)));
    EXPECT_TRUE(std::isnan(pndfInterpolant(NormalMapD{}, footprint(0, 0, {}), 0, 0, 0.01)));
}

}  // namespace
}  // namespace kettle::reference
