// Small launches of every test and probe kernel, for tests/oclgrind/run_oclgrind.sh: the gtests
// that drive these kernels size their inputs for statistics (10^5 to 10^6 work items), far too
// many for Oclgrind's interpreter, so this runs each kernel on a few work-groups of the same kind
// of input, the last group partly filled (the `i >= count` guards), with cheap sanity checks.
// Correctness stays the gtests' job; this is here for what Oclgrind sees: out-of-bounds accesses,
// data races, API misuse.
//
//   kettle_oclgrind_cases SCENE.pbrt CASE...    CASE: layout trace lights bsdf probes render media
//   (media reads tiny_fog.pbrt and tiny_grid.pbrt from SCENE's directory)
//
// Exit 0 when every case ran and its checks held, 1 otherwise (with the reason on stderr).
// The OpenCL context lives inside main (not in a static): Oclgrind 21.10's runtime frees its
// per-thread state before static destructors run, and a context released from one corrupts the
// heap at exit.
#include "../bvh_rays.h"
#include "bench/test_mesh.h"
#include "cl/layout.h"
#include "cl/runtime.h"
#include "render/renderer.h"
#include "render/scene_arrays.h"
#include "scene/scene.h"
#include "shared/types.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace kettle {
namespace {

// Work items per launch: three full work-groups of 64 (the runtime's local size) and a partial one.
constexpr uint32_t kItems = 3 * 64 + 9;

int failures = 0;

void check(bool ok, const std::string& what) {
    if (ok) return;
    if (++failures <= 10) std::fprintf(stderr, "kernel_cases: check failed: %s\n", what.c_str());
    if (failures == 10) std::fprintf(stderr, "kernel_cases: (further failed checks are only counted)\n");
}

bool finite4(const dev::float4& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && std::isfinite(v.w);
}

// --- layout: kernels/probe_layout.cl ------------------------------------------------------------

void caseLayout(ocl::Context& ctx, const Scene&) {
    std::vector<LayoutEntry> host = hostLayout();
    const uint32_t capacity = 256;
    ocl::Buffer out(ctx, (capacity + 1) * sizeof(uint32_t));
    out.fillZero();
    ctx.kernel("kernels/probe_layout.cl", "probe_layout").arg(0, out).arg(1, capacity).run(1, 1);
    std::vector<uint32_t> dev = out.readVector<uint32_t>(capacity + 1);
    check(dev[0] == host.size(), "probe_layout field count");
    for (size_t i = 0; i < host.size() && i < capacity; ++i) check(dev[1 + i] == host[i].value, host[i].what);
}

// --- trace: kernels/trace.cl ----------------------------------------------------------------------

void caseTrace(ocl::Context& ctx, const Scene&) {
    const int along = 24, around = 6;  // 288 triangles: a BVH a few levels deep
    IndexedMesh mesh = makeKnotMesh(along, around);
    SceneArrays a = flattenTriangles(mesh.triangleSoup());
    std::vector<dev::RayRecord> rays = test::makeRays(mesh, around, kItems).rays;  // tests/bvh_rays.h
    uint32_t n = (uint32_t)rays.size();
    ocl::Buffer rb = ocl::Buffer::fromVector(ctx, rays), nodes = ocl::Buffer::fromVector(ctx, a.nodes),
                tris = ocl::Buffer::fromVector(ctx, a.triangles);
    auto run = [&](const char* name) {
        ocl::Buffer hb(ctx, n * sizeof(dev::HitRecord));
        ocl::Kernel k = ctx.kernel("kernels/trace.cl", name);
        if (std::strcmp(name, "trace_brute_force") == 0)
            k.arg(0, tris).arg(1, (uint32_t)a.triangles.size()).arg(2, rb).arg(3, hb).arg(4, n);
        else
            k.arg(0, nodes).arg(1, tris).arg(2, rb).arg(3, hb).arg(4, n);
        k.run(n);
        return hb.readVector<dev::HitRecord>(n);
    };
    std::vector<dev::HitRecord> closest = run("trace_closest"), any = run("trace_any"), brute = run("trace_brute_force");
    size_t hits = 0;
    for (uint32_t i = 0; i < n; ++i) {
        bool hb = brute[i].prim != ~0u;
        hits += hb;
        check(hb == (closest[i].prim != ~0u), "trace_closest agrees with brute force on ray " + std::to_string(i));
        check(hb == (any[i].prim != ~0u), "trace_any agrees with brute force on ray " + std::to_string(i));
        if (hb && closest[i].prim != ~0u)
            check(std::abs(closest[i].t - brute[i].t) <= 1e-5f * brute[i].t, "closest distance on ray " + std::to_string(i));
    }
    check(hits > n / 3, "most rays hit the mesh");
}

// --- lights: kernels/test_lights.cl ---------------------------------------------------------------

// The scene uploaded as the renderer does; the test kernels take params and the scene buffers first.
struct LightRig {
    SceneArrays arrays;
    dev::RenderParams params;
    ocl::Buffer paramBuf;
    SceneBuffers buffers;

