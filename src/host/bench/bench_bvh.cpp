#include "bench/bench_bvh.h"

#include "bench/test_mesh.h"
#include "cl/runtime.h"
#include "render/scene_arrays.h"
#include "scene/ply.h"

#include <embree3/rtcore.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <thread>

namespace kettle {
namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

dev::RayRecord makeRay(glm::vec3 o, glm::vec3 d, float tmin = 0.0f, float tmax = INFINITY) {
    return {{o.x, o.y, o.z, tmin}, {d.x, d.y, d.z, tmax}};
}

// Camera rays looking at the mesh's bounding box from outside.
std::vector<dev::RayRecord> primaryRays(glm::vec3 lo, glm::vec3 hi, int res) {
    glm::vec3 centre = 0.5f * (lo + hi);
    float radius = 0.5f * glm::length(hi - lo);
    glm::vec3 eye = centre + radius * glm::vec3(0.3f, -1.6f, 0.9f);
    glm::vec3 fwd = glm::normalize(centre - eye);
    glm::vec3 right = glm::normalize(glm::cross(fwd, glm::vec3(0, 0, 1)));
    glm::vec3 up = glm::cross(right, fwd);
    float t = std::tan(glm::radians(40.0f) * 0.5f);
    std::vector<dev::RayRecord> rays;
    rays.reserve((size_t)res * res);
    for (int y = 0; y < res; ++y)
        for (int x = 0; x < res; ++x) {
            float sx = (2.0f * (x + 0.5f) / res - 1.0f) * t, sy = (1.0f - 2.0f * (y + 0.5f) / res) * t;
            rays.push_back(makeRay(eye, glm::normalize(fwd + sx * right + sy * up)));
        }
    return rays;
}

// From each primary hit, a cosine-distributed direction about the normal facing the ray.
std::vector<dev::RayRecord> bounceRays(const std::vector<dev::RayRecord>& primary, const std::vector<dev::HitRecord>& hits,
                                       const SceneArrays& arrays) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    std::vector<dev::RayRecord> rays;
    for (size_t i = 0; i < primary.size(); ++i) {
        if (hits[i].prim == ~0u) continue;
        const dev::Triangle& tri = arrays.triangles[hits[i].prim];
        glm::vec3 v0(tri.v0.x, tri.v0.y, tri.v0.z), v1(tri.v1.x, tri.v1.y, tri.v1.z), v2(tri.v2.x, tri.v2.y, tri.v2.z);
        glm::vec3 o(primary[i].origin.x, primary[i].origin.y, primary[i].origin.z);
        glm::vec3 d(primary[i].direction.x, primary[i].direction.y, primary[i].direction.z);
        glm::vec3 n = glm::normalize(glm::cross(v1 - v0, v2 - v0));
        if (glm::dot(n, d) > 0.0f) n = -n;
        glm::vec3 p = o + hits[i].t * d + 1e-4f * n;
        glm::vec3 a = std::abs(n.x) > 0.9f ? glm::vec3(0, 1, 0) : glm::vec3(1, 0, 0);
        glm::vec3 tt = glm::normalize(glm::cross(a, n)), bb = glm::cross(n, tt);
        float r = std::sqrt(U(rng)), phi = 6.2831853f * U(rng);
        glm::vec3 w = r * std::cos(phi) * tt + r * std::sin(phi) * bb + std::sqrt(std::max(0.0f, 1.0f - r * r)) * n;
        rays.push_back(makeRay(p, glm::normalize(w)));
    }
    return rays;
}

struct Timed {
    double seconds = std::numeric_limits<double>::infinity();
    std::vector<float> t;  // hit distances (inf = miss)
};

