// Drives the megakernel: uploads the flattened scene once, then launches one pass of samples per
// pixel at a time into the film buffers, so progress can be shown and a stop request honoured
// between passes (the image keeps every completed pass).
#pragma once

#include "cl/runtime.h"
#include "render/scene_arrays.h"
#include "scene/scene.h"

#include <atomic>
#include <cstdint>
#include <functional>
#include <vector>

namespace kettle {

struct RenderOptions {
    int spp = 16;
    uint32_t seed = 0;
    // 0: enough samples per launch for about 2^18 camera samples (small images would otherwise
    // spend their time in launch overhead), at least 1.
    int samplesPerLaunch = 0;
    // Called after each pass with (samples done, samples wanted).
    std::function<void(int, int)> onProgress;
    // Set to true (e.g. from a signal handler) to stop after the pass in flight.
    const std::atomic<bool>* stopRequested = nullptr;
};

// Linear RGB, row-major from the top-left pixel.
struct Image {
    int width = 0, height = 0;
    std::vector<float> rgb;           // pixel estimates: sum(w L) / sum(w)
    std::vector<float> varianceRgb;   // variance of each pixel estimate (per channel)
    int spp = 0;                      // samples per pixel actually taken

    glm::vec3 pixel(int x, int y) const {
        size_t i = 3 * ((size_t)y * width + x);
        return {rgb[i], rgb[i + 1], rgb[i + 2]};
    }
};

struct RenderStats {
    double renderSeconds = 0.0;
    double kernelBuildSeconds = 0.0;
    double bvhSeconds = 0.0;
    uint64_t rays = 0;
    uint64_t samples = 0;     // camera samples (pixels x spp)
    uint64_t nonfinite = 0;   // samples dropped for NaN/Inf radiance
    bool interrupted = false;
};

class Renderer {
public:
    Renderer(ocl::Context& ctx, const Scene& scene);
    Image render(const RenderOptions& options, RenderStats& stats);

    // Per pixel, the centre camera ray's hit: 4 float4 = (p, hit), (dp/dx, 0), (dp/dy, 0),
    // (duv/dx, duv/dy). For tests of the ray-differential footprint (kernels/probe_primary_hits.cl).
    std::vector<dev::float4> probePrimaryHits();
    const SceneArrays& arrays() const { return arrays_; }

private:
    dev::RenderParams baseParams() const;

    ocl::Context& ctx_;
    const Scene& scene_;
    SceneArrays arrays_;
    ocl::Buffer nodes_, tris_, infos_, verts_, materials_, lights_;
};

}  // namespace kettle
