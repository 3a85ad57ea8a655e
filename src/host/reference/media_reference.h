// Double-precision host references for single scattering in an infinite homogeneous medium
// (docs: /work/shared/design/volumes.md, "Exact references for tests"). They are the witnesses
// the OpenCL volume integrator is held against, so they are written from the definitions by
// adaptive quadrature and share no code with the kernels. Standard library only.
//
// Conventions (shared with the renderer):
//  - Henyey-Greenstein phase function
//        hg(mu, g) = (1 - g²) / (4 pi (1 + g² - 2 g mu)^1.5),   ∫_{S²} hg dω = 1,
//    mu = cosine of the scattering angle = dot(direction the light travels BEFORE scattering,
//    direction it travels AFTER). g > 0 scatters forward, g < 0 backward, |g| < 1.
//  - Camera ray x(t) = o + t w, t in [0, L], ending at a black wall (only the medium contributes).
//    w is normalised here, so t is a distance. The medium fills all space: sigma_t = sigma_a +
//    sigma_s (scalars, per unit length; sigma_s <= sigma_t is not enforced, sigma_t = 0 is
//    allowed). Single scattering only, nothing occludes anything.
//  - For a light point c, the light reaching x travels along normalize(x - c) and after
//    scattering travels toward the camera along -w:  mu = dot(normalize(x - c), -w).
//  - Point light of intensity I (W/sr):
//        L_ss = ∫_0^L e^{-sigma_t t} sigma_s hg(mu(t), g) I(x) e^{-sigma_t |x - c|} / |x - c|² dt
//    with I(x) = I (isotropic), or I max(0, dot(a, normalize(x - c))) when cosineAxis a != 0
//    (a normalised here): the far field of a small one-sided area light facing a.
//  - Triangle light p0, p1, p2 of constant radiance Le, emitting on the side of
//    n = cross(p1 - p0, p2 - p0) (twoSided: on both sides):
//        L_ss = ∫_0^L e^{-sigma_t t} sigma_s ∫_tri hg(mu) Le e^{-sigma_t r} |cos θ_y| / r² dA_y dt,
//    r = |x - y|, cos θ_y = dot(n̂, (x - y) / r), taken as 0 where negative unless twoSided.
//  - Invalid input (non-finite values, w = 0, L < 0, sigma_s < 0, sigma_t < 0, I or Le < 0,
//    |g| >= 1) gives NaN.
#pragma once

#include <array>
#include <cstdint>

namespace kettle::reference {

using Vec3d = std::array<double, 3>;

// hg(mu, g) as above. 1 - mu and 1 + mu are formed without cancellation for mu near ±1 (the
// internal evaluations pass them in directly; this entry point computes them from mu).
double henyeyGreenstein(double mu, double g);

struct PointLightSetup {
    Vec3d o{0, 0, 0};       // ray origin (camera)
    Vec3d w{0, 0, 1};       // ray direction (normalised here)
    double L = 1;           // segment length: t in [0, L]
    Vec3d c{0, 0, 0};       // light position
    double I = 1;           // intensity (W/sr)
    double sigma_s = 0;     // scattering coefficient
    double sigma_t = 0;     // extinction coefficient (sigma_a + sigma_s)
    double g = 0;           // HG asymmetry
    Vec3d cosineAxis{0, 0, 0};  // 0: isotropic; otherwise I(ω) = I max(0, â·ω) (ω from c toward x)
};

// Single scattering from a point light. With Δ = (c - o)·w and D = |c - o - Δ w| the integral is
// taken in θ, t - Δ = D tan θ (the 1/r² cancels against dt = D sec²θ dθ), by adaptive Gauss-
// Kronrod 7/15 with breakpoints at θ = 0 (closest approach) and where the cosine factor vanishes.
// When the light is off the segment by more than D (Δ < -D or Δ > L + D) the θ interval crowds
// against ±π/2 where θ has no resolution left, so the integral is taken in t directly instead
// (smooth there on the scale of the distance to the light; D = 0 is fine there).
// The light on the segment (D <= 1e-14 max(|o|, |c|, |c - o|, L), i.e. zero to within the
// rounding of the coordinates, and Δ in [0, L] with the same slack, ends included) diverges:
// +infinity (0 if the cosine lobe is perpendicular to the ray).
// Accuracy: the |K15 - G7| sum is driven below relTol |L_ss| (default 1e-11), a pessimistic
// estimate. Measured: <= 3e-12 relative against relTol = 1e-13 over 2000 random setups (D from
// 1e-6 to 1, sigma_t 0.01-100, g in [-0.8, 0.99]); 1e-13..1e-11 against 1e6-point composite
// Simpson rules and the closed sigma_t = 0 value. Cost: 15 to a few thousand evaluations (µs).
double singleScatterPointLight(const PointLightSetup& s, double relTol = 1e-11, std::int64_t* evals = nullptr);

struct TriangleLightSetup {
    Vec3d o{0, 0, 0};
    Vec3d w{0, 0, 1};
    double L = 1;
    Vec3d p0{0, 0, 0}, p1{1, 0, 0}, p2{0, 1, 0};  // emitting side: cross(p1 - p0, p2 - p0)
    double Le = 1;          // emitted radiance
    double sigma_s = 0;
    double sigma_t = 0;
    double g = 0;
    bool twoSided = false;
};

// Single scattering from a triangle light, nested adaptive Gauss-Kronrod 7/15. The inner
// integral is written over the solid angle the triangle subtends at x (|cos θ_y| dA / r² = dω, so
// the integrand hg e^{-sigma_t r} is bounded however close x comes to the light), in polar
// coordinates around the foot point of x on the light's plane: azimuth φ (breakpoints at the
// vertices) and polar angle α from the plane normal, between the entry and exit of the azimuth
// ray through the triangle. The outer t integral is clipped to the emitting half-space and split
// where the ray crosses the plane and at the closest approaches to the vertices and centroid.
// Tolerances on the |K15 - G7| estimates: relTol for t, relTol / 10 for φ, relTol / 100 for α.
// Accuracy at the default relTol = 1e-8 (measured): <= 1.5e-10 relative against relTol = 1e-11
// over 200 random triangles and rays (one- and two-sided, rays through the light included,
// sigma_t 0.03-30, g in [-0.8, 0.95]); 3e-12 against a twice Richardson-extrapolated sum of
// cosine-lobe point lights over 16², 32², 64² subdivisions; 1e-14 against the closed-form solid
// angle (sigma_t = 0, g = 0) with the ray through the light. Cost: 1e5-8e6 integrand
// evaluations, 5-200 ms on one core.
double singleScatterTriangleLight(const TriangleLightSetup& s, double relTol = 1e-8, std::int64_t* evals = nullptr);

}  // namespace kettle::reference