    LightRig(ocl::Context& ctx, const Scene& s)
        : arrays(flattenScene(s)), params(makeRenderParams(s, arrays)), paramBuf(ctx, sizeof(params), &params),
          buffers(ctx, arrays) {}

    cl_uint setSceneArgs(ocl::Kernel& k) const {
        cl_uint arg = 0;
        k.arg(arg++, paramBuf);
        buffers.setArgs(k, arg);
        return arg;
    }
};

// pbrt's equal-area environment map (the CLI scene has a lat-long one), plus a constant light.
Scene equalAreaEnvironmentScene() {
    Scene s;
    s.materials.push_back(SceneMaterial{});
    SceneLight env;
    env.type = SceneLight::Type::Infinite;
    env.mapping = SceneLight::Mapping::EqualAreaSquare;
    env.width = env.height = 8;
    env.filename = "synthetic";
    env.emission = glm::vec3(1.0f);
    for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x)
            for (int c = 0; c < 3; ++c) env.rgb.push_back(x == 2 && y == 5 ? 0.0f : 0.2f + 0.1f * x + 0.05f * y + 0.1f * c);
    env.worldFromLight = glm::rotate(glm::mat4(1.0f), glm::radians(35.0f), glm::normalize(glm::vec3(1, 1, 0)));
    s.lights.push_back(env);
    SceneLight c;
    c.type = SceneLight::Type::Infinite;
    c.emission = glm::vec3(0.05f);
    s.lights.push_back(c);
    return s;
}

void lightsOf(ocl::Context& ctx, const Scene& s, const char* name) {
    LightRig rig(ctx, s);
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    std::vector<dev::float4> dirs;
    for (uint32_t i = 0; i < kItems; ++i) {
        float z = 2.0f * U(rng) - 1.0f, phi = 6.2831853f * U(rng), r = std::sqrt(1.0f - z * z);
        dirs.push_back({r * std::cos(phi), r * std::sin(phi), z, 0.0f});
    }
    ocl::Buffer db = ocl::Buffer::fromVector(ctx, dirs);
    const dev::float4 points[] = {{0.1f, 0.0f, 0.3f, 0.0f}, {0.0f, 0.0f, 2.4f, 0.0f}};
    for (uint32_t light = 0; light < rig.arrays.lights.size(); ++light)
        for (const dev::float4& p : points) {
            std::string what = std::string(name) + " light " + std::to_string(light);
            ocl::Buffer out(ctx, 2 * kItems * sizeof(dev::float4));
            ocl::Kernel k = ctx.kernel("kernels/test_lights.cl", "test_light_sample");
            cl_uint arg = rig.setSceneArgs(k);
            k.arg(arg++, light);
            k.arg(arg++, p);
            k.arg(arg++, 3u);
            k.arg(arg++, out);
            k.arg(arg++, kItems);
            k.run(kItems);
            for (const dev::float4& v : out.readVector<dev::float4>(2 * kItems)) check(finite4(v), what + ": finite sample");

            ocl::Buffer pout(ctx, kItems * sizeof(dev::float4));
            ocl::Kernel kp = ctx.kernel("kernels/test_lights.cl", "test_light_pdf");
            arg = rig.setSceneArgs(kp);
            kp.arg(arg++, light);
            kp.arg(arg++, p);
            kp.arg(arg++, db);
            kp.arg(arg++, pout);
            kp.arg(arg++, kItems);
            kp.run(kItems);
            for (const dev::float4& v : pout.readVector<dev::float4>(kItems)) check(finite4(v), what + ": finite pdf");
        }
    uint32_t count = (uint32_t)rig.arrays.lights.size();
    ocl::Buffer cdf = ocl::Buffer::fromVector(ctx, rig.arrays.lightCdf), sel(ctx, kItems * sizeof(uint32_t));
    ctx.kernel("kernels/test_lights.cl", "test_light_select").arg(0, cdf).arg(1, count).arg(2, 5u).arg(3, sel).arg(4, kItems).run(kItems);
    for (uint32_t v : sel.readVector<uint32_t>(kItems)) check(v < count, std::string(name) + ": selected light in range");
}