Timed traceKernel(ocl::Context& ctx, ocl::Kernel& kernel, const ocl::Buffer& nodes, const ocl::Buffer& tris,
                  const std::vector<dev::RayRecord>& rays, int repeat) {
    ocl::Buffer rayBuf = ocl::Buffer::fromVector(ctx, rays);
    ocl::Buffer hitBuf(ctx, rays.size() * sizeof(dev::HitRecord));
    uint32_t count = (uint32_t)rays.size();
    kernel.arg(0, nodes).arg(1, tris).arg(2, rayBuf).arg(3, hitBuf).arg(4, count);
    kernel.run(rays.size());  // warm-up: PoCL compiles per local size at the first launch
    Timed out;
    for (int r = 0; r < repeat; ++r) {
        auto start = Clock::now();
        kernel.run(rays.size());
        out.seconds = std::min(out.seconds, since(start));
    }
    std::vector<dev::HitRecord> hits = hitBuf.readVector<dev::HitRecord>(rays.size());
    for (const auto& h : hits) out.t.push_back(h.t);
    return out;
}

Timed traceEmbree(RTCScene scene, const std::vector<dev::RayRecord>& rays, int threads, int repeat) {
    Timed out;
    out.t.assign(rays.size(), INFINITY);
    auto work = [&](size_t begin, size_t end) {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        for (size_t i = begin; i < end; ++i) {
            RTCRayHit rh;
            const dev::RayRecord& r = rays[i];
            rh.ray.org_x = r.origin.x; rh.ray.org_y = r.origin.y; rh.ray.org_z = r.origin.z;
            rh.ray.dir_x = r.direction.x; rh.ray.dir_y = r.direction.y; rh.ray.dir_z = r.direction.z;
            rh.ray.tnear = r.origin.w;
            rh.ray.tfar = r.direction.w;
            rh.ray.time = 0.0f;
            rh.ray.mask = ~0u;
            rh.ray.id = 0;
            rh.ray.flags = 0;
            rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
            rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
            rtcIntersect1(scene, &context, &rh);
            out.t[i] = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? INFINITY : rh.ray.tfar;
        }
    };
    for (int rep = 0; rep < repeat; ++rep) {
        auto start = Clock::now();
        std::vector<std::thread> pool;
        size_t chunk = (rays.size() + threads - 1) / threads;
        for (int k = 0; k < threads; ++k) {
            size_t b = std::min(rays.size(), k * chunk), e = std::min(rays.size(), b + chunk);
            pool.emplace_back(work, b, e);
        }
        for (auto& th : pool) th.join();
        out.seconds = std::min(out.seconds, since(start));
    }
    return out;
}

double agreement(const std::vector<float>& a, const std::vector<float>& b) {
    size_t same = 0;
    for (size_t i = 0; i < a.size(); ++i) {
        bool missA = std::isinf(a[i]), missB = std::isinf(b[i]);
        if (missA && missB) ++same;
        else if (!missA && !missB && std::abs(a[i] - b[i]) <= 1e-4f * std::max(1.0f, std::abs(a[i]))) ++same;
    }
    return a.empty() ? 1.0 : (double)same / a.size();
}

}  // namespace

