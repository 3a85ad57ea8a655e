// Light samplers against their pdfs on the device: environment maps (both mappings, rotated),
// triangle lights by area converted to solid angle, power-proportional light selection; and the
// environment map's coordinate mappings.
#include "device_fixture.h"
#include "render/renderer.h"
#include "shared/types.h"
#include "statistics.h"

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace kettle {
namespace {

// The scene on the device, as the renderer uploads it: the test kernels take the render
// kernel's scene parameters (params, then the scene buffers) first.
struct LightRig {
    Scene scene;
    SceneArrays arrays;
    dev::RenderParams params;
    ocl::Buffer paramBuf;
    SceneBuffers buffers;

    explicit LightRig(Scene s)
        : scene(std::move(s)), arrays(flattenScene(scene)), params(makeRenderParams(scene, arrays)),
          paramBuf(test::deviceContext(), sizeof(params), &params), buffers(test::deviceContext(), arrays) {}

    // Sets params and the scene buffers; returns the index of the next argument.
    cl_uint setSceneArgs(ocl::Kernel& k) const {
        cl_uint arg = 0;
        k.arg(arg++, paramBuf);
        buffers.setArgs(k, arg);
        return arg;
    }

    std::vector<dev::float4> sample(uint32_t light, glm::vec3 p, uint32_t n, uint32_t seed = 3) {
        ocl::Context& ctx = test::deviceContext();
        ocl::Buffer out(ctx, 2 * n * sizeof(dev::float4));
        ocl::Kernel k = ctx.kernel("kernels/test_lights.cl", "test_light_sample");
        cl_uint arg = setSceneArgs(k);
        k.arg(arg++, light);
        k.arg(arg++, f4(p));
        k.arg(arg++, seed);
        k.arg(arg++, out);
        k.arg(arg++, n);
        k.run(n);
        return out.readVector<dev::float4>(2 * n);
    }

    std::vector<dev::float4> pdf(uint32_t light, glm::vec3 p, const std::vector<dev::float4>& dirs) {
        ocl::Context& ctx = test::deviceContext();
        ocl::Buffer db = ocl::Buffer::fromVector(ctx, dirs), out(ctx, dirs.size() * sizeof(dev::float4));
        uint32_t n = (uint32_t)dirs.size();
        ocl::Kernel k = ctx.kernel("kernels/test_lights.cl", "test_light_pdf");
        cl_uint arg = setSceneArgs(k);
        k.arg(arg++, light);
        k.arg(arg++, f4(p));
        k.arg(arg++, db);
        k.arg(arg++, out);
        k.arg(arg++, n);
        k.run(n);
        return out.readVector<dev::float4>(n);
    }
};

// Chi-square of sampled directions over the whole sphere (theta x phi cells), expected counts
// from the pdf integrated with sub x sub midpoint sub-samples per cell. Also every sample's pdf
// and radiance must match the pdf query in the same direction (allowing `mismatchShare` of
// samples on texel or edge boundaries, where float rounding may pick the neighbour).
// interiorOnly: for a pdf with a sharp support boundary (a triangle's outline), midpoint
// integration misses slivers of it in the boundary cells; the test is then conditional on the
// cells entirely inside the support (all sub-samples > 0): their counts, given their total, are
// multinomial with the renormalised expected shares.
void checkSphereSampler(LightRig& rig, uint32_t light, glm::vec3 p, double alpha, int thetaBins, int phiBins, int sub,
                        double mismatchShare, bool interiorOnly = false) {
    const uint32_t N = 1000000;
    const double dTheta = M_PI / thetaBins, dPhi = 2 * M_PI / phiBins;
    std::vector<dev::float4> s = rig.sample(light, p, N);
    std::vector<double> observed(thetaBins * phiBins, 0.0);
    std::vector<dev::float4> check;
    std::vector<uint32_t> checkIndex;
    for (uint32_t k = 0; k < N; ++k) {
        if (s[2 * k + 1].w == 0.0f) continue;
        glm::vec3 w(s[2 * k].x, s[2 * k].y, s[2 * k].z);
        double th = std::acos(std::clamp((double)w.z, -1.0, 1.0)), ph = std::atan2(w.y, w.x);
        if (ph < 0) ph += 2 * M_PI;
        int i = std::min(thetaBins - 1, (int)(th / dTheta)), j = std::min(phiBins - 1, (int)(ph / dPhi));
        observed[i * phiBins + j] += 1.0;
        if (k % 20 == 0) {
            check.push_back(f4(w));
            checkIndex.push_back(k);
        }
    }
    std::vector<dev::float4> grid;
    for (int i = 0; i < thetaBins; ++i)
        for (int j = 0; j < phiBins; ++j)
            for (int a = 0; a < sub; ++a)
                for (int b = 0; b < sub; ++b) {
                    double th = (i + (a + 0.5) / sub) * dTheta, ph = (j + (b + 0.5) / sub) * dPhi;
                    grid.push_back(f4(glm::vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th))));
                }
    std::vector<dev::float4> pdfs = rig.pdf(light, p, grid);

    std::vector<double> expected(thetaBins * phiBins, 0.0);
    std::vector<bool> interior(thetaBins * phiBins, true);
    size_t g = 0;
    for (int i = 0; i < thetaBins; ++i)
        for (int j = 0; j < phiBins; ++j)
            for (int a = 0; a < sub; ++a) {
                double th = (i + (a + 0.5) / sub) * dTheta;
                for (int b = 0; b < sub; ++b, ++g) {
                    expected[i * phiBins + j] += pdfs[g].w * std::sin(th) * dTheta * dPhi / (sub * sub) * N;
                    if (!(pdfs[g].w > 0.0f)) interior[i * phiBins + j] = false;
                }
            }
    if (interiorOnly) {
        double obsIn = 0.0, expIn = 0.0;
        for (size_t c = 0; c < expected.size(); ++c) {
            if (!interior[c]) observed[c] = expected[c] = 0.0;
            obsIn += observed[c];
            expIn += expected[c];
        }
        ASSERT_GT(obsIn, 0.5 * N) << "most samples should fall in interior cells";
        for (double& e : expected) e *= obsIn / expIn;
    }
    test::Chi2Result r = test::chi2Test(observed, expected);
    EXPECT_GT(r.pValue, alpha) << "chi2 " << r.statistic << " dof " << r.dof;

    std::vector<dev::float4> q = rig.pdf(light, p, check);

    size_t mismatch = 0;
    for (size_t c = 0; c < q.size(); ++c) {
        const dev::float4& smp = s[2 * checkIndex[c]];
        const dev::float4& rad = s[2 * checkIndex[c] + 1];
        bool pdfOk = std::abs(smp.w - q[c].w) <= 1e-3f * q[c].w;
        bool radOk = std::abs(rad.x - q[c].x) <= 1e-4f * std::max(1.0f, q[c].x);
        if (!pdfOk || !radOk) ++mismatch;
    }
    EXPECT_LE(mismatch, (size_t)(mismatchShare * q.size()) + 0) << "of " << q.size();
}