void caseLights(ocl::Context& ctx, const Scene& scene) {
    lightsOf(ctx, scene, "scene");                          // point, distant, area, lat-long map, constant
    lightsOf(ctx, equalAreaEnvironmentScene(), "equal-area");
    ocl::Buffer out(ctx, kItems * sizeof(dev::float4)), out2(ctx, kItems * sizeof(dev::float4));
    ctx.kernel("kernels/test_lights.cl", "test_env_mappings").arg(0, 9u).arg(1, out).arg(2, out2).arg(3, kItems).run(kItems);
    for (const dev::float4& e : out.readVector<dev::float4>(kItems))
        check(std::abs(e.x) < 1e-4f && std::abs(e.y) < 1e-4f, "equal-area round trip");
}

// --- bsdf: kernels/test_bsdf.cl -------------------------------------------------------------------

dev::Material material(uint32_t type, float ax, float ay, glm::vec3 eta = glm::vec3(1.5f), glm::vec3 k = glm::vec3(0.0f)) {
    dev::Material m{};
    m.reflectance = {0.8f, 0.6f, 0.4f, 0};
    m.eta = {eta.x, eta.y, eta.z, 0};
    m.k = {k.x, k.y, k.z, 0};
    m.alpha_x = ax;
    m.alpha_y = ay;
    m.type = type;
    m.reflectance_texture = -1;
    return m;
}

