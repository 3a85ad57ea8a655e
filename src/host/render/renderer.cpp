#include "render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace kettle {
namespace {

double gaussian1d(double x, double radius, double sigma) {
    double inv = 1.0 / (2.0 * sigma * sigma);
    return std::max(0.0, std::exp(-x * x * inv) - std::exp(-radius * radius * inv));
}

// cdf over FILTER_TABLE_SIZE bins of [-radius, radius] (midpoint-rule bin masses), the
// integral of the 1D filter and its variance (the glints' pixel footprint).
void tabulateGaussian(float radius, float sigma, float* cdf, float& integral, float& variance) {
    const int n = FILTER_TABLE_SIZE, sub = 16;
    double width = 2.0 * radius / n, total = 0.0, second = 0.0;
    std::vector<double> mass(n);
    for (int i = 0; i < n; ++i) {
        double m = 0.0;
        for (int k = 0; k < sub; ++k) {
            double x = -radius + (i + (k + 0.5) / sub) * width, g = gaussian1d(x, radius, sigma);
            m += g;
            second += g * x * x * width / sub;
        }
        mass[i] = m * width / sub;
        total += mass[i];
    }
    variance = (float)(second / total);
    cdf[0] = 0.0f;
    double acc = 0.0;
    for (int i = 0; i < n; ++i) {
        acc += mass[i];
        cdf[i + 1] = (float)(acc / total);
    }
    cdf[n] = 1.0f;
    integral = (float)total;
}

}  // namespace

namespace {

template <typename T>
size_t bytesOf(const std::vector<T>& v) {
    return v.size() * sizeof(T);
}

std::string mib(size_t bytes) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f MiB", bytes / (1024.0 * 1024.0));
    return buf;
}

// Refuses, with the sizes, what would not fit: a film beyond 32-bit pixel indices, or scene and
// film buffers beyond the device's global memory (per-buffer limits are checked by Buffer).
void checkDeviceLimits(const ocl::DeviceInfo& dev, const Scene& scene, const SceneArrays& a) {
    uint64_t pixels = (uint64_t)scene.film.xResolution * (uint64_t)scene.film.yResolution;
    if (pixels > kMaxPixels)
        throw std::runtime_error("the film has " + std::to_string(pixels) + " pixels (" +
                                 std::to_string(scene.film.xResolution) + "x" + std::to_string(scene.film.yResolution) +
                                 "); kettle renders at most 2^31");
    SceneBufferBytes b = sceneBufferBytes(a);
    size_t film = (size_t)pixels * 2 * sizeof(dev::float4);
    size_t total = b.total() + film;
    if (total > dev.globalMemory)
        throw std::runtime_error("the scene needs " + mib(total) + " of device memory (geometry and BVH " + mib(b.GEOMETRY) +
                                 ", materials " + mib(b.MATERIALS) + ", lights and environment " + mib(b.LIGHTS) +
                                 ", textures " + mib(b.TEXTURES) + ", glint elements " + mib(b.GLINTS) + ", media " + mib(b.MEDIA) + ", film " +
                                 mib(film) + "); " + dev.deviceName +
                                 " has " + mib(dev.globalMemory));
}

// Throws unless `kernel` declares exactly the `set` arguments the host set: a host list that
// drifted from the kernel's parameters fails here, not in a launch that reads the wrong buffers.
void checkArgCount(const ocl::Kernel& kernel, const char* name, cl_uint set) {
    cl_uint declared = kernel.argCount();
    if (declared != set)
        throw std::logic_error(std::string(name) + " declares " + std::to_string(declared) + " arguments but the host sets " +
                               std::to_string(set) + ": the kernel's parameters and the host's list disagree");
}

}  // namespace