Scene sceneWithEnvironment(SceneLight::Mapping mapping, int w, int h, glm::vec3 constant) {
    Scene s;
    s.materials.push_back(SceneMaterial{});
    SceneLight env;
    env.type = SceneLight::Type::Infinite;
    env.mapping = mapping;
    env.width = w;
    env.height = h;
    env.filename = "synthetic";
    env.emission = glm::vec3(1.0f);
    env.rgb.resize((size_t)w * h * 3);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            float v = 0.2f + 0.8f * (float)x / w + 0.5f * (float)y / h;
            if (x == w / 3 && y == h / 4) v = 8.0f;  // one bright texel
            if (x == w / 2 && y == h / 2) v = 0.0f;  // one black texel
            for (int c = 0; c < 3; ++c) env.rgb[3 * ((size_t)y * w + x) + c] = v * (c == 0 ? 1.0f : 0.7f);
        }
    env.worldFromLight = glm::rotate(glm::mat4(1.0f), glm::radians(35.0f), glm::normalize(glm::vec3(1, 1, 0)));
    s.lights.push_back(env);
    if (constant != glm::vec3(0.0f)) {
        SceneLight c;
        c.type = SceneLight::Type::Infinite;
        c.emission = constant;
        s.lights.push_back(c);
    }
    return s;
}

const double kAlpha = test::sidak(0.01, 4);  // the four chi-square tests of this file

}  // namespace