void caseBsdf(ocl::Context& ctx, const Scene&) {
    const glm::vec3 cuEta(0.2f, 0.92f, 1.1f), cuK(3.9f, 2.45f, 2.14f);
    const std::vector<std::pair<const char*, dev::Material>> materials = {
        {"diffuse", material(MATERIAL_DIFFUSE, 0, 0)},
        {"mirror", material(MATERIAL_CONDUCTOR, 0, 0, cuEta, cuK)},
        {"ggx 0.3", material(MATERIAL_CONDUCTOR, 0.3f, 0.3f, cuEta, cuK)},
        {"ggx 0.05x0.4", material(MATERIAL_CONDUCTOR, 0.05f, 0.4f, cuEta, cuK)},
        {"glass", material(MATERIAL_DIELECTRIC, 0, 0)},
        {"rough glass", material(MATERIAL_DIELECTRIC, 0.3f, 0.3f)},
        {"interface", material(MATERIAL_INTERFACE, 0, 0)},
    };
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> U(-1.0f, 1.0f);
    std::vector<dev::float4> pairs, wis;
    for (uint32_t i = 0; i < kItems; ++i) {
        glm::vec3 wo = glm::normalize(glm::vec3(U(rng), U(rng), U(rng))), wi = glm::normalize(glm::vec3(U(rng), U(rng), U(rng)));
        pairs.push_back({wo.x, wo.y, wo.z, (i & 1) ? 1.0f : 0.0f});
        pairs.push_back({wi.x, wi.y, wi.z, 0.0f});
        wis.push_back({wi.x, wi.y, wi.z, 0.0f});
    }
    ocl::Buffer pb = ocl::Buffer::fromVector(ctx, pairs), wb = ocl::Buffer::fromVector(ctx, wis);
    for (const auto& [name, m] : materials) {
        ocl::Buffer mb(ctx, sizeof(m), &m);
        for (float theta : {10.0f, 60.0f, 89.9f})
            for (uint32_t entering : {1u, 0u}) {
                float t = glm::radians(theta);
                dev::float4 wo{std::sin(t) * std::cos(0.7f), std::sin(t) * std::sin(0.7f), std::cos(t), 0.0f};
                std::string what = std::string(name) + " theta " + std::to_string((int)theta) + (entering ? " entering" : " leaving");
                ocl::Buffer out(ctx, 3 * kItems * sizeof(dev::float4));
                ctx.kernel("kernels/test_bsdf.cl", "test_bsdf_sample")
                    .arg(0, mb).arg(1, wo).arg(2, entering).arg(3, 1u).arg(4, out).arg(5, kItems).run(kItems);
                for (const dev::float4& v : out.readVector<dev::float4>(3 * kItems)) check(finite4(v), what + ": finite sample");

                ocl::Buffer ev(ctx, kItems * sizeof(dev::float4));
                ctx.kernel("kernels/test_bsdf.cl", "test_bsdf_eval_wo")
                    .arg(0, mb).arg(1, wo).arg(2, entering).arg(3, wb).arg(4, ev).arg(5, kItems).run(kItems);
                for (const dev::float4& v : ev.readVector<dev::float4>(kItems)) check(finite4(v), what + ": finite eval");
            }
        ocl::Buffer ev(ctx, kItems * sizeof(dev::float4));
        ctx.kernel("kernels/test_bsdf.cl", "test_bsdf_eval").arg(0, mb).arg(1, pb).arg(2, ev).arg(3, kItems).run(kItems);
        for (const dev::float4& v : ev.readVector<dev::float4>(kItems)) check(finite4(v), std::string(name) + ": finite pair eval");

        const uint32_t items = 70, perItem = 4;
        ocl::Buffer al(ctx, 2 * items * sizeof(dev::float4));
        dev::float4 wo{0.3f, 0.2f, 0.9327379f, 0.0f};
        ctx.kernel("kernels/test_bsdf.cl", "test_bsdf_albedo")
            .arg(0, mb).arg(1, wo).arg(2, 1u).arg(3, 2u).arg(4, perItem).arg(5, al).arg(6, items).run(items);
        for (const dev::float4& v : al.readVector<dev::float4>(2 * items)) check(finite4(v), std::string(name) + ": finite albedo");
    }
}

// --- probes: kernels/probe_primary_hits.cl --------------------------------------------------------

void caseProbes(ocl::Context& ctx, const Scene& scene) {
    Renderer r(ctx, scene);
    std::vector<dev::float4> hits = r.probePrimaryHits();
    size_t hit = 0;
    for (size_t p = 0; p < hits.size() / 4; ++p) {
        hit += hits[4 * p].w == 1.0f;
        for (int k = 0; k < 4; ++k) check(finite4(hits[4 * p + k]), "probe_primary_hits: finite record");
    }
    check(hit > 0, "probe_primary_hits: some pixel hits the scene");

    const SceneArrays& a = r.arrays();
    ocl::Buffer nodes = ocl::Buffer::fromVector(ctx, a.nodes), tris = ocl::Buffer::fromVector(ctx, a.triangles),
                infos = ocl::Buffer::fromVector(ctx, a.infos), verts = ocl::Buffer::fromVector(ctx, a.vertices),
                out(ctx, 4 * sizeof(dev::float4));
    const dev::float4 rays[][2] = {{{0, -5, 1.5f, 0}, {0, 1, -0.3f, 0}},    // toward the objects
                                   {{0, 0, 4, 0}, {0.1f, 0.05f, -1, 0}},    // down onto the floor
                                   {{0, 0, 4, 0}, {0, 0, 1, 0}}};           // up: a miss
    for (const auto& rd : rays) {
        ctx.kernel("kernels/probe_primary_hits.cl", "probe_cone_hit").arg(0, nodes).arg(1, tris).arg(2, infos).arg(3, verts)
            .arg(4, rd[0]).arg(5, rd[1]).arg(6, 0.01f).arg(7, 0.001f).arg(8, out).run(1, 1);
        for (const dev::float4& v : out.readVector<dev::float4>(4)) check(finite4(v), "probe_cone_hit: finite record");
    }
}

