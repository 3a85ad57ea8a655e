// The infinite light's environment image prepared for the device: texels, and a piecewise-
// constant distribution over them for importance sampling, proportional to luminance times the
// mapping's solid-angle density, as an alias table (Walker 1977, Vose's construction): O(1)
// sampling with two reads instead of two binary searches over marginal/conditional cdfs.
// Measured on scenes/glossy-env.pbrt: env_sample went from 9.5% to 8.3% of the render; what is
// left is the random texel reads and the mapping's trigonometry.
#pragma once

#include "scene/scene.h"
#include "shared/types.h"

#include <vector>

namespace kettle {

struct EnvironmentArrays {
    int width = 0, height = 0;   // 0: no image (constant radiance only)
    uint32_t mapping = ENV_MAPPING_EQUAL_AREA;
    std::vector<dev::float4> texels;  // linear rgb
    // [0, N): pdf over the unit square (u, v) of each texel (importance / mean importance);
    // [N, 2N): alias-table acceptance probability of each column; [2N, 3N): its alias texel
    // (as a float, exact for N <= 2^24). N = W*H.
    std::vector<float> distribution;
    double averageLuminance = 0.0;  // over the sphere, by solid angle, constant included
};

// `image`: the infinite light with an image, or nullptr. `constant`: the summed radiance of
// the constant infinite lights, which the distribution covers too (added to every texel's
// importance), so that no direction with radiance has pdf 0.
EnvironmentArrays buildEnvironment(const SceneLight* image, glm::vec3 constant);


}  // namespace kettle
