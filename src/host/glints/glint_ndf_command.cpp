#include "glints/glint_ndf_command.h"

#include "glints/glint_device.h"
#include "glints/glint_map.h"
#include "reference/glint_reference.h"
#include "render/image_io.h"
#include "scene/image.h"
#include "scene/normal_map.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

namespace kettle::glints {

namespace {

// A perceptual-ish dark-blue -> orange -> white ramp for t in [0, 1], as linear RGB.
glm::vec3 ramp(float t) {
    t = std::clamp(t, 0.0f, 1.0f);
    glm::vec3 a(0.02f, 0.02f, 0.08f), b(0.85f, 0.35f, 0.05f), c(1.0f, 1.0f, 0.9f);
    glm::vec3 srgb = t < 0.6f ? glm::mix(a, b, t / 0.6f) : glm::mix(b, c, (t - 0.6f) / 0.4f);
    return {srgbToLinear(srgb.x), srgbToLinear(srgb.y), srgbToLinear(srgb.z)};
}

float logScale(double x, double peak) {
    if (!(x > 0.0) || !(peak > 0.0)) return 0.0f;
    return float((std::log10(x / peak) + 4.0) / 4.0);
}

}  // namespace

int runGlintNdf(const GlintNdfArgs& args) {
    if (!(args.sigmaR > 0.0f) || !std::isfinite(args.sigmaR)) throw std::runtime_error("--sigma-r must be > 0");
    if (!(args.footprint >= 0.0f) || !std::isfinite(args.footprint)) throw std::runtime_error("--footprint must be >= 0");

    checkOutputPath(args.outfile);
    SceneNormalMap map = readNormalMap(args.map, SourceLoc{args.map});
    if (map.repaired) std::fprintf(stderr, "kettle: warning: %zu texels repaired to (0, 0, 1)\n", map.repaired);
    GlintArrays arrays;
    appendGlintMap(arrays, map);
    ocl::Context ctx(ocl::selectDevice(args.device));

    NdfQuery q;
    double U = double(args.u) * map.width, V = double(args.v) * map.height;
    if (!(std::fabs(U) < 1e9) || !(std::fabs(V) < 1e9))
        throw std::runtime_error("--center must be finite and within 1e9 texels of the origin");
    q.base = {int(std::floor(U)), int(std::floor(V))};
    q.frac = {float(U - std::floor(U)), float(V - std::floor(V))};
    q.s00 = q.s11 = args.footprint * args.footprint;
    q.sigmaR = args.sigmaR;
    const int n = args.resolution;
    std::vector<glm::vec2> s;
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) s.push_back({-1.0f + (x + 0.5f) * 2.0f / n, 1.0f - (y + 0.5f) * 2.0f / n});
    GlintDeviceBuffers g(ctx, arrays);
    auto t0 = std::chrono::steady_clock::now();
    float mass = 0.0f;
    std::vector<float> d = evaluateNdf(ctx, g, q, s, &mass);
    double kernelSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

    std::vector<double> ref(s.size(), 0.0);
    double refSeconds = 0.0;
    if (args.reference) {
        reference::NormalMapD rm = referenceMap(map);
        reference::FootprintD fp = referenceFootprint(q);
        auto r0 = std::chrono::steady_clock::now();
        std::atomic<size_t> next{0};
        std::vector<std::thread> pool;
        for (unsigned t = 0; t < std::max(1u, std::thread::hardware_concurrency()); ++t)
            pool.emplace_back([&] {
                for (size_t i; (i = next++) < s.size();)
                    if (glm::dot(s[i], s[i]) < 1.0f)
                        ref[i] = reference::pndfElements(rm, fp, s[i].x, s[i].y, q.sigmaR, GLINT_SIGMA_H);
            });
        for (std::thread& t : pool) t.join();
        refSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
    }

    // Panels: kernel | reference on a log scale over four decades below the peak (glints are
    // spikes), and |kernel - reference| / peak x 1000 linear.
    double peak = 0.0, sum = 0.0, worst = 0.0;
    for (size_t i = 0; i < s.size(); ++i) {
        peak = std::max(peak, double(d[i]));
        sum += d[i];
    }
    for (size_t i = 0; i < s.size(); ++i)
        if (args.reference && ref[i] > 1e-3 * peak) worst = std::max(worst, std::abs(d[i] - ref[i]) / ref[i]);
    const int panels = args.reference ? 3 : 1;
    Image img;
    img.width = panels * n + (panels - 1) * 4;
    img.height = n;
    img.spp = 1;
    img.rgb.assign(size_t(img.width) * n * 3, 1.0f);
    auto put = [&](int panel, int x, int y, glm::vec3 c) {
        size_t p = (size_t(y) * img.width + size_t(panel * (n + 4) + x)) * 3;
        img.rgb[p] = c.x;
        img.rgb[p + 1] = c.y;
        img.rgb[p + 2] = c.z;
    };
    for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
            size_t i = size_t(y) * n + x;
            bool inside = glm::dot(s[i], s[i]) < 1.0f;
            glm::vec3 outside(0.5f);
            put(0, x, y, inside ? ramp(logScale(d[i], peak)) : outside);
            if (!args.reference) continue;
            put(1, x, y, inside ? ramp(logScale(ref[i], peak)) : outside);
            put(2, x, y, inside ? ramp(float(1000.0 * std::abs(d[i] - ref[i]) / std::max(peak, 1e-30))) : outside);
        }
    writeImage(args.outfile, img);
    double cell = (2.0 / n) * (2.0 / n);
    std::printf("map %s (%dx%d), centre (%.6g, %.6g) texels, footprint sigma %.4g texels, sigma_r %.4g\n",
                args.map.c_str(), map.width, map.height, U, V, double(args.footprint), double(args.sigmaR));
    std::printf("kernel: peak D %.6g, integral over the disk %.6f (mass E %.6f), %.3f s for %zu queries\n", peak,
                sum * cell, double(mass), kernelSeconds, s.size());
    if (args.reference)
        std::printf("reference: %.2f s; worst relative difference where D > 1e-3 peak: %.3g\n", refSeconds, worst);
    std::printf("wrote %s (%s)\n", args.outfile.c_str(),
                args.reference ? "kernel | double reference | |difference| x 1000 / peak" : "kernel");
    return 0;
}

}  // namespace kettle::glints