// --- render: kernels/render.cl, in slices ---------------------------------------------------------

// The CLI run (run_oclgrind.sh) renders the whole film in one launch; this cuts it into launches
// of a few pixels (pixel_begin > 0, the last slice short) and covers each MIS mode.
void caseRender(ocl::Context& ctx, const Scene& scene) {
    Renderer r(ctx, scene);
    for (uint32_t mis : {MIS_BOTH, MIS_LIGHT_ONLY, MIS_BSDF_ONLY}) {
        RenderOptions o;
        o.spp = 4;
        o.seed = 5;
        o.misMode = mis;
        o.samplesPerLaunch = 1;
        o.maxPixelSamplesPerLaunch = 10;
        RenderStats stats;
        Image img = r.render(o, stats);
        std::string what = "render mis_mode " + std::to_string(mis);
        check(stats.nonfinite == 0, what + ": " + std::to_string(stats.nonfinite) + " non-finite samples");
        check(stats.rays > 0, what + ": rays traced");
        for (float v : img.rgb) check(std::isfinite(v) && v >= 0.0f, what + ": finite, non-negative pixels");
    }
}

// --- media: kernels/test_media.cl, and tiny renders of a fog and a grid ------------------------

std::string sceneDir = ".";  // the directory of the SCENE argument: tiny_fog.pbrt, tiny_grid.pbrt

