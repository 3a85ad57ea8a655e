#include "render/environment.h"

#include "scene/spectrum.h"

#include <algorithm>
#include <cmath>

namespace kettle {
namespace {

// Alias table over `weights` (Vose): column i keeps itself with probability prob[i] and gives
// the rest to alias[i]; every column is picked with probability 1/n. All-zero weights: uniform.
// Alias indices are stored as float values, exact for n <= 2^24 (checked by the caller).
void buildAliasTable(const std::vector<double>& weights, float* prob, float* aliasIndex) {
    const size_t n = weights.size();
    double total = 0.0;
    for (double w : weights) total += w;
    std::vector<double> scaled(n);
    std::vector<uint32_t> small, large, alias(n);
    for (size_t i = 0; i < n; ++i) {
        scaled[i] = total > 0.0 ? weights[i] * n / total : 1.0;
        alias[i] = (uint32_t)i;
        (scaled[i] < 1.0 ? small : large).push_back((uint32_t)i);
    }
    while (!small.empty() && !large.empty()) {
        uint32_t s = small.back(), l = large.back();
        small.pop_back();
        alias[s] = l;
        scaled[l] -= 1.0 - scaled[s];  // l gives column s what it lacks
        if (scaled[l] < 1.0) {
            large.pop_back();
            small.push_back(l);
        }
    }
    for (uint32_t i : small) scaled[i] = 1.0;  // rounding leftovers are full columns
    for (uint32_t i : large) scaled[i] = 1.0;
    for (size_t i = 0; i < n; ++i) {
        prob[i] = (float)std::min(1.0, scaled[i]);
        aliasIndex[i] = (float)alias[i];
    }
}

}  // namespace

EnvironmentArrays buildEnvironment(const SceneLight* image, glm::vec3 constant) {
    EnvironmentArrays env;
    double constantY = luminance(glm::dvec3(constant));
    if (!image || image->width <= 0 || image->height <= 0) {
        env.averageLuminance = constantY;
        return env;
    }
    const int w = image->width, h = image->height;
    // The device picks a column from one 24-bit uniform number and stores alias indices as floats.
    if ((uint64_t)w * h > (1u << 24))
        throw SceneError(image->loc, "environment map \"" + image->filename + "\" has " + std::to_string(w) + "x" +
                                         std::to_string(h) + " texels; kettle samples at most 2^24 (e.g. 4096x4096)");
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
            double Y = luminance(glm::dvec3(r, g, b)) + constantY;
            importance[i] = Y * density;
            weighted += Y * density;
            solidAngle += density;
        }
    }
    env.averageLuminance = solidAngle > 0.0 ? weighted / solidAngle : 0.0;

    const size_t n = (size_t)w * h;
    env.distribution.assign(3 * n, 0.0f);
    double total = 0.0;
    for (double v : importance) total += v;
    double mean = total / (double)n;
    for (size_t i = 0; i < n; ++i)
        env.distribution[i] = mean > 0.0 ? (float)(importance[i] / mean) : 1.0f;  // black: uniform
    buildAliasTable(importance, &env.distribution[n], &env.distribution[2 * n]);
    return env;
}

}  // namespace kettle