// Each SceneArrays member holds the element type its kernel parameter reads (looked up in dev::,
// where the shared types live, so `int` is int and `float4` dev::float4).
namespace dev {
#define KETTLE_SCENE_BUFFER_TYPE_CHECK(type, name, arrays, group)                                               \
    static_assert(std::is_same_v<decltype(std::declval<const SceneArrays&>().arrays)::value_type, type>,         \
                  "SceneArrays::" #arrays " must hold the " #type " the kernel parameter " #name " reads");
KETTLE_SCENE_BUFFERS(KETTLE_SCENE_BUFFER_TYPE_CHECK)
#undef KETTLE_SCENE_BUFFER_TYPE_CHECK
}  // namespace dev

SceneBuffers::SceneBuffers(ocl::Context& ctx, const SceneArrays& a) {
#define KETTLE_SCENE_BUFFER_UPLOAD(type, name, arrays, group) name = ocl::Buffer::fromVector(ctx, a.arrays);
    KETTLE_SCENE_BUFFERS(KETTLE_SCENE_BUFFER_UPLOAD)
#undef KETTLE_SCENE_BUFFER_UPLOAD
}

void SceneBuffers::setArgs(ocl::Kernel& kernel, cl_uint& index) const {
#define KETTLE_SCENE_BUFFER_SET_ARG(type, name, arrays, group) kernel.arg(index++, name);
    KETTLE_SCENE_BUFFERS(KETTLE_SCENE_BUFFER_SET_ARG)
#undef KETTLE_SCENE_BUFFER_SET_ARG
}

SceneBufferBytes sceneBufferBytes(const SceneArrays& a) {
    SceneBufferBytes b;
#define KETTLE_SCENE_BUFFER_BYTES(type, name, arrays, group) b.group += bytesOf(a.arrays);
    KETTLE_SCENE_BUFFERS(KETTLE_SCENE_BUFFER_BYTES)
#undef KETTLE_SCENE_BUFFER_BYTES
    return b;
}

Renderer::Renderer(ocl::Context& ctx, const Scene& scene) : ctx_(ctx), scene_(scene), arrays_(flattenScene(scene)) {
    checkDeviceLimits(ctx.device(), scene, arrays_);
    buffers_ = SceneBuffers(ctx, arrays_);
}

uint32_t samplerOf(const SceneSampler& sampler) {
    return sampler.type == "independent" ? SAMPLER_INDEPENDENT : SAMPLER_SOBOL;
}

const char* samplerName(uint32_t sampler) { return sampler == SAMPLER_INDEPENDENT ? "independent" : "sobol"; }

uint32_t transmittanceFor(uint32_t mediaSampling) {
    return mediaSampling == MEDIA_SAMPLING_DELTA ? TRANSMITTANCE_RATIO : TRANSMITTANCE_MIXED;
}

const char* transmittanceName(uint32_t transmittance) {
    switch (transmittance) {
        case TRANSMITTANCE_RATIO: return "ratio";
        case TRANSMITTANCE_SERIES: return "series";
        case TRANSMITTANCE_MIXED: return "mixed";
        default: return "unknown";
    }
}

dev::RenderParams makeRenderParams(const Scene& scene, const SceneArrays& arrays) {
    dev::RenderParams p;
    std::memset(&p, 0, sizeof(p));
    const SceneCamera& cam = scene.camera;
    glm::mat4 worldFromCamera = glm::inverse(cam.cameraFromWorld);
    glm::vec3 origin = glm::vec3(worldFromCamera * glm::vec4(0, 0, 0, 1));
    p.camera_origin = f4(origin);
    p.camera_right = f4(glm::normalize(glm::vec3(worldFromCamera * glm::vec4(1, 0, 0, 0))));
    p.camera_up = f4(glm::normalize(glm::vec3(worldFromCamera * glm::vec4(0, 1, 0, 0))));
    p.camera_forward = f4(glm::normalize(glm::vec3(worldFromCamera * glm::vec4(0, 0, 1, 0))));
    p.env_radiance = f4(arrays.envRadiance);

    p.width = (uint32_t)scene.film.xResolution;
    p.height = (uint32_t)scene.film.yResolution;
    float aspect = (float)p.width / (float)p.height;
    float t = std::tan(glm::radians(cam.fovDegrees) * 0.5f);  // fov spans the shorter axis
    p.screen_x = t * std::max(aspect, 1.0f);
    p.screen_y = t * std::max(1.0f / aspect, 1.0f);
    p.lens_radius = cam.lensRadius;
    p.focal_distance = cam.focalDistance;

    p.max_depth = (uint32_t)std::max(0, scene.integrator.maxDepth);
    p.light_count = (uint32_t)arrays.lights.size();
    p.env_light_index = arrays.envLightIndex;
    p.emitter_count = (uint32_t)std::count_if(arrays.lights.begin(), arrays.lights.end(), [](const dev::Light& l) {
        return l.type == LIGHT_TRIANGLE || l.type == LIGHT_INFINITE;
    });
    const EnvironmentArrays& env = arrays.environment;
    p.env_width = (uint32_t)env.width;
    p.env_height = (uint32_t)env.height;
    p.env_mapping = env.mapping;
    glm::mat3 worldFromLight = glm::inverse(arrays.envLightFromWorld);
    for (int r = 0; r < 3; ++r) {
        glm::vec3 row = glm::vec3(arrays.envLightFromWorld[0][r], arrays.envLightFromWorld[1][r], arrays.envLightFromWorld[2][r]);
        p.env_light_from_world[r] = f4(row);
        p.env_world_from_light[r] = f4(worldFromLight[r]);  // glm: [r] is column r
    }
    p.mis_mode = MIS_BOTH;
    // Each sample's glint footprint is a sub-pixel of the Sampler's pixelsamples (not --spp, so
    // a resumed or longer render keeps the footprints, and its images, of the shorter one).
    p.glint_footprint_scale = 1.0f / (12.0f * (float)std::max(1, scene.sampler.pixelSamples));
    p.glint_footprint_mode = GLINT_FOOTPRINT_PIXEL;  // RenderOptions::glintFootprintMode sets it
    p.medium_count = (uint32_t)arrays.media.size();
    p.camera_medium = arrays.cameraMedium;
    p.media_sampling = MEDIA_SAMPLING_MIS;
    p.march_step = 1.0f;
    p.rr_depth = 5u;
    p.sampler = samplerOf(scene.sampler);
    p.transmittance = transmittanceFor(p.media_sampling);

    const SceneFilter& f = scene.filter;
    p.filter_type = f.type == SceneFilter::Type::Box ? FILTER_BOX : FILTER_GAUSSIAN;
    p.filter_radius_x = f.xRadius;
    p.filter_radius_y = f.yRadius;
    p.filter_sigma = f.sigma;
    // A box of radius r has variance r^2 / 3.
    p.glint_pixel_var_x = f.xRadius * f.xRadius / 3.0f;
    p.glint_pixel_var_y = f.yRadius * f.yRadius / 3.0f;
    if (f.type == SceneFilter::Type::Gaussian) {
        tabulateGaussian(f.xRadius, f.sigma, p.filter_cdf_x, p.filter_integral_x, p.glint_pixel_var_x);
        tabulateGaussian(f.yRadius, f.sigma, p.filter_cdf_y, p.filter_integral_y, p.glint_pixel_var_y);
    }
    return p;
}

std::vector<dev::float4> Renderer::probePrimaryHits() {
    dev::RenderParams params = makeRenderParams(scene_, arrays_);
    size_t pixels = (size_t)params.width * params.height;
    ocl::Buffer paramBuf(ctx_, sizeof(params), &params, CL_MEM_READ_ONLY), out(ctx_, pixels * 4 * sizeof(dev::float4));
    ocl::Kernel k = ctx_.kernel("kernels/probe_primary_hits.cl", "probe_primary_hits");
    k.arg(0, paramBuf).arg(1, buffers_.nodes).arg(2, buffers_.tris).arg(3, buffers_.infos).arg(4, buffers_.verts)
        .arg(5, out).run(pixels);
    return out.readVector<dev::float4>(pixels * 4);
}

Image FilmState::toImage() const {
    const size_t pixels = (size_t)width * height;
    Image img;
    img.width = width;
    img.height = height;
    img.spp = spp;
    img.rgb.assign(pixels * 3, 0.0f);
    img.varianceRgb.assign(pixels * 3, 0.0f);
    for (size_t i = 0; i < pixels && 4 * i + 3 < accum.size(); ++i) {
        double wsum = accum[4 * i + 3], n = accumSq[4 * i + 3];
        if (!(wsum > 0.0) || !(n > 0.0)) continue;
        double wmean = wsum / n;
        for (int c = 0; c < 3; ++c) {
            img.rgb[3 * i + c] = (float)(accum[4 * i + c] / wsum);
            // Variance of the ratio estimate, treating sum(w) as known (w is ~constant): the
            // sample variance of w L (Welford's M2 / (n - 1)) over n, over the mean weight squared.
            double var = n > 1 ? std::max(0.0, (double)accumSq[4 * i + c]) / (n - 1) : 0.0;
            img.varianceRgb[3 * i + c] = (float)(var / (n * wmean * wmean));
        }
    }
    return img;
}

void checkCanResume(const FilmState& film, const RenderOptions& options, int width, int height, const std::string& what) {
    const FilmProvenance &was = film.provenance, &now = options.provenance;
    if (was.kettleVersion.empty() && !now.kettleVersion.empty())
        throw std::runtime_error(what + ": the checkpoint was written by a kettle before 0.6.0 and records no "
                                        "provenance (scene fingerprint, version, options); render it again");
    if (film.width != width || film.height != height)
        throw std::runtime_error(what + ": the checkpoint is " + std::to_string(film.width) + "x" +
                                 std::to_string(film.height) + ", the scene renders " + std::to_string(width) + "x" +
                                 std::to_string(height));
    if (was.sceneFingerprint != now.sceneFingerprint)
        throw std::runtime_error(what + ": the checkpoint was rendered from other scene files (fingerprint " +
                                 was.sceneFingerprint + ", now " + now.sceneFingerprint + ")");
    if (was.kettleVersion != now.kettleVersion)
        throw std::runtime_error(what + ": the checkpoint was rendered by kettle " + was.kettleVersion + ", this is " +
                                 now.kettleVersion);
    if (was.estimator != now.estimator)
        throw std::runtime_error(what + ": the checkpoint was rendered with options \"" + was.estimator + "\", not \"" +
                                 now.estimator + "\"");
    if (film.seed != options.seed)
        throw std::runtime_error(what + ": the checkpoint was rendered with seed " + std::to_string(film.seed) +
                                 ", not " + std::to_string(options.seed));
    if (film.sampleBegin != options.sampleBegin)
        throw std::runtime_error(what + ": the checkpoint holds samples from " + std::to_string(film.sampleBegin) +
                                 ", this render starts at " + std::to_string(options.sampleBegin));
    if (film.spp > options.spp)
        throw std::runtime_error(what + ": the checkpoint holds " + std::to_string(film.spp) +
                                 " samples per pixel, more than the " + std::to_string(options.spp) + " asked for");
}

Image Renderer::render(const RenderOptions& options, RenderStats& stats, const FilmState* resume, FilmState* final) {
    dev::RenderParams params = makeRenderParams(scene_, arrays_);
    params.seed = options.seed;
    params.mis_mode = options.misMode;
    params.media_sampling = options.mediaSampling;
    params.march_step = options.marchStep;
    params.rr_depth = (uint32_t)std::max(1, options.rrDepth);
    if (options.sampler >= 0) params.sampler = (uint32_t)options.sampler;
    params.transmittance = options.transmittance >= 0 ? (uint32_t)options.transmittance
                                                      : transmittanceFor(options.mediaSampling);
    params.glint_footprint_mode = options.glintFootprintMode;
    if (options.glintFootprintSpp > 0) params.glint_footprint_scale = 1.0f / (12.0f * (float)options.glintFootprintSpp);
    const size_t pixels = (size_t)params.width * params.height;

    ocl::Buffer paramBuf(ctx_, sizeof(params), &params, CL_MEM_READ_ONLY);
    ocl::Buffer accum(ctx_, pixels * 16), accumSq(ctx_, pixels * 16), counters(ctx_, 16);
    FilmState film;
    film.width = (int)params.width;
    film.height = (int)params.height;
    film.seed = options.seed;
    film.sampleBegin = options.sampleBegin;
    film.requestedEnd = options.sampleBegin + options.spp;
    film.provenance = options.provenance;
    if (resume) {
        checkCanResume(*resume, options, film.width, film.height, "cannot resume");
        if (resume->accum.size() != pixels * 4 || resume->accumSq.size() != pixels * 4)
            throw std::runtime_error("cannot resume: the checkpoint's film data has the wrong size");
        accum.write(resume->accum.data(), pixels * 16);
        accumSq.write(resume->accumSq.data(), pixels * 16);
        film.spp = resume->spp;
    } else {
        accum.fillZero();
        accumSq.fillZero();
    }
    auto readFilm = [&](int spp) {
        film.spp = spp;
        film.accum = accum.readVector<float>(pixels * 4);
        film.accumSq = accumSq.readVector<float>(pixels * 4);
    };

    double buildBefore = ctx_.buildSeconds();
    ocl::Kernel kernel = ctx_.kernel("kernels/render.cl", "render_megakernel");
    stats.kernelBuildSeconds = ctx_.buildSeconds() - buildBefore;
    stats.bvhSeconds = arrays_.bvhSeconds;
    // The kernel's parameters: params, the scene buffers (shared/scene_buffers.h), the film.
    cl_uint arg = 0;
    kernel.arg(arg++, paramBuf);
    buffers_.setArgs(kernel, arg);
    kernel.arg(arg++, accum);
    kernel.arg(arg++, accumSq);
    kernel.arg(arg++, counters);
    checkArgCount(kernel, "render_megakernel", arg);

    auto start = std::chrono::steady_clock::now();
    auto lastCheckpoint = start;
    int done = film.spp;
    if (options.spp > kMaxSamplesPerPixel)
        throw std::runtime_error(std::to_string(options.spp) + " samples per pixel asked for; kettle takes at most 2^24");
    if (options.sampleBegin < 0 || options.spp > INT32_MAX - options.sampleBegin)
        throw std::runtime_error("samples [" + std::to_string(options.sampleBegin) + ", +" + std::to_string(options.spp) +
                                 ") asked for; sample indices run from 0 to 2^31 - 1");
    const int perLaunch = options.samplesPerLaunch > 0 ? options.samplesPerLaunch
                                                       : (int)std::max<size_t>(1, (size_t(1) << 18) / pixels);
    // Each launch covers at most kMaxPixelSamplesPerLaunch pixel-samples: big films go in slices.
    const size_t slice = std::max<size_t>(1, options.maxPixelSamplesPerLaunch / (size_t)perLaunch);
    while (done < options.spp) {
        if (options.stopRequested && options.stopRequested->load()) {
            stats.interrupted = true;
            break;
        }
        params.sample_begin = (uint32_t)(options.sampleBegin + done);
        params.sample_count = (uint32_t)std::min(perLaunch, options.spp - done);
        for (size_t begin = 0; begin < pixels; begin += slice) {
            params.pixel_begin = (uint32_t)begin;
            params.pixel_end = (uint32_t)std::min(pixels, begin + slice);
            paramBuf.write(&params, sizeof(params));
            uint32_t zero[4] = {0, 0, 0, 0};
            counters.write(zero, sizeof(zero));
            kernel.run(std::min(slice, pixels - begin));
            uint32_t c[4];
            counters.read(c, sizeof(c));
            stats.nonfinite += c[0];
            stats.rays += c[1];
        }
        stats.samples += (uint64_t)pixels * params.sample_count;
        done += (int)params.sample_count;
        if (options.onProgress) options.onProgress(done, options.spp);
        auto now = std::chrono::steady_clock::now();
        if (options.checkpointSeconds > 0.0 && options.onCheckpoint && done < options.spp &&
            std::chrono::duration<double>(now - lastCheckpoint).count() >= options.checkpointSeconds) {
            readFilm(done);
            options.onCheckpoint(film);
            lastCheckpoint = now;
        }
    }
    stats.renderSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    readFilm(done);
    if (final) *final = film;
    return film.toImage();
}

}  // namespace kettle
