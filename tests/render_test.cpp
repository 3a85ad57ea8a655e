// Renders with exact answers: furnace tests, pbrt's interior-sphere check, analytic direct
// lighting, Fresnel at normal incidence, and seed determinism. Scenes are built in code so each
// test states its whole setup; statistics are per-pixel standard errors from the film's second
// moments.
#include "device_fixture.h"
#include "render/renderer.h"
#include "scene/shapes.h"

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include <cmath>

namespace kettle {
namespace {

Scene baseScene(int res, glm::vec3 eye, glm::vec3 look, glm::vec3 up = {0, 0, 1}, float fov = 30.0f) {
    Scene s;
    s.film.xResolution = s.film.yResolution = res;
    s.camera.fovDegrees = fov;
    // pbrt's LookAt: camera x = up x dir, y = dir x x, z = dir (left-handed).
    glm::vec3 dir = glm::normalize(look - eye);
    glm::vec3 right = glm::normalize(glm::cross(glm::normalize(up), dir));
    glm::vec3 newUp = glm::cross(dir, right);
    glm::mat4 worldFromCamera(glm::vec4(right, 0), glm::vec4(newUp, 0), glm::vec4(dir, 0), glm::vec4(eye, 1));
    s.camera.cameraFromWorld = glm::inverse(worldFromCamera);
    s.materials.push_back(SceneMaterial{});  // pbrt's default diffuse 0.5
    return s;
}

int addMaterial(Scene& s, SceneMaterial m) {
    s.materials.push_back(m);
    return (int)s.materials.size() - 1;
}

void addSphere(Scene& s, float radius, int material) {
    SceneMesh m = makeSphereMesh(radius);
    m.material = material;
    s.meshes.push_back(m);
}

// A square of half-size h in the plane z = 0, normal +z.
void addQuad(Scene& s, float h, int material) {
    SceneMesh m;
    m.positions = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
    m.indices = {0, 1, 2, 0, 2, 3};
    m.material = material;
    s.meshes.push_back(m);
}

void addLight(Scene& s, SceneLight::Type type, glm::vec3 emission, glm::vec3 posOrDir = {}) {
    SceneLight l;
    l.type = type;
    l.emission = emission;
    if (type == SceneLight::Type::Point) l.position = posOrDir;
    if (type == SceneLight::Type::Distant) l.direction = glm::normalize(posOrDir);
    s.lights.push_back(l);
}

Image render(const Scene& scene, int spp, uint32_t seed = 1) {
    Renderer r(test::deviceContext(), scene);
    RenderOptions o;
    o.spp = spp;
    o.seed = seed;
    RenderStats stats;
    Image img = r.render(o, stats);
    EXPECT_EQ(stats.nonfinite, 0u);
    return img;
}

// Largest per-pixel z-score |mean - expected| / se over the image and channels, where pixels with
// zero variance must match to `exactTol`; also the z-score of the image mean.
struct ZStats {
    double worstZ = 0.0, imageZ = 0.0, worstExact = 0.0;
};

ZStats zScores(const Image& img, glm::vec3 expected, double exactTol = 1e-5) {
    ZStats z;
    double sum = 0.0, var = 0.0;
    size_t n = 0;
    for (size_t i = 0; i < img.rgb.size(); ++i) {
        double e = expected[i % 3], d = img.rgb[i] - e, v = img.varianceRgb[i];
        sum += d;
        var += v;
        ++n;
        if (v > 0.0) z.worstZ = std::max(z.worstZ, std::abs(d) / std::sqrt(v));
        else z.worstExact = std::max(z.worstExact, std::abs(d));
    }
    z.imageZ = var > 0.0 ? std::abs(sum) / std::sqrt(var) : 0.0;
    if (var == 0.0) z.worstExact = std::max(z.worstExact, std::abs(sum / n));
    return z;
}

}  // namespace

// A diffuse sphere of albedo 1 under a constant environment of radiance 1: every pixel is 1
// (convex, so each bounce ray leaves; NEE and BSDF sampling combine by MIS). 32x32 pixels x 3
// channels: a per-pixel threshold of 5 standard errors has a false-alarm rate of ~2e-3 for the
// whole image under normality; the image mean must be within 4.
TEST(Render, FurnaceDiffuseSphereIsOneEverywhere) {
    Scene s = baseScene(32, {0, -5, 0}, {0, 0, 0});
    SceneMaterial white;
    white.reflectance = glm::vec3(1.0f);
    addSphere(s, 1.0f, addMaterial(s, white));
    addLight(s, SceneLight::Type::Infinite, glm::vec3(1.0f));
    s.integrator.maxDepth = 50;
    Image img = render(s, 64);
    ZStats z = zScores(img, glm::vec3(1.0f));
    EXPECT_LT(z.worstZ, 5.0);
    EXPECT_LT(z.imageZ, 4.0);
    EXPECT_LT(z.worstExact, 1e-5);
}

// pbrt's check: inside a unit sphere of reflectance 0.5 with a point light of intensity pi at the
// centre, radiance is 0.5 direct + 0.25 + ... = 1. The tessellated sphere's facets lie up to
// 3.05e-4 inside the true sphere, raising irradiance by at most 2 * 3.05e-4: the allowance is that
// bias plus 4 standard errors of the image mean (Russian roulette makes the estimate noisy).
TEST(Render, PointLightInsideSphereGivesRadianceOne) {
    Scene s = baseScene(16, {0, 0, 0}, {0, 1, 0}, {0, 0, 1}, 90.0f);
    addSphere(s, 1.0f, 0);  // default material: diffuse 0.5
    addLight(s, SceneLight::Type::Point, glm::vec3((float)M_PI), {0, 0, 0});
    s.integrator.maxDepth = 200;
    Image img = render(s, 256);
    double sum = 0.0, var = 0.0;
    for (size_t i = 0; i < img.rgb.size(); ++i) {
        sum += img.rgb[i];
        var += img.varianceRgb[i];
    }
    double n = (double)img.rgb.size(), mean = sum / n, se = std::sqrt(var) / n;
    EXPECT_NEAR(mean, 1.0, 4.0 * se + 2.0 * kSphereMaxRelativeError) << "se " << se;
    ZStats z = zScores(img, glm::vec3(1.0f));
    EXPECT_LT(z.worstZ, 5.0 + 2.0 * kSphereMaxRelativeError / 1e-3);
}

// Direct lighting only (maxdepth 1): a diffuse plane of albedo 0.5 lit by a distant light of
// irradiance 2 at 60 degrees from the normal has radiance 0.5/pi * 2 * cos 60 everywhere, exactly.
TEST(Render, DistantLightOnDiffusePlaneIsAnalytic) {
    Scene s = baseScene(16, {0, 0, 3}, {0, 0, 0}, {0, 1, 0}, 20.0f);
    addQuad(s, 10.0f, 0);
    addLight(s, SceneLight::Type::Distant, glm::vec3(2.0f), {std::sin(glm::radians(60.0f)), 0, 0.5f});
    s.integrator.maxDepth = 1;
    Image img = render(s, 4);
    float expected = 0.5f / (float)M_PI * 2.0f * 0.5f;
    for (float v : img.rgb) ASSERT_NEAR(v, expected, 1e-5f);
}

// A smooth conductor seen at normal incidence under a constant environment reflects F(0 degrees)
// = ((n-1)^2 + k^2) / ((n+1)^2 + k^2) per channel, where the mirror ray leaves to the environment.
TEST(Render, SmoothConductorReflectsFresnelAtNormalIncidence) {
    Scene s = baseScene(8, {0, 0, 3}, {0, 0, 0}, {0, 1, 0}, 5.0f);
    SceneMaterial gold;
    gold.type = SceneMaterial::Type::Conductor;
    gold.eta = {0.143119f, 0.374957f, 1.44248f};
    gold.k = {3.98316f, 2.38572f, 1.60322f};
    addQuad(s, 10.0f, addMaterial(s, gold));
    addLight(s, SceneLight::Type::Infinite, glm::vec3(1.0f));
    Image img = render(s, 4);
    // Pixels are up to 2.5 degrees off normal incidence; F changes by < 1e-4 there.
    for (size_t i = 0; i < img.rgb.size(); ++i) {
        double n = gold.eta[i % 3], k = gold.k[i % 3];
        double f0 = ((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k);
        ASSERT_NEAR(img.rgb[i], f0, 2e-4) << "channel " << i % 3;
    }
}

// Ray differentials at primary hits (what the glint footprint is built from): a camera at height
// h looking straight down at a plane with uv = (x + 10, y + 10) / 20 sees a one-pixel step as
// dp/dx = (-h 2 tan(fov/2) / res, 0, 0) (pbrt's image right = up x dir = -x here) and
// dp/dy = (0, -h 2 tan(fov/2) / res, 0) (raster y runs down), in every pixel; duv = dp / 20.
TEST(Render, RayDifferentialsGiveThePixelFootprint) {
    const int res = 33;
    const float h = 2.0f, fov = 40.0f;
    Scene s = baseScene(res, {0, 0, h}, {0, 0, 0}, {0, 1, 0}, fov);
    SceneMesh quad;
    quad.positions = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
    quad.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    quad.indices = {0, 1, 2, 0, 2, 3};
    s.meshes.push_back(quad);
    Renderer r(test::deviceContext(), s);
    std::vector<dev::float4> hits = r.probePrimaryHits();
    const float step = h * 2.0f * std::tan(glm::radians(fov / 2)) / res;
    for (int p = 0; p < res * res; ++p) {
        const dev::float4* o = &hits[4 * p];
        ASSERT_EQ(o[0].w, 1.0f) << "pixel " << p << " missed the plane";
        EXPECT_NEAR(o[1].x, -step, 1e-5f);
        EXPECT_NEAR(o[1].y, 0.0f, 1e-5f);
        EXPECT_NEAR(o[2].x, 0.0f, 1e-5f);
        EXPECT_NEAR(o[2].y, -step, 1e-5f);
        EXPECT_NEAR(o[3].x, -step / 20, 1e-6f);  // du/dx
        EXPECT_NEAR(o[3].y, 0.0f, 1e-6f);        // dv/dx
        EXPECT_NEAR(o[3].z, 0.0f, 1e-6f);        // du/dy
        EXPECT_NEAR(o[3].w, -step / 20, 1e-6f);  // dv/dy
    }
}

// The same scene, seed and device give the same image bit for bit; another seed gives another.
TEST(Render, SeedReproducesImageExactly) {
    Scene s = baseScene(16, {0, -5, 1}, {0, 0, 0});
    addSphere(s, 1.0f, 0);
    addQuad(s, 5.0f, 0);
    addLight(s, SceneLight::Type::Point, glm::vec3(10.0f), {1, -2, 3});
    addLight(s, SceneLight::Type::Infinite, glm::vec3(0.3f));
    Image a = render(s, 4, 7), b = render(s, 4, 7), c = render(s, 4, 8);
    EXPECT_EQ(a.rgb, b.rgb);
    EXPECT_NE(a.rgb, c.rgb);
}

}  // namespace kettle