TEST(Light, EnvironmentMappingsRoundTripAndEqualAreaIsUniform) {
    ocl::Context& ctx = test::deviceContext();
    const uint32_t n = 400000;
    ocl::Buffer out(ctx, n * sizeof(dev::float4)), out2(ctx, n * sizeof(dev::float4));
    ctx.kernel("kernels/test_lights.cl", "test_env_mappings").arg(0, 9u).arg(1, out).arg(2, out2).arg(3, n).run(n);
    std::vector<dev::float4> d = out.readVector<dev::float4>(n), dirs = out2.readVector<dev::float4>(n);
    float worstEA = 0.0f, worstLL = 0.0f;
    for (const dev::float4& e : d) {
        worstEA = std::max({worstEA, std::abs(e.x), std::abs(e.y)});
        float du = std::abs(e.z);
        worstLL = std::max({worstLL, std::min(du, 1.0f - du), std::abs(e.w)});  // u wraps at 1
    }
    EXPECT_LT(worstEA, 2e-5f);
    EXPECT_LT(worstLL, 2e-5f);
    // Uniform square points must land uniformly on the sphere: equal cells in (cos theta, phi).
    const int zb = 32, pb = 64;
    std::vector<double> obs(zb * pb, 0.0), expct(zb * pb, (double)n / (zb * pb));
    float worstLength = 0.0f;
    for (const dev::float4& w : dirs) {
        worstLength = std::max(worstLength, std::abs(w.w - 1.0f));
        double ph = std::atan2(w.y, w.x);
        if (ph < 0) ph += 2 * M_PI;
        int i = std::min(zb - 1, (int)((w.z + 1.0) / 2.0 * zb)), j = std::min(pb - 1, (int)(ph / (2 * M_PI) * pb));
        obs[i * pb + j] += 1.0;
    }
    EXPECT_LT(worstLength, 1e-5f);
    test::Chi2Result r = test::chi2Test(obs, expct);
    EXPECT_GT(r.pValue, kAlpha) << "chi2 " << r.statistic << " dof " << r.dof;
}

TEST(Light, EqualAreaEnvironmentSamplingPassesChi2) {
    LightRig rig(sceneWithEnvironment(SceneLight::Mapping::EqualAreaSquare, 32, 32, glm::vec3(0.05f)));
    ASSERT_EQ(rig.arrays.envLightIndex, 0u);
    checkSphereSampler(rig, 0, glm::vec3(0.0f), kAlpha, 64, 128, 12, 1e-3);
}

TEST(Light, LatLongEnvironmentSamplingPassesChi2) {
    LightRig rig(sceneWithEnvironment(SceneLight::Mapping::LatLong, 64, 32, glm::vec3(0.0f)));
    checkSphereSampler(rig, 0, glm::vec3(0.0f), kAlpha, 64, 128, 12, 1e-3);
}

// A large triangle close to the point (its solid angle is far from the area-sampling limit).
TEST(Light, TriangleSamplingPassesChi2) {
    Scene s;
    s.materials.push_back(SceneMaterial{});
    SceneMesh tri;
    tri.positions = {{-1.0f, -0.5f, 0.6f}, {1.5f, -0.8f, 0.9f}, {0.2f, 1.4f, 0.3f}};
    tri.indices = {0, 1, 2};
    tri.emission = glm::vec3(2.0f);
    tri.twoSided = true;
    s.meshes.push_back(tri);
    LightRig rig(s);
    ASSERT_EQ(rig.arrays.lights.size(), 1u);
    ASSERT_EQ(rig.arrays.lights[0].type, LIGHT_TRIANGLE);
    glm::vec3 p(0.1f, 0.0f, 0.0f);
    checkSphereSampler(rig, 0, p, kAlpha, 64, 128, 12, 1e-3, /*interiorOnly=*/true);

    // E[1 / pdf] is the triangle's solid angle (Van Oosterom & Strackee 1983), within 4 standard
    // errors: checks the normalisation the conditional chi-square cannot see.
    glm::dvec3 a = glm::dvec3(tri.positions[0]) - glm::dvec3(p), b = glm::dvec3(tri.positions[1]) - glm::dvec3(p),
               c = glm::dvec3(tri.positions[2]) - glm::dvec3(p);
    double la = glm::length(a), lb = glm::length(b), lc = glm::length(c);
    double omega = 2.0 * std::atan2(std::abs(glm::dot(a, glm::cross(b, c))),
                                    la * lb * lc + glm::dot(a, b) * lc + glm::dot(a, c) * lb + glm::dot(b, c) * la);
    std::vector<dev::float4> smp = rig.sample(0, p, 200000, 11);
    double sum = 0.0, sum2 = 0.0;
    for (size_t k = 0; k < 200000; ++k) {
        double inv = smp[2 * k + 1].w > 0.0f ? 1.0 / smp[2 * k].w : 0.0;
        sum += inv;
        sum2 += inv * inv;
    }
    double mean = sum / 200000, se = std::sqrt((sum2 / 200000 - mean * mean) / 200000);
    EXPECT_NEAR(mean, omega, 4.0 * se) << "solid angle " << omega;
}