// The samplers of tests/media_sampling_test.cpp, a few geometries each (the far light and short
// segment, an infinite b, the degenerate setups), on the media of tiny_fog.pbrt and tiny_grid.pbrt
// as the renderer uploads them (grid: rays through the box, along a face, from outside; density
// lookups inside, on and beyond the padded box). Then each scene rendered in every
// --media-sampling mode, in launches of 10 pixels.
void caseMedia(ocl::Context& ctx, const Scene&) {
    const char* program = "kernels/test_media.cl";
    auto finiteAll = [](const std::vector<dev::float4>& v) {
        for (const dev::float4& x : v)
            if (!finite4(x)) return false;
        return true;
    };
    struct Eq {
        const char* name;
        dev::float4 o, d, c;
        float a, b;
    };
    const float inf = INFINITY;
    const Eq eqs[] = {{"foot inside", {0, 0, 0, 0}, {1, 0, 0, 0}, {2, 1, 0, 0}, 0.0f, 5.0f},
                      {"far light, b - a 1e-7", {0, 0, 0, 0}, {1, 0, 0, 0}, {1e4f, 1, 0, 0}, 0.0f, 1e-7f},
                      {"infinite b", {0, 0, 0, 0}, {1, 0, 0, 0}, {1, 0.7f, 0, 0}, 0.0f, inf},
                      {"D 1e-6", {0, 0, 0, 0}, {1, 0, 0, 0}, {-0.5f, 1e-6f, 0, 0}, 0.0f, 2.0f},
                      {"a = b", {0, 0, 0, 0}, {1, 0, 0, 0}, {1, 0.5f, 0, 0}, 1.0f, 1.0f},
                      {"D = 0", {0, 0, 0, 0}, {1, 0, 0, 0}, {1, 0, 0, 0}, 0.0f, 2.0f}};
    std::vector<float> ts;
    for (uint32_t i = 0; i < kItems; ++i) ts.push_back(6.0f * i / kItems);
    ocl::Buffer tb = ocl::Buffer::fromVector(ctx, ts);
    for (const Eq& e : eqs) {
        ocl::Buffer out(ctx, 2 * kItems * sizeof(dev::float4)), pout(ctx, kItems * sizeof(float));
        ctx.kernel(program, "test_equiangular_sample")
            .arg(0, e.o).arg(1, e.d).arg(2, e.a).arg(3, e.b).arg(4, e.c).arg(5, 3u).arg(6, out).arg(7, kItems).run(kItems);
        std::vector<dev::float4> v = out.readVector<dev::float4>(2 * kItems);
        for (uint32_t i = 0; i < kItems; ++i) {
            const dev::float4& s = v[2 * i];
            check(!std::isnan(s.x) && !std::isnan(s.y), std::string("equiangular ") + e.name + ": no NaN");
            if (s.w != 0.0f) check(s.x >= e.a && s.x <= e.b && std::isfinite(s.y) && s.y > 0.0f, std::string("equiangular ") + e.name + ": t in [a, b], finite pdf");
        }
        ctx.kernel(program, "test_equiangular_pdf")
            .arg(0, e.o).arg(1, e.d).arg(2, e.a).arg(3, e.b).arg(4, e.c).arg(5, tb).arg(6, pout).arg(7, kItems).run(kItems);
        for (float p : pout.readVector<float>(kItems)) check(std::isfinite(p) && p >= 0.0f, std::string("equiangular pdf ") + e.name);
    }
    for (float g : {0.0f, 0.9f, -0.7f}) {
        ocl::Buffer out(ctx, 2 * kItems * sizeof(dev::float4));
        ctx.kernel(program, "test_phase_sample").arg(0, dev::float4{0.3f, -0.5f, 0.8124038f, 0}).arg(1, g).arg(2, 4u)
            .arg(3, out).arg(4, kItems).run(kItems);
        check(finiteAll(out.readVector<dev::float4>(2 * kItems)), "phase_sample g " + std::to_string(g) + ": finite");
    }

    for (const char* file : {"tiny_fog.pbrt", "tiny_grid.pbrt"}) {
        const std::string path = sceneDir + "/" + file;
        Scene s = parseSceneFile(path);
        SceneArrays a = flattenScene(s);
        check(!a.media.empty(), path + ": has a medium");
        std::vector<float> dens = a.mediumDensity.empty() ? std::vector<float>{0.0f} : a.mediumDensity;
        ocl::Buffer db = ocl::Buffer::fromVector(ctx, dens);
        for (size_t mi = 0; mi < a.media.size(); ++mi) {
            const dev::Medium& m = a.media[mi];
            std::string what = std::string(file) + " medium " + std::to_string(mi);
            ocl::Buffer mb(ctx, sizeof(m), &m);
            // Rays in world space: through the box obliquely, along the floor of the box (z = 0.05,
            // a face), from outside and away; their lengths cover the whole box and beyond.
            const dev::float4 rays[][2] = {{{-2.0f, -1.5f, 0.3f, 0}, {0.8164966f, 0.4082483f, 0.4082483f, 0}},
                                           {{-2.0f, 0.1f, 0.05f, 0}, {1, 0, 0, 0}},
                                           {{0.2f, 0.1f, 0.6f, 0}, {0, 0, -1, 0}},
                                           {{3.0f, 3.0f, 3.0f, 0}, {0.5773503f, 0.5773503f, 0.5773503f, 0}}};
            for (const auto& r : rays) {
                ocl::Buffer out(ctx, 2 * kItems * sizeof(dev::float4)), tout(ctx, kItems * sizeof(dev::float4)),
                    pout(ctx, kItems * sizeof(float));
                ctx.kernel(program, "test_medium_distance")
                    .arg(0, mb).arg(1, db).arg(2, r[0]).arg(3, r[1]).arg(4, 5.0f).arg(5, 6u).arg(6, out).arg(7, kItems).run(kItems);
                check(finiteAll(out.readVector<dev::float4>(2 * kItems)), what + ": finite delta tracking");
                for (uint32_t estimator : {TRANSMITTANCE_RATIO, TRANSMITTANCE_SERIES}) {
                    ctx.kernel(program, "test_medium_transmittance")
                        .arg(0, mb).arg(1, db).arg(2, r[0]).arg(3, r[1]).arg(4, 0.5f).arg(5, 5.0f).arg(6, 7u).arg(7, estimator)
                        .arg(8, tout).arg(9, kItems).run(kItems);
                    check(finiteAll(tout.readVector<dev::float4>(kItems)),
                          what + (estimator == TRANSMITTANCE_RATIO ? ": finite ratio tracking" : ": finite unbiased march"));
                }
                ctx.kernel(program, "test_medium_distance_pdf")
                    .arg(0, mb).arg(1, db).arg(2, r[0]).arg(3, r[1]).arg(4, tb).arg(5, pout).arg(6, kItems).run(kItems);
                for (float p : pout.readVector<float>(kItems)) check(std::isfinite(p) && p >= 0.0f, what + ": finite distance pdf");
            }
            if (m.type == MEDIUM_GRID) {
                std::vector<dev::float4> pts;
                for (uint32_t i = 0; i < kItems; ++i) {
                    // Grid coordinates from -2 to n + 1 on each axis, every 5th on an integer point.
                    float u = (float)i / kItems;
                    dev::float4 p{-2.0f + u * (m.nx + 3), -2.0f + std::fmod(7.0f * u, 1.0f) * (m.ny + 3),
                                  -2.0f + std::fmod(13.0f * u, 1.0f) * (m.nz + 3), 0};
                    if (i % 5 == 0) p = {std::floor(p.x), std::floor(p.y), std::floor(p.z), 0};
                    pts.push_back(p);
                }
                ocl::Buffer pb = ocl::Buffer::fromVector(ctx, pts), out(ctx, kItems * sizeof(float));
                ctx.kernel(program, "test_medium_density").arg(0, mb).arg(1, db).arg(2, pb).arg(3, out).arg(4, kItems).run(kItems);
                for (float v : out.readVector<float>(kItems)) check(std::isfinite(v) && v >= 0.0f, what + ": finite density");
            }
        }

        Renderer r(ctx, s);
        for (uint32_t mode : {MEDIA_SAMPLING_DELTA, MEDIA_SAMPLING_EQUIANGULAR, MEDIA_SAMPLING_MIS, MEDIA_SAMPLING_MARCH}) {
            RenderOptions o;
            o.spp = 2;
            o.seed = 5;
            o.mediaSampling = mode;
            o.samplesPerLaunch = 1;
            o.maxPixelSamplesPerLaunch = 10;
            RenderStats stats;
            Image img = r.render(o, stats);
            std::string what = std::string(file) + " media_sampling " + std::to_string(mode);
            check(stats.nonfinite == 0, what + ": " + std::to_string(stats.nonfinite) + " non-finite samples");
            check(stats.rays > 0, what + ": rays traced");
            double sum = 0;
            for (float v : img.rgb) {
                check(std::isfinite(v) && v >= 0.0f, what + ": finite, non-negative pixels");
                sum += v;
            }
            check(sum > 0.0, what + ": some light reaches the camera");
        }
    }
}

}  // namespace
}  // namespace kettle

