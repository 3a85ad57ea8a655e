// The infinite light's environment image prepared for the device: texels, and a 2D
// piecewise-constant distribution over them for importance sampling (marginal over rows,
// conditional over columns), proportional to luminance times the mapping's solid-angle density.
#pragma once

#include "scene/scene.h"
#include "shared/types.h"

#include <vector>

namespace kettle {

struct EnvironmentArrays {
    int width = 0, height = 0;   // 0: no image (constant radiance only)
    uint32_t mapping = ENV_MAPPING_EQUAL_AREA;
    std::vector<dev::float4> texels;  // linear rgb
    // [0, W*H): pdf over the unit square (u, v) of each texel (importance / mean importance);
    // [W*H, W*H + H*(W+1)): per-row conditional cdfs; then the marginal cdf over rows (H+1).
    std::vector<float> distribution;
    double averageLuminance = 0.0;  // over the sphere, by solid angle, constant included
};

// `image`: the infinite light with an image, or nullptr. `constant`: the summed radiance of
// the constant infinite lights, which the distribution covers too (added to every texel's
// importance), so that no direction with radiance has pdf 0.
EnvironmentArrays buildEnvironment(const SceneLight* image, glm::vec3 constant);

// Offsets into EnvironmentArrays::distribution (also used by light/environment.cl).
inline size_t envConditionalOffset(int w, int h) { return (size_t)w * h; }
inline size_t envMarginalOffset(int w, int h) { return (size_t)w * h + (size_t)h * (w + 1); }

}  // namespace kettle
