// Image error metrics shared by tests, benchmarks and (later) `kettle compare`.
#pragma once

#include "render/renderer.h"

namespace kettle {

struct ImageError {
    double rmse = 0.0;
    double relMse = 0.0;  // mean((x - ref)^2 / (ref^2 + 0.01)), over pixels and channels
    // sum((x - ref)^2) / sum(var_x + var_ref) over values with some variance: 1 in expectation
    // when x and ref differ only by their noise. A ratio of sums rather than a mean of per-value
    // ratios: at low spp, pixels with rare bright samples make each ratio heavy-tailed (their
    // mean came out at 0.73-0.80 in trials), and float rounding gives near-exact pixels variances
    // of 1e-15 that a per-value ratio would divide by.
    double errorToNoiseRatio = 0.0;
    size_t valuesWithVariance = 0;
    double maxAbsErrorWithoutVariance = 0.0;  // over values where both variances are 0
    // Share of pixels with some channel outside |x - ref| <= tolerance * (|ref| + 0.01).
    double shareOutsideTolerance = 0.0;
};

// Throws std::invalid_argument if the sizes differ. Variances are taken from the images when
// present (empty varianceRgb = unknown, treated as zero).
ImageError compareImages(const Image& test, const Image& reference, double tolerance = 0.05);

// Per-pixel relative error max_c |x - ref| / (|ref| + 0.01) as a false-colour image (black 0,
// through blue, green, yellow, to red at `scale` and above), for `kettle compare`.
Image falseColorError(const Image& test, const Image& reference, double scale);

}  // namespace kettle
