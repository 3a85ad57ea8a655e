// Drives the megakernel: uploads the flattened scene once, then launches one pass of samples per
// pixel at a time into the film buffers, so progress can be shown and a stop request honoured
// between passes (the image keeps every completed pass).
#pragma once

#include "cl/runtime.h"
#include "render/scene_arrays.h"
#include "scene/scene.h"
#include "shared/scene_buffers.h"

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace kettle {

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

// Limits the renderer enforces (checked before anything is allocated on the device).
constexpr uint64_t kMaxPixels = 1ull << 31;       // pixel indices are 32-bit on the device
constexpr int kMaxSamplesPerPixel = 1 << 24;      // the film counts samples in float: exact to 2^24
constexpr size_t kMaxPixelSamplesPerLaunch = 1u << 20;  // bounds one launch (GPU watchdogs)

// What a film's sums were rendered from, so parts that do not belong together are refused (by
// --resume and `kettle merge`). Empty fields: unknown (a film made in memory).
struct FilmProvenance {
    std::string sceneFingerprint;  // fingerprintFiles(Scene::inputFiles)
    std::string kettleVersion;     // KETTLE_VERSION of the binary
    std::string estimator;         // the options that change what a sample estimates, as text
    std::string device;            // where it ran: recorded, not compared (any device may help)
};

// The film's running sums, exactly as the kernel keeps them: per pixel (sum w L.rgb, sum w) and
// (M2 of w L.rgb, sample count). Enough to resume a render where it stopped, bit for bit, or to
// merge shards that rendered disjoint sample ranges (render/film_merge.h).
struct FilmState {
    int width = 0, height = 0;
    int sampleBegin = 0;    // the sums hold samples [sampleBegin, sampleBegin + spp) of every pixel
    int spp = 0;            // samples per pixel accumulated
    int requestedEnd = 0;   // the render was asked for [sampleBegin, requestedEnd); 0: unknown
    uint32_t seed = 0;
    std::vector<float> accum, accumSq;  // 4 floats per pixel each
    FilmProvenance provenance;

    // The image the sums stand for (pixel estimates and their variances).
    Image toImage() const;
};

struct RenderOptions {
    int spp = 16;         // samples per pixel to take: sample indices [sampleBegin, sampleBegin + spp)
    int sampleBegin = 0;  // > 0: a shard of a longer render (`kettle render --samples BEGIN:COUNT`)
    uint32_t seed = 0;
    uint32_t misMode = MIS_BOTH;  // MIS_LIGHT_ONLY / MIS_BSDF_ONLY: one technique only (tests, charts)
    uint32_t mediaSampling = MEDIA_SAMPLING_MIS;  // MEDIA_SAMPLING_*: how media reach the lights
    float marchStep = 1.0f;  // MEDIA_SAMPLING_MARCH: the ray marcher's step in voxels
    int rrDepth = 5;         // Russian roulette from this scattering event on (pbrt-v4: 2;
                             // 5 as Mitsuba 3: 1.4-2.4x less noise per sample, docs/peers/)
    int sampler = -1;        // SAMPLER_*, or -1: the scene's (samplerOf)
    int transmittance = -1;  // TRANSMITTANCE_*, or -1: transmittanceFor(mediaSampling)
    uint32_t glintFootprintMode = GLINT_FOOTPRINT_PIXEL;  // GLINT_FOOTPRINT_*: kettle render --glint-footprint
    int glintFootprintSpp = 0;  // > 0: glint footprints are 1/N of a pixel; 0: the Sampler's pixelsamples
    // 0: enough samples per launch for about 2^18 camera samples (small images would otherwise
    // spend their time in launch overhead), at least 1.
    int samplesPerLaunch = 0;
    // Called after each pass with (samples done, samples wanted).
    std::function<void(int, int)> onProgress;
    // Set to true (e.g. from a signal handler) to stop after the pass in flight.
    const std::atomic<bool>* stopRequested = nullptr;
    // Upper bound of pixels x samples in one kernel launch (tests force small slices).
    size_t maxPixelSamplesPerLaunch = kMaxPixelSamplesPerLaunch;
    // Stamped on the film; a resumed film must match it (except its device).
    FilmProvenance provenance;
    // Called with the film so far every checkpointSeconds (> 0) of rendering.
    double checkpointSeconds = 0.0;
    std::function<void(const FilmState&)> onCheckpoint;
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

// The scene's read-only device buffers: one per KETTLE_SCENE_BUFFERS entry
// (shared/scene_buffers.h), named as the kernel parameter, uploaded from its SceneArrays member.
struct SceneBuffers {
#define KETTLE_SCENE_BUFFER_MEMBER(type, name, arrays, group) ocl::Buffer name;
    KETTLE_SCENE_BUFFERS(KETTLE_SCENE_BUFFER_MEMBER)
#undef KETTLE_SCENE_BUFFER_MEMBER

    SceneBuffers() = default;
    SceneBuffers(ocl::Context& ctx, const SceneArrays& arrays);
    // Sets them as the kernel arguments `index`, `index` + 1, ... in the list's order (a kernel
    // declared with `params KETTLE_SCENE_BUFFER_PARAMS`) and advances `index` past them.
    void setArgs(ocl::Kernel& kernel, cl_uint& index) const;
};

// Device memory of the scene buffers by their group in KETTLE_SCENE_BUFFERS.
struct SceneBufferBytes {
    size_t GEOMETRY = 0, MATERIALS = 0, LIGHTS = 0, TEXTURES = 0, GLINTS = 0, MEDIA = 0;
    size_t total() const { return GEOMETRY + MATERIALS + LIGHTS + TEXTURES + GLINTS + MEDIA; }
};
SceneBufferBytes sceneBufferBytes(const SceneArrays& arrays);

// Everything a launch needs besides the scene arrays: camera, film, filter tables, light and
// environment parameters (sample range, seed and mis_mode are left for the caller).
dev::RenderParams makeRenderParams(const Scene& scene, const SceneArrays& arrays);

// SAMPLER_* for a scene's Sampler: "independent" samples independently; every other pbrt-v4
// sampler (sobol, zsobol, paddedsobol, pmj02bn, halton, stratified) gets kettle's one stratified
// sampler, padded Owen-scrambled Sobol (common/rng.cl). samplerName is its name on the CLI.
uint32_t samplerOf(const SceneSampler& sampler);
const char* samplerName(uint32_t sampler);

// TRANSMITTANCE_* a media technique uses by default: ratio tracking for delta tracking (the
// baseline, as pbrt-v4 and Mitsuba 3), for the others the unbiased ray march on equi-angular's
// segments and ratio tracking on the other shadow rays (mixed).
uint32_t transmittanceFor(uint32_t mediaSampling);
const char* transmittanceName(uint32_t transmittance);

// Throws std::runtime_error starting with `what` (e.g. the checkpoint's path) unless `film` can
// be continued by a render of `width` x `height` with `options`: same provenance (the device
// aside), seed and first sample, and no more samples than the render asks for.
void checkCanResume(const FilmState& film, const RenderOptions& options, int width, int height, const std::string& what);

class Renderer {
public:
    // Throws std::runtime_error with the sizes involved when the scene or film would not fit the
    // device's memory, or the film exceeds kMaxPixels.
    Renderer(ocl::Context& ctx, const Scene& scene);
    // Renders samples [options.sampleBegin, options.sampleBegin + options.spp) of every pixel.
    // With `resume` (a FilmState of this scene's size, options.seed and options.sampleBegin),
    // continues after its resume->spp samples: the result equals an uninterrupted render. `final`,
    // when given, receives the film's sums at the end.
    Image render(const RenderOptions& options, RenderStats& stats, const FilmState* resume = nullptr,
                 FilmState* final = nullptr);

    // Per pixel, the centre camera ray's hit: 4 float4 = (p, hit), (dp/dx, 0), (dp/dy, 0),
    // (duv/dx, duv/dy). For tests of the ray-differential footprint (kernels/probe_primary_hits.cl).
    std::vector<dev::float4> probePrimaryHits();
    const SceneArrays& arrays() const { return arrays_; }

private:
    ocl::Context& ctx_;
    const Scene& scene_;
    SceneArrays arrays_;
    SceneBuffers buffers_;
};

}  // namespace kettle
