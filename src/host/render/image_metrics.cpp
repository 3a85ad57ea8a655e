#include "render/image_metrics.h"

#include <cmath>
#include <algorithm>
#include <stdexcept>
#include <string>

namespace kettle {

namespace {

void checkSameSize(const Image& test, const Image& reference) {
    if (test.width != reference.width || test.height != reference.height || test.rgb.size() != reference.rgb.size())
        throw std::invalid_argument("images differ in size: " + std::to_string(test.width) + "x" +
                                    std::to_string(test.height) + " vs " + std::to_string(reference.width) + "x" +
                                    std::to_string(reference.height));
}

double pixelRelativeError(const Image& test, const Image& reference, size_t p) {
    double worst = 0.0;
    for (int c = 0; c < 3; ++c) {
        double x = test.rgb[3 * p + c], r = reference.rgb[3 * p + c];
        double e = std::abs(x - r) / (std::abs(r) + 0.01);
        worst = std::isfinite(e) ? std::max(worst, e) : INFINITY;
    }
    return worst;
}

}  // namespace

ImageError compareImages(const Image& test, const Image& reference, double tolerance) {
    checkSameSize(test, reference);
    ImageError e;
    double se = 0.0, rel = 0.0, seWithVariance = 0.0, varSum = 0.0;
    for (size_t i = 0; i < test.rgb.size(); ++i) {
        double x = test.rgb[i], r = reference.rgb[i], d = x - r;
        se += d * d;
        rel += d * d / (r * r + 0.01);
        double v = (test.varianceRgb.empty() ? 0.0 : test.varianceRgb[i]) +
                   (reference.varianceRgb.empty() ? 0.0 : reference.varianceRgb[i]);
        if (v > 0.0) {
            seWithVariance += d * d;
            varSum += v;
            e.valuesWithVariance++;
        } else {
            e.maxAbsErrorWithoutVariance = std::max(e.maxAbsErrorWithoutVariance, std::abs(d));
        }
    }
    size_t pixels = test.rgb.size() / 3, outside = 0;
    for (size_t p = 0; p < pixels; ++p)
        if (!(pixelRelativeError(test, reference, p) <= tolerance)) ++outside;
    e.shareOutsideTolerance = pixels ? (double)outside / pixels : 0.0;
    double n = std::max<size_t>(1, test.rgb.size());
    e.rmse = std::sqrt(se / n);
    e.relMse = rel / n;
    e.errorToNoiseRatio = varSum > 0.0 ? seWithVariance / varSum : 0.0;
    return e;
}

Image falseColorError(const Image& test, const Image& reference, double scale) {
    checkSameSize(test, reference);
    Image out;
    out.width = test.width;
    out.height = test.height;
    out.rgb.resize(test.rgb.size());
    // Piecewise-linear ramp: black, blue, green, yellow, red.
    const glm::vec3 ramp[5] = {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}};
    for (size_t p = 0; p < test.rgb.size() / 3; ++p) {
        double t = std::clamp(pixelRelativeError(test, reference, p) / scale, 0.0, 1.0) * 4.0;
        int i = std::min(3, (int)t);
        glm::vec3 c = glm::mix(ramp[i], ramp[i + 1], (float)(t - i));
        out.rgb[3 * p] = c.x;
        out.rgb[3 * p + 1] = c.y;
        out.rgb[3 * p + 2] = c.z;
    }
    return out;
}

}  // namespace kettle
