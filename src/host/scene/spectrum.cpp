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

glm::vec3 blackbodyRGB(double kelvin) {
    // Planck: B(lambda, T) = 2hc^2 / lambda^5 / (exp(c2 / (lambda T)) - 1), c2 = hc/k_B. Only
    // ratios matter after normalising, so work with log B (minus the constant 2hc^2) to stay
    // finite for any T > 0: at a few kelvin exp() overflows, at 1e30 K it is 1 + tiny.
    constexpr double c2 = 1.438776877e-2;  // m K
    constexpr int kSteps = 100;            // midpoint rule, 1 nm steps per 100 nm band
    double logB[3][kSteps];
    double maxLog = -INFINITY;
    for (int c = 0; c < 3; ++c) {
        for (int i = 0; i < kSteps; ++i) {
            double lambda = (kBandLo[c] + (i + 0.5) * (kBandHi[c] - kBandLo[c]) / kSteps) * 1e-9;
            double x = c2 / (lambda * kelvin);
            // log(exp(x) - 1), without overflow for large x or cancellation for small x.
            double logDenom = x > 30.0 ? x + std::log1p(-std::exp(-x)) : std::log(std::expm1(x));
            logB[c][i] = -5.0 * std::log(lambda) - logDenom;
            maxLog = std::max(maxLog, logB[c][i]);
        }
    }
    glm::dvec3 band(0.0);
    for (int c = 0; c < 3; ++c)
        for (int i = 0; i < kSteps; ++i) band[c] += std::exp(logB[c][i] - maxLog);
    double peak = std::max({band.r, band.g, band.b});  // > 0: the max sample contributes exp(0)
    return glm::vec3(band / peak);
}

}  // namespace kettle
