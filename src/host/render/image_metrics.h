// Image error metrics shared by tests, benchmarks and (later) `kettle compare`.
#pragma once

#include "render/renderer.h"

namespace kettle {

struct ImageError {
    double rmse = 0.0;
    double relMse = 0.0;  // mean((x - ref)^2 / (ref^2 + 0.01)), over pixels and channels
    // mean((x - ref)^2 / (var_x + var_ref)): ~1 when x and ref differ only by their noise; only
    // over values where some variance is known (zero-variance values must match exactly instead).
    double meanNormalizedSquaredError = 0.0;
    size_t valuesWithVariance = 0;
    double maxAbsErrorWithoutVariance = 0.0;
};

// Throws std::invalid_argument if the sizes differ. Variances are taken from the images when
// present (empty varianceRgb = unknown, treated as zero).
ImageError compareImages(const Image& test, const Image& reference);

}  // namespace kettle
