#include "render/environment.h"

#include <cmath>

namespace kettle {
namespace {

double luminance(double r, double g, double b) { return 0.2126 * r + 0.7152 * g + 0.0722 * b; }

// Fills cdf[0..n] from weights; all-zero weights give the uniform cdf.
void buildCdf(const double* weights, int n, float* cdf) {
    double total = 0.0;
    for (int i = 0; i < n; ++i) total += weights[i];
    cdf[0] = 0.0f;
    double acc = 0.0;
    for (int i = 0; i < n; ++i) {
        acc += total > 0.0 ? weights[i] : 1.0;
        cdf[i + 1] = (float)(acc / (total > 0.0 ? total : n));
    }
    cdf[n] = 1.0f;
}

}  // namespace

EnvironmentArrays buildEnvironment(const SceneLight* image, glm::vec3 constant) {
    EnvironmentArrays env;
    double constantY = luminance(constant.x, constant.y, constant.z);
    if (!image || image->width <= 0 || image->height <= 0) {
        env.averageLuminance = constantY;
        return env;
    }
    const int w = image->width, h = image->height;
    env.width = w;
    env.height = h;
    env.mapping = image->mapping == SceneLight::Mapping::LatLong ? ENV_MAPPING_LATLONG : ENV_MAPPING_EQUAL_AREA;
    glm::vec3 scale = image->emission;
    env.texels.resize((size_t)w * h);
    std::vector<double> importance((size_t)w * h);
    double weighted = 0.0, solidAngle = 0.0;
    for (int y = 0; y < h; ++y) {
        // Solid angle per unit (u, v) area at this row: 4 pi for the equal-area map, and
        // 2 pi^2 sin(theta) for lat-long (theta = pi v at the row centre).
        double density = 4.0 * M_PI;
        if (env.mapping == ENV_MAPPING_LATLONG) density = 2.0 * M_PI * M_PI * std::sin(M_PI * (y + 0.5) / h);
        for (int x = 0; x < w; ++x) {
            size_t i = (size_t)y * w + x;
            float r = image->rgb[3 * i] * scale.x, g = image->rgb[3 * i + 1] * scale.y, b = image->rgb[3 * i + 2] * scale.z;
            env.texels[i] = {r, g, b, 0.0f};
            double Y = luminance(r, g, b) + constantY;
            importance[i] = Y * density;
            weighted += Y * density;
            solidAngle += density;
        }
    }
    env.averageLuminance = solidAngle > 0.0 ? weighted / solidAngle : 0.0;

    env.distribution.assign(envMarginalOffset(w, h) + h + 1, 0.0f);
    double total = 0.0;
    for (double v : importance) total += v;
    double mean = total / ((double)w * h);
    for (size_t i = 0; i < importance.size(); ++i)
        env.distribution[i] = mean > 0.0 ? (float)(importance[i] / mean) : 1.0f;
    std::vector<double> rowSums(h, 0.0);
    for (int y = 0; y < h; ++y) {
        buildCdf(&importance[(size_t)y * w], w, &env.distribution[envConditionalOffset(w, h) + (size_t)y * (w + 1)]);
        for (int x = 0; x < w; ++x) rowSums[y] += importance[(size_t)y * w + x];
    }
    buildCdf(rowSums.data(), h, &env.distribution[envMarginalOffset(w, h)]);
    if (!(mean > 0.0)) {
        // Black map and no constant: uniform pdf, consistent with the uniform cdfs.
        for (size_t i = 0; i < importance.size(); ++i) env.distribution[i] = 1.0f;
    }
    return env;
}

}  // namespace kettle