int main(int argc, char** argv) {
    using namespace kettle;
    const std::vector<std::pair<std::string, std::function<void(ocl::Context&, const Scene&)>>> cases = {
        {"layout", caseLayout}, {"trace", caseTrace}, {"lights", caseLights}, {"bsdf", caseBsdf}, {"probes", caseProbes},
        {"render", caseRender}, {"media", caseMedia}};
    std::setvbuf(stdout, nullptr, _IOLBF, 0);  // keep stdout and stderr lines in order in the log
    if (argc < 3) {
        std::fprintf(stderr, "usage: %s SCENE.pbrt CASE...   (cases: layout trace lights bsdf probes render media)\n", argv[0]);
        return 2;
    }
    try {
        Scene scene = parseSceneFile(argv[1]);
        std::string arg1 = argv[1];
        size_t slash = arg1.find_last_of('/');
        sceneDir = slash == std::string::npos ? "." : arg1.substr(0, slash);
        const char* choice = std::getenv("KETTLE_DEVICE");
        ocl::Context ctx(ocl::selectDevice(choice ? choice : ""));
        std::printf("kernel_cases: device %s / %s\n", ctx.device().platformName.c_str(), ctx.device().deviceName.c_str());
        for (int i = 2; i < argc; ++i) {
            bool found = false;
            for (const auto& [name, run] : cases)
                if (name == argv[i]) {
                    found = true;
                    int before = failures;
                    run(ctx, scene);
                    std::printf("kernel_cases: %s %s\n", name.c_str(), failures == before ? "ok" : "FAILED");
                }
            if (!found) {
                std::fprintf(stderr, "kernel_cases: unknown case \"%s\"\n", argv[i]);
                return 2;
            }
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "kernel_cases: %s\n", e.what());
        return 1;
    }
    if (failures) std::fprintf(stderr, "kernel_cases: %d checks failed\n", failures);
    return failures ? 1 : 0;
}