// A one-sided emitter emits on its winding's side, or where its vertex normals point when it has
// them (pbrt-v4 turns the geometric normal toward the shading normal).
TEST(Light, OneSidedEmitterFacesItsNormals) {
    for (bool flippedNormals : {false, true}) {
        Scene s;
        s.materials.push_back(SceneMaterial{});
        SceneMesh m;
        m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};  // winding normal +z
        m.indices = {0, 1, 2};
        m.emission = glm::vec3(1.0f);
        if (flippedNormals) m.normals.assign(3, glm::vec3(0, 0, -1));
        s.meshes.push_back(m);
        SceneArrays a = flattenScene(s);
        ASSERT_EQ(a.lights.size(), 1u);
        const dev::Light& l = a.lights[0];
        glm::vec3 p0(l.position.x, l.position.y, l.position.z), p1(l.p1.x, l.p1.y, l.p1.z), p2(l.p2.x, l.p2.y, l.p2.z);
        EXPECT_EQ(glm::cross(p1 - p0, p2 - p0).z > 0.0f, !flippedNormals);
    }
}

// Zero-area emitters (degenerate triangles) are no lights at all: no entry, no division by a zero
// area, and the rest of the mesh still emits.
TEST(Light, ZeroAreaTrianglesAreNotLights) {
    Scene s;
    s.materials.push_back(SceneMaterial{});
    SceneMesh m;
    m.positions = {{0, 0, 1}, {1, 0, 1}, {2, 0, 1}, {0, 1, 1}};  // 0-1-2 collinear
    m.indices = {0, 1, 2, 0, 1, 3};
    m.emission = glm::vec3(1.0f);
    s.meshes.push_back(m);
    SceneArrays a = flattenScene(s);
    ASSERT_EQ(a.lights.size(), 1u);
    EXPECT_FLOAT_EQ(a.lights[0].area, 0.5f);
    EXPECT_FLOAT_EQ(a.lights[0].select_pdf, 1.0f);
    int emitting = 0;
    for (int32_t l : a.triangleLight) emitting += l >= 0;
    EXPECT_EQ(emitting, 1);
}

// select_pdf proportional to power (pbrt-v4's power light sampler), and the device's selection
// follows it (chi-square).
TEST(Light, SelectionFollowsPower) {
    Scene s;
    s.materials.push_back(SceneMaterial{});
    SceneMesh quad;  // area 4, one-sided, L = 0.5: power 0.5 * 4 * pi
    quad.positions = {{-1, -1, 2}, {1, -1, 2}, {1, 1, 2}, {-1, 1, 2}};
    quad.indices = {0, 1, 2, 0, 2, 3};
    quad.emission = glm::vec3(0.5f);
    s.meshes.push_back(quad);
    for (float I : {1.0f, 3.0f, 0.25f}) {
        SceneLight l;
        l.type = SceneLight::Type::Point;
        l.emission = glm::vec3(I);
        s.lights.push_back(l);
    }
    SceneArrays a = flattenScene(s);
    ASSERT_EQ(a.lights.size(), 5u);
    double total = 4 * M_PI * (1.0 + 3.0 + 0.25) + 2 * (0.5 * 2.0 * M_PI);
    EXPECT_NEAR(a.lights[0].select_pdf, 4 * M_PI * 1.0 / total, 1e-6);
    EXPECT_NEAR(a.lights[1].select_pdf, 4 * M_PI * 3.0 / total, 1e-6);
    EXPECT_NEAR(a.lights[3].select_pdf, 0.5 * 2.0 * M_PI / total, 1e-6);

    ocl::Context& ctx = test::deviceContext();
    const uint32_t N = 1000000;
    ocl::Buffer cdf = ocl::Buffer::fromVector(ctx, a.lightCdf), out(ctx, N * sizeof(uint32_t));
    uint32_t count = (uint32_t)a.lights.size();
    ctx.kernel("kernels/test_lights.cl", "test_light_select").arg(0, cdf).arg(1, count).arg(2, 4u).arg(3, out).arg(4, N).run(N);
    std::vector<uint32_t> picks = out.readVector<uint32_t>(N);
    std::vector<double> obs(count, 0.0), expct(count);
    for (uint32_t p : picks) {
        ASSERT_LT(p, count);
        obs[p] += 1.0;
    }
    for (uint32_t i = 0; i < count; ++i) expct[i] = a.lights[i].select_pdf * N;
    test::Chi2Result r = test::chi2Test(obs, expct);
    EXPECT_GT(r.pValue, kAlpha) << "chi2 " << r.statistic;
    // Negative control: the harness must have the power to see a pdf 2% off (a shift of 0.004 of
    // the probability between two lights: 4200 picks, about 9 standard deviations at N = 10^6).
    std::vector<double> wrong = expct;
    wrong[0] *= 1.02;
    wrong[1] -= expct[0] * 0.02;
    EXPECT_LT(test::chi2Test(obs, wrong).pValue, 1e-6) << "the chi-square test accepted a wrong pdf";
}

}  // namespace kettle
