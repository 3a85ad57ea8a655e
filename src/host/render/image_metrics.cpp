#include "render/image_metrics.h"

#include <cmath>
#include <stdexcept>

namespace kettle {

ImageError compareImages(const Image& test, const Image& reference) {
    if (test.width != reference.width || test.height != reference.height || test.rgb.size() != reference.rgb.size())
        throw std::invalid_argument("compareImages: images differ in size");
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
    double n = std::max<size_t>(1, test.rgb.size());
    e.rmse = std::sqrt(se / n);
    e.relMse = rel / n;
    e.errorToNoiseRatio = varSum > 0.0 ? seWithVariance / varSum : 0.0;
    return e;
}

}  // namespace kettle
