#include "render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>

namespace kettle {
namespace {

dev::float4 f4(const glm::vec3& v) { return {v.x, v.y, v.z, 0.0f}; }

double gaussian1d(double x, double radius, double sigma) {
    double inv = 1.0 / (2.0 * sigma * sigma);
    return std::max(0.0, std::exp(-x * x * inv) - std::exp(-radius * radius * inv));
}

// cdf over FILTER_TABLE_SIZE bins of [-radius, radius] (midpoint-rule bin masses) and the
// integral of the 1D filter.
void tabulateGaussian(float radius, float sigma, float* cdf, float& integral) {
    const int n = FILTER_TABLE_SIZE, sub = 16;
    double width = 2.0 * radius / n, total = 0.0;
    std::vector<double> mass(n);
    for (int i = 0; i < n; ++i) {
        double m = 0.0;
        for (int k = 0; k < sub; ++k) m += gaussian1d(-radius + (i + (k + 0.5) / sub) * width, radius, sigma);
        mass[i] = m * width / sub;
        total += mass[i];
    }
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

Renderer::Renderer(ocl::Context& ctx, const Scene& scene) : ctx_(ctx), scene_(scene), arrays_(flattenScene(scene)) {
    nodes_ = ocl::Buffer::fromVector(ctx, arrays_.nodes);
    tris_ = ocl::Buffer::fromVector(ctx, arrays_.triangles);
    infos_ = ocl::Buffer::fromVector(ctx, arrays_.infos);
    verts_ = ocl::Buffer::fromVector(ctx, arrays_.vertices);
    materials_ = ocl::Buffer::fromVector(ctx, arrays_.materials);
    lights_ = ocl::Buffer::fromVector(ctx, arrays_.lights);
}

dev::RenderParams Renderer::baseParams() const {
    dev::RenderParams p;
    std::memset(&p, 0, sizeof(p));
    const SceneCamera& cam = scene_.camera;
    glm::mat4 worldFromCamera = glm::inverse(cam.cameraFromWorld);
    glm::vec3 origin = glm::vec3(worldFromCamera * glm::vec4(0, 0, 0, 1));
    p.camera_origin = f4(origin);
    p.camera_right = f4(glm::normalize(glm::vec3(worldFromCamera * glm::vec4(1, 0, 0, 0))));
    p.camera_up = f4(glm::normalize(glm::vec3(worldFromCamera * glm::vec4(0, 1, 0, 0))));
    p.camera_forward = f4(glm::normalize(glm::vec3(worldFromCamera * glm::vec4(0, 0, 1, 0))));
    p.env_radiance = f4(arrays_.envRadiance);

    p.width = (uint32_t)scene_.film.xResolution;
    p.height = (uint32_t)scene_.film.yResolution;
    float aspect = (float)p.width / (float)p.height;
    float t = std::tan(glm::radians(cam.fovDegrees) * 0.5f);  // fov spans the shorter axis
    p.screen_x = t * std::max(aspect, 1.0f);
    p.screen_y = t * std::max(1.0f / aspect, 1.0f);
    p.lens_radius = cam.lensRadius;
    p.focal_distance = cam.focalDistance;

    p.max_depth = (uint32_t)std::max(0, scene_.integrator.maxDepth);
    p.light_count = (uint32_t)arrays_.lights.size();
    p.env_light_index = arrays_.envLightIndex;

    const SceneFilter& f = scene_.filter;
    p.filter_type = f.type == SceneFilter::Type::Box ? FILTER_BOX : FILTER_GAUSSIAN;
    p.filter_radius_x = f.xRadius;
    p.filter_radius_y = f.yRadius;
    p.filter_sigma = f.sigma;
    if (f.type == SceneFilter::Type::Gaussian) {
        tabulateGaussian(f.xRadius, f.sigma, p.filter_cdf_x, p.filter_integral_x);
        tabulateGaussian(f.yRadius, f.sigma, p.filter_cdf_y, p.filter_integral_y);
    }
    return p;
}

std::vector<dev::float4> Renderer::probePrimaryHits() {
    dev::RenderParams params = baseParams();
    size_t pixels = (size_t)params.width * params.height;
    ocl::Buffer paramBuf(ctx_, sizeof(params), &params, CL_MEM_READ_ONLY), out(ctx_, pixels * 4 * sizeof(dev::float4));
    ocl::Kernel k = ctx_.kernel("kernels/probe_primary_hits.cl", "probe_primary_hits");
    k.arg(0, paramBuf).arg(1, nodes_).arg(2, tris_).arg(3, infos_).arg(4, verts_).arg(5, out).run(pixels);
    return out.readVector<dev::float4>(pixels * 4);
}

Image Renderer::render(const RenderOptions& options, RenderStats& stats) {
    dev::RenderParams params = baseParams();
    params.seed = options.seed;
    const size_t pixels = (size_t)params.width * params.height;

    ocl::Buffer paramBuf(ctx_, sizeof(params), &params, CL_MEM_READ_ONLY);
    ocl::Buffer accum(ctx_, pixels * 16), accumSq(ctx_, pixels * 16), counters(ctx_, 16);
    accum.fillZero();
    accumSq.fillZero();

    double buildBefore = ctx_.buildSeconds();
    ocl::Kernel kernel = ctx_.kernel("kernels/render.cl", "render_megakernel");
    stats.kernelBuildSeconds = ctx_.buildSeconds() - buildBefore;
    stats.bvhSeconds = arrays_.bvhSeconds;
    kernel.arg(0, paramBuf).arg(1, nodes_).arg(2, tris_).arg(3, infos_).arg(4, verts_).arg(5, materials_)
        .arg(6, lights_).arg(7, accum).arg(8, accumSq).arg(9, counters);

    auto start = std::chrono::steady_clock::now();
    int done = 0;
    const int perLaunch = options.samplesPerLaunch > 0 ? options.samplesPerLaunch
                                                       : (int)std::max<size_t>(1, (size_t(1) << 18) / pixels);
    while (done < options.spp) {
        if (options.stopRequested && options.stopRequested->load()) {
            stats.interrupted = true;
            break;
        }
        params.sample_begin = (uint32_t)done;
        params.sample_count = (uint32_t)std::min(perLaunch, options.spp - done);
        paramBuf.write(&params, sizeof(params));
        uint32_t zero[4] = {0, 0, 0, 0};
        counters.write(zero, sizeof(zero));
        kernel.run(pixels);
        uint32_t c[4];
        counters.read(c, sizeof(c));
        stats.nonfinite += c[0];
        stats.rays += c[1];
        done += (int)params.sample_count;
        if (options.onProgress) options.onProgress(done, options.spp);
    }
    stats.renderSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    stats.samples = (uint64_t)pixels * done;

    std::vector<float> a = accum.readVector<float>(pixels * 4), s = accumSq.readVector<float>(pixels * 4);
    Image img;
    img.width = (int)params.width;
    img.height = (int)params.height;
    img.spp = done;
    img.rgb.assign(pixels * 3, 0.0f);
    img.varianceRgb.assign(pixels * 3, 0.0f);
    for (size_t i = 0; i < pixels; ++i) {
        double wsum = a[4 * i + 3], n = s[4 * i + 3];
        if (!(wsum > 0.0) || !(n > 0.0)) continue;
        double wmean = wsum / n;
        for (int c = 0; c < 3; ++c) {
            img.rgb[3 * i + c] = (float)(a[4 * i + c] / wsum);
            // Variance of the ratio estimate, treating sum(w) as known (w is ~constant): the
            // sample variance of w L (Welford's M2 / (n - 1)) over n, over the mean weight squared.
            double var = n > 1 ? std::max(0.0, (double)s[4 * i + c]) / (n - 1) : 0.0;
            img.varianceRgb[3 * i + c] = (float)(var / (n * wmean * wmean));
        }
    }
    return img;
}

}  // namespace kettle
