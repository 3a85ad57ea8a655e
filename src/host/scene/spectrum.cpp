#include "scene/spectrum.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace kettle {

namespace {

struct NamedSpectrum {
    const char* name;
    glm::vec3 rgb;
};

// Spectrally integrated linear-sRGB values of measured metal IORs, as published with Mitsuba and
// Tungsten (from the same measured data pbrt-v4 names metal-*-eta / metal-*-k).
const NamedSpectrum kNamedSpectra[] = {
    {"metal-Ag-eta", {0.155265f, 0.116723f, 0.138342f}},
    {"metal-Ag-k", {4.82835f, 3.12225f, 2.14696f}},
    {"metal-Al-eta", {1.65746f, 0.880369f, 0.521229f}},
    {"metal-Al-k", {9.22387f, 6.26952f, 4.837f}},
    {"metal-Au-eta", {0.143119f, 0.374957f, 1.44248f}},
    {"metal-Au-k", {3.98316f, 2.38572f, 1.60322f}},
    {"metal-Cu-eta", {0.200438f, 0.924033f, 1.10221f}},
    {"metal-Cu-k", {3.91295f, 2.45285f, 2.14219f}},
};

// The three bands, in channel order R, G, B.
constexpr double kBandLo[3] = {600.0, 500.0, 400.0};
constexpr double kBandHi[3] = {700.0, 600.0, 500.0};

// Exact integral over [a, b] of the piecewise-linear, end-clamped function through the samples.
double integratePiecewiseLinear(const std::vector<double>& x, const std::vector<double>& y,
                                double a, double b) {
    const size_t n = x.size();
    double sum = 0.0;
    if (a < x[0]) sum += y[0] * (std::min(b, x[0]) - a);              // constant before the first
    if (b > x[n - 1]) sum += y[n - 1] * (b - std::max(a, x[n - 1]));  // and after the last
    for (size_t i = 0; i + 1 < n; ++i) {
        double lo = std::max(a, x[i]), hi = std::min(b, x[i + 1]);
        if (lo >= hi) continue;
        auto f = [&](double t) { return y[i] + (y[i + 1] - y[i]) * (t - x[i]) / (x[i + 1] - x[i]); };
        sum += 0.5 * (f(lo) + f(hi)) * (hi - lo);  // trapezoid is exact for a linear piece
    }
    return sum;
}

}  // namespace

std::optional<glm::vec3> namedSpectrumRGB(const std::string& name) {
    for (const NamedSpectrum& s : kNamedSpectra)
        if (name == s.name) return s.rgb;
    return std::nullopt;
}

std::string namedSpectrumNames() {
    std::string s;
    for (const NamedSpectrum& n : kNamedSpectra) {
        if (!s.empty()) s += ", ";
        s += n.name;
    }
    return s;
}

glm::vec3 sampledSpectrumToRGB(const std::vector<double>& lambda, const std::vector<double>& value) {
    glm::vec3 rgb(0.0f);
    if (lambda.empty() || lambda.size() != value.size()) return rgb;
    for (int c = 0; c < 3; ++c)
        rgb[c] = float(integratePiecewiseLinear(lambda, value, kBandLo[c], kBandHi[c]) /
                       (kBandHi[c] - kBandLo[c]));
    return rgb;
}

namespace {

// CIE 1931 2-degree colour matching functions, the multi-lobe Gaussian fit of Wyman, Sloan and
// Shirley 2013 ("Simple Analytic Approximations to the CIE XYZ Color Matching Functions",
// JCGT 2(2)), lambda in nm.
double cieLobe(double lambda, double mu, double sigmaBelow, double sigmaAbove) {
    double t = (lambda - mu) / (lambda < mu ? sigmaBelow : sigmaAbove);
    return std::exp(-0.5 * t * t);
}

glm::dvec3 cieXYZ(double lambda) {
    return {1.056 * cieLobe(lambda, 599.8, 37.9, 31.0) + 0.362 * cieLobe(lambda, 442.0, 16.0, 26.7) -
                0.065 * cieLobe(lambda, 501.1, 20.4, 26.2),
            0.821 * cieLobe(lambda, 568.8, 46.9, 40.5) + 0.286 * cieLobe(lambda, 530.9, 16.3, 31.1),
            1.217 * cieLobe(lambda, 437.0, 11.8, 36.0) + 0.681 * cieLobe(lambda, 459.0, 26.0, 13.8)};
}

}  // namespace

glm::vec3 blackbodyRGB(double kelvin) {
    // Planck: B(lambda, T) = 2hc^2 / lambda^5 / (exp(c2 / (lambda T)) - 1), c2 = hc/k_B,
    // integrated against the CIE matching functions (360-830 nm, 1 nm steps) to XYZ, then to
    // linear sRGB (D65), out-of-gamut negatives clipped, largest channel 1. Only ratios matter,
    // so work with log B relative to its maximum to stay finite for any T > 0.
    constexpr double c2 = 1.438776877e-2;  // m K
    constexpr int kSteps = 471;
    // Below 800 K the visible part is the far red tail, where the CMF fit's tails (not the real
    // curves) would decide the colour: colder bodies get 800 K's deep red.
    kelvin = std::max(kelvin, 800.0);
    double logB[kSteps];
    double maxLog = -INFINITY;
    for (int i = 0; i < kSteps; ++i) {
        double lambda = (360.0 + i) * 1e-9;
        double x = c2 / (lambda * kelvin);
        // log(exp(x) - 1), without overflow for large x or cancellation for small x.
        double logDenom = x > 30.0 ? x + std::log1p(-std::exp(-x)) : std::log(std::expm1(x));
        logB[i] = -5.0 * std::log(lambda) - logDenom;
        maxLog = std::max(maxLog, logB[i]);
    }
    glm::dvec3 xyz(0.0);
    for (int i = 0; i < kSteps; ++i) xyz += std::exp(logB[i] - maxLog) * cieXYZ(360.0 + i);
    glm::dvec3 rgb(3.2404542 * xyz.x - 1.5371385 * xyz.y - 0.4985314 * xyz.z,
                   -0.9692660 * xyz.x + 1.8760108 * xyz.y + 0.0415560 * xyz.z,
                   0.0556434 * xyz.x - 0.2040259 * xyz.y + 1.0572252 * xyz.z);
    rgb = glm::max(rgb, glm::dvec3(0.0));
    double peak = std::max({rgb.r, rgb.g, rgb.b});
    return glm::vec3(rgb / peak);  // peak > 0 from 800 K up
}

}  // namespace kettle
