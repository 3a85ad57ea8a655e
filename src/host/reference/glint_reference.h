// Double-precision host reference for the glint P-NDF D(s) (docs: /work/shared/design/glints.md).
// It is the witness the OpenCL glint kernel is held against, so it is written from the definitions
// and never from the kernel's closed form: the normal-space factor of every element is integrated
// by adaptive quadrature, and the interpolant P-NDF is a brute-force integral over the footprint.
// Standard library only.
//
// Conventions (shared with the kernel):
//  - Normal map: width W x height H texels of unit tangent-space normals; only n.xy is used,
//    stored row-major from the TOP image row (row 0 = top = v near 1). Tangent x runs along +U
//    (columns increasing), y along +V (rows DEcreasing, i.e. up the image).
//  - Texel space: U = u * W, V = v * H (times tiling). Texel (column c, row r) has its lattice
//    point at (c + 0.5, (H-1-r) + 0.5). The map wraps in both axes. Unwrapped lattice indices
//    (i, j) name the point (i + 0.5, j + 0.5): column i mod W, row H-1-(j mod H). Footprint
//    centres may be anywhere (U ~ 1e6 with tiling); all offsets are formed as integer + fraction.
//  - Element per lattice point (spacing 1 texel): n_i = map xy, Jacobian by wrapped central
//    differences, J = [[dnx/dU, dnx/dV], [dny/dU, dny/dV]],
//      dn/dU = (n(c+1, r) - n(c-1, r)) / 2,   dn/dV = (n(c, r-1) - n(c, r+1)) / 2.
//  - Element P-NDF (a_i = 1):
//      D_elem(s) = sum_i ∫ N(u; u_p, Sigma_p) N(u; u_i, sigma_h² I) N(s; n_i + J_i (u - u_i), sigma_r² I) du
//  - Interpolant P-NDF, n(u) = Catmull-Rom bicubic of n.xy over the lattice points (wrapping):
//      D_interp(s) = ∫ N(u; u_p, Sigma_p) N(s; n(u), sigma_r² I) du
//    Catmull-Rom interpolates (n(u_i) = n_i) and its gradient at a lattice point is exactly the
//    central difference above, so the elements are the interpolant's first-order Taylor pieces.
//  - Sigma_p is in texel² and may be singular (zero: a point footprint; rank 1: a line). An
//    eigenvalue below 1e-15 of the largest is rounding noise of a rank-deficient input
//    (s00 s11 - s01² carries an error of about 2 eps s00 s11) and is taken as exactly zero.
//  - Invalid input (non-finite values, sigma_r <= 0, Sigma_p not positive semi-definite, empty
//    map) gives NaN.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace kettle::reference {

inline constexpr double kDefaultSigmaH = 0.42466090014400953;  // 1 / sqrt(8 ln 2): FWHM = 1 texel

struct NormalMapD {
    int width = 0, height = 0;
    std::vector<double> nxy;  // 2 per texel (n.x, n.y), row-major from the top row
};

// n = normalize(2 rgb - 1) per texel, in double; rgb holds 3 floats per texel, row-major from the
// top row. A texel whose 2 rgb - 1 is the zero vector gets n.xy = (0, 0).
NormalMapD normalMapFromRgb(const std::vector<float>& rgb, int width, int height);

// Footprint in TEXEL space: centre (u, v) = (U, V) as above, covariance [[s00, s01], [s01, s11]].
struct FootprintD {
    double u = 0, v = 0;
    double s00 = 0, s01 = 0, s11 = 0;
};

// Work counters, for cost reports and tests (accumulated over calls).
struct QueryStats {
    std::int64_t candidates = 0;      // elements in the spatial window / interpolant cells or line segments visited
    std::int64_t evaluated = 0;       // elements integrated (after pruning) / interpolant leaves integrated
    std::int64_t integrandEvals = 0;  // integrand evaluations in total
    // pndfInterpolant's route: "point", "line", "window", "images" or "fourier" (the last two
    // integrate one period of the map against the periodised footprint, see the .cpp)
    const char* path = "";
};

struct ElementOptions {
    double sigmaH = kDefaultSigmaH;
    // Skip elements by a rigorous upper bound on their contribution once the bounds of all the
    // remaining ones sum to below 1e-13 of the accumulated value (see the .cpp). false: integrate
    // every element of the spatial window.
    bool prune = true;
    // Per 1D quadrature, on the estimate |K15 - G7| (pessimistic: once it is below 1e-7 the K15
    // value of these Gaussian-product integrands is good to ~1e-12; tested).
    double relTol = 1e-7;
};