int runBenchBvh(const BenchBvhArgs& args) {
    IndexedMesh mesh;
    std::string meshName;
    if (args.meshPath.empty()) {
        mesh = makeKnotMesh(1024, 64);
        meshName = "generated torus-knot tube";
    } else {
        SceneMesh ply = readPly(args.meshPath);
        mesh.positions = ply.positions;
        mesh.indices = ply.indices;
        meshName = args.meshPath;
    }
    int threads = args.threads > 0 ? args.threads : (int)std::max(1u, std::thread::hardware_concurrency());
    std::vector<glm::vec3> soup = mesh.triangleSoup();
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const glm::vec3& p : mesh.positions) { lo = glm::min(lo, p); hi = glm::max(hi, p); }

    auto t0 = Clock::now();
    SceneArrays arrays = flattenTriangles(soup);
    double ourBuild = since(t0);

    ocl::DeviceInfo dev = ocl::selectDevice(args.device);
    ocl::Context ctx(dev);
    ocl::Buffer nodes = ocl::Buffer::fromVector(ctx, arrays.nodes), tris = ocl::Buffer::fromVector(ctx, arrays.triangles);
    ocl::Kernel kernel = ctx.kernel("kernels/trace.cl", "trace_closest");

    RTCDevice edev = rtcNewDevice(("threads=" + std::to_string(threads)).c_str());
    if (!edev) throw std::runtime_error("Embree: rtcNewDevice failed");
    RTCScene escene = rtcNewScene(edev);
    RTCGeometry geom = rtcNewGeometry(edev, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = (float*)rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                               mesh.positions.size());
    for (size_t i = 0; i < mesh.positions.size(); ++i) {
        vb[3 * i] = mesh.positions[i].x; vb[3 * i + 1] = mesh.positions[i].y; vb[3 * i + 2] = mesh.positions[i].z;
    }
    auto* ib = (uint32_t*)rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t),
                                                  mesh.triangleCount());
    std::copy(mesh.indices.begin(), mesh.indices.end(), ib);
    rtcCommitGeometry(geom);
    rtcAttachGeometry(escene, geom);
    rtcReleaseGeometry(geom);
    auto t1 = Clock::now();
    rtcCommitScene(escene);
    double embreeBuild = since(t1);

    std::printf("bench-bvh: %s, %zu triangles; device [%d] %s / %s; Embree %d threads\n", meshName.c_str(),
                mesh.triangleCount(), dev.index, dev.platformName.c_str(), dev.deviceName.c_str(), threads);
    std::printf("build: kettle binned SAH %.3f s (%zu nodes, depth %d), Embree %.3f s\n", ourBuild, arrays.nodes.size(),
                arrays.bvhDepth, embreeBuild);
    std::printf("kernel build %.2f s\n", ctx.buildSeconds());

    std::vector<dev::RayRecord> primary = primaryRays(lo, hi, args.resolution);
    Timed kp = traceKernel(ctx, kernel, nodes, tris, primary, args.repeat);
    // Bounce rays start from the kernel's primary hits, so both tracers get the same set.
    std::vector<dev::HitRecord> hits(primary.size());
    for (size_t i = 0; i < primary.size(); ++i) {
        hits[i].t = kp.t[i];
        hits[i].prim = ~0u;
    }
    {
        ocl::Buffer rb = ocl::Buffer::fromVector(ctx, primary);
        ocl::Buffer hb(ctx, primary.size() * sizeof(dev::HitRecord));
        uint32_t count = (uint32_t)primary.size();
        kernel.arg(0, nodes).arg(1, tris).arg(2, rb).arg(3, hb).arg(4, count);
        kernel.run(primary.size());
        hits = hb.readVector<dev::HitRecord>(primary.size());
    }
    std::vector<dev::RayRecord> bounce = bounceRays(primary, hits, arrays);
    Timed kb = traceKernel(ctx, kernel, nodes, tris, bounce, args.repeat);
    Timed ep = traceEmbree(escene, primary, threads, args.repeat);
    Timed eb = traceEmbree(escene, bounce, threads, args.repeat);

    auto row = [](const char* name, size_t n, const Timed& k, const Timed& e) {
        double kr = n / k.seconds, er = n / e.seconds;
        std::printf("%-8s %8zu rays  kernel %8.2f Mrays/s  Embree %8.2f Mrays/s  ratio %.2f  agree %.4f%%\n", name, n,
                    kr / 1e6, er / 1e6, kr / er, 100.0 * agreement(k.t, e.t));
    };
    row("primary", primary.size(), kp, ep);
    row("bounce", bounce.size(), kb, eb);
    size_t total = primary.size() + bounce.size();
    double ks = kp.seconds + kb.seconds, es = ep.seconds + eb.seconds;
    std::printf("all      %8zu rays  kernel %8.2f Mrays/s  Embree %8.2f Mrays/s  ratio %.2f\n", total, total / ks / 1e6,
                total / es / 1e6, es / ks);
    rtcReleaseScene(escene);
    rtcReleaseDevice(edev);
    return 0;
}

}  // namespace kettle