// Element-model P-NDF. Elements: every lattice point with N(u_p - u_i; 0, sigma_h² I + Sigma_p)
// >= 1e-14 of its maximum, wrapped into the map. Accuracy better than 1e-9 relative for
// sigma_r in [1e-5, 1e-1] (measured: 2e-11 against exact linear-map values, 3e-13 against a
// brute-force 2D quadrature of the definition, 2e-10 for each 1D factor out to 19 standard
// deviations of the ridge, exactly 0 beyond: a floor near exp(-180) of the peak). Cost on one
// core: about 0.15 ms at sigma_p = 1 texel, 1 ms at 3, 5-15 ms at 10, 0.1-0.3 s at 30, 1-3 s
// at 100 (it grows with the window's element count, ~1e6 at 100).
double pndfElements(const NormalMapD& map, const FootprintD& fp, double sx, double sy, double sigmaR,
                    double sigmaH = kDefaultSigmaH);
double pndfElements(const NormalMapD& map, const FootprintD& fp, double sx, double sy, double sigmaR,
                    const ElementOptions& options, QueryStats* stats = nullptr);

struct InterpolantOptions {
    // A leaf patch of the adaptive subdivision spans at most kappa * sigma_r in each component of
    // n(u) (Bezier bounds) and at most maxMahalanobis footprint standard deviations along its
    // diagonal; it is integrated with an order x order Gauss-Legendre rule. (Ridge leaves and the
    // line path use order + 2 along their chords.) The defaults agree with kappa 0.25, order 6,
    // maxMahalanobis 0.5 (10-40x the cost) to <1e-8 on a bumpy map; kappa 1, order 4 is 2.4x
    // slower and only ~2e-6 accurate.
    double kappa = 3.0;
    double maxMahalanobis = 1.0;
    int order = 8;
    // When the footprint's window covers the map more than 4 times, integrate one period against
    // the periodised footprint instead (same value, far cheaper for large footprints).
    bool periodise = true;
};

// Interpolant P-NDF by adaptive brute force over the footprint (see the .cpp). Accuracy about
// 1e-8 relative at the defaults (measured against a dense grid, a tightened run, and exact
// constant/linear maps to 5e-11); sub-patches whose normal range stays 10 sigma_r from s are
// skipped, an absolute floor of exp(-50) / (2 pi sigma_r²). Cost on one core, 256² maps:
// ~0.3-2 ms at sigma_p = 1, 2-5 ms at 3, 10-130 ms at 10, 0.06-0.6 s at 30, 0.1-1.4 s at 100
// (periodised); on a map larger than the window it grows with the window's area.
double pndfInterpolant(const NormalMapD& map, const FootprintD& fp, double sx, double sy, double sigmaR);
double pndfInterpolant(const NormalMapD& map, const FootprintD& fp, double sx, double sy, double sigmaR,
                       const InterpolantOptions& options, QueryStats* stats = nullptr);

// --- Building blocks, exposed for tests and for checking the kernel's conventions --------------

struct LatticeElement {
    double nx = 0, ny = 0;                  // n_i
    double j00 = 0, j01 = 0, j10 = 0, j11 = 0;  // [[dnx/dU, dnx/dV], [dny/dU, dny/dV]]
};
// The element at unwrapped lattice point (i + 0.5, j + 0.5).
LatticeElement latticeElement(const NormalMapD& map, std::int64_t i, std::int64_t j);

// Catmull-Rom interpolant at texel-space (U, V): n[2] = n.xy; jac (optional) = the 2x2 Jacobian
// in the order j00, j01, j10, j11 as above.
void interpolantAt(const NormalMapD& map, double U, double V, double n[2], double jac[4] = nullptr);

// ∫ φ(z) N(t; sigma z, sigmaR²) dz over the real line (φ the standard normal pdf), by adaptive
// quadrature with breakpoints around the ridge z = t / sigma. This is the 1D factor every
// element integral reduces to after whitening the footprint and aligning with the singular
// vectors of J L; the analytic value N(t; 0, sigma² + sigmaR²) is used only in the tests.
double ridgeIntegral1D(double t, double sigma, double sigmaR, double relTol = 1e-7, int* evals = nullptr);

// Adaptive Gauss-Kronrod (7/15) over [breakpoints.front(), breakpoints.back()], the breakpoints
// (ascending) delimiting the first panels; bisects the panel with the largest |K15 - G7| until
// the sum of those is <= max(relTol |I|, absTol) or 2000 panels.
double integrateAdaptive(const std::function<double(double)>& f, const std::vector<double>& breakpoints,
                         double relTol, double absTol = 0.0, int* evals = nullptr);

}  // namespace kettle::reference
