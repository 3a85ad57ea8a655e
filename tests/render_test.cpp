// Renders with exact answers: furnace tests, pbrt's interior-sphere check, analytic direct
// lighting, Fresnel at normal incidence, and seed determinism. Scenes are built in code so each
// test states its whole setup; statistics are per-pixel standard errors from the film's second
// moments.
#include "device_fixture.h"
#include "render/renderer.h"
#include "scene/shapes.h"
#include "test_scenes.h"

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include <cmath>

namespace kettle {
namespace {
using namespace test;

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

// Every pixel equals `value` within noise: per-pixel z < 5, image-mean z < 4, and pixels without
// variance exact to `exactTol` (the furnace tests' criterion; see the first of them).
void expectEveryPixel(const Image& img, float value, double exactTol) {
    ZStats z = zScores(img, glm::vec3(value));
    EXPECT_LT(z.worstZ, 5.0);
    EXPECT_LT(z.imageZ, 4.0);
    EXPECT_LT(z.worstExact, exactTol);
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
    expectEveryPixel(render(s, 64), 1.0f, 1e-5);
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

// Furnace through glass: a smooth and a rough (alpha 0.3) dielectric sphere of IOR 1.5 under a
// constant environment of radiance 1: no absorption, so every pixel is 1 (the radiance scaling
// by 1/eta^2 on entering is undone on leaving; a lost factor shows at once). The rough sphere
// loses energy to single scattering at every crossing and internal reflection (about 3% per
// event from outside at alpha 0.3, more from inside: Bsdf.WhiteFurnaceEnergy), so it is only
// bounded: never above 1, and measured at 0.85 for the image mean (half the pixels are sky). An interface sphere in front of a diffuse floor lit by
// a point light must not change the floor at all (shadow rays pass through it).
TEST(Render, GlassAndInterfaceSpheresConserveRadiance) {
    Scene s = baseScene(24, {0, -4, 0}, {0, 0, 0}, {0, 0, 1}, 35.0f);
    SceneMaterial glass;
    glass.type = SceneMaterial::Type::Dielectric;
    glass.dielectricEta = 1.5f;
    addSphere(s, 1.0f, addMaterial(s, glass));
    addLight(s, SceneLight::Type::Infinite, glm::vec3(1.0f));
    s.integrator.maxDepth = 100;
    expectEveryPixel(render(s, 32), 1.0f, 1e-4);

    s.materials.back().alphaX = s.materials.back().alphaY = 0.3f;
    Image rough = render(s, 32);
    double mean = 0.0;
    for (float v : rough.rgb) mean += v / rough.rgb.size();
    EXPECT_LT(mean, 1.0 + 1e-3);
    EXPECT_GT(mean, 0.75);

    Scene f = baseScene(16, {0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 20.0f);
    addQuad(f, 10.0f, 0);
    addLight(f, SceneLight::Type::Point, glm::vec3(10.0f), {0.3f, 0.2f, 3.0f});
    f.integrator.maxDepth = 1;
    Image bare = render(f, 4);
    SceneMaterial iface;
    iface.type = SceneMaterial::Type::Interface;
    SceneMesh bubble = makeSphereMesh(0.5f);
    for (glm::vec3& p : bubble.positions) p += glm::vec3(0.1f, 0.1f, 1.5f);
    bubble.material = addMaterial(f, iface);
    f.meshes.push_back(bubble);
    Image withBubble = render(f, 4);
    for (size_t i = 0; i < bare.rgb.size(); ++i) ASSERT_NEAR(withBubble.rgb[i], bare.rgb[i], 1e-4f * bare.rgb[i]) << i;
}

// A diffuse imagemap (2x2 texels) seen from above under a distant light of irradiance pi gives
// radiance = albedo. Point-sampled pixel centres land on texel centres, where the bilinear
// lookup returns the texel itself; pbrt-v4's convention puts image row 0 at v = 1 (lookup at
// (u, 1 - v)), and image right is world -x for this LookAt.
TEST(Render, DiffuseImageTextureFollowsPbrtOrientation) {
    Scene s = baseScene(2, {0, 0, 2}, {0, 0, 0}, {0, 1, 0}, 2.0f * glm::degrees(std::atan(0.5f)));
    s.filter.type = SceneFilter::Type::Box;
    s.filter.xRadius = s.filter.yRadius = 1e-4f;
    SceneTexture tex;
    tex.name = "checker";
    tex.width = tex.height = 2;
    tex.rgb = {0.1f, 0.2f, 0.3f,   0.4f, 0.5f, 0.6f,    // row 0 (top: v near 1): u < 0.5, u > 0.5
               0.7f, 0.8f, 0.9f,   0.15f, 0.25f, 0.35f};  // row 1 (bottom: v near 0)
    s.textures.push_back(tex);
    SceneMaterial m;
    m.reflectanceTexture = 0;
    SceneMesh quad;
    quad.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    quad.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    quad.indices = {0, 1, 2, 0, 2, 3};
    quad.material = addMaterial(s, m);
    s.meshes.push_back(quad);
    addLight(s, SceneLight::Type::Distant, glm::vec3((float)M_PI), {0, 0, 1});
    s.integrator.maxDepth = 1;
    Image img = render(s, 4);
    // Pixel (0, 0) (top left) looks at world (+0.5, +0.5): u = 0.75, v = 0.75 -> texel row 0, col 1.
    auto texel = [&](int row, int col) { return glm::vec3(tex.rgb[3 * (2 * row + col)], tex.rgb[3 * (2 * row + col) + 1], tex.rgb[3 * (2 * row + col) + 2]); };
    glm::vec3 expected[2][2] = {{texel(0, 1), texel(0, 0)}, {texel(1, 1), texel(1, 0)}};
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 2; ++x)
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(img.pixel(x, y)[c], expected[y][x][c], 1e-4f) << x << "," << y;
}

// Image-wide mean difference of two renders in standard errors.
double meanDifferenceZ(const Image& a, const Image& b) {
    double d = 0.0, v = 0.0;
    for (size_t i = 0; i < a.rgb.size(); ++i) {
        d += a.rgb[i] - b.rgb[i];
        v += a.varianceRgb[i] + b.varianceRgb[i];
    }
    return v > 0.0 ? std::abs(d) / std::sqrt(v) : (d == 0.0 ? 0.0 : INFINITY);
}

// Furnace with an area light: a diffuse sphere of albedo 1 inside a two-sided emitting sphere
// (L = 1, black material): every pixel sees radiance 1, by NEE alone, BSDF sampling alone, and
// MIS (per-pixel threshold 5 standard errors, image mean 4, as in the furnace test above). Twice:
// with the light far (3.2 away) and close (0.25 away: shadow rays aimed along the direction from
// the un-offset point used to hit the light itself there; found in review, MIS image mean was 61
// standard errors low).
TEST(Render, AreaLightEnclosureIsOneWithEveryTechnique) {
    for (float shellRadius : {4.0f, 1.05f}) {
        Scene s = baseScene(24, {0, -shellRadius * 0.9f, 0}, {0, 0, 0}, {0, 0, 1}, 60.0f);
        SceneMaterial white, black;
        white.reflectance = glm::vec3(1.0f);
        black.reflectance = glm::vec3(0.0f);
        addSphere(s, 0.8f, addMaterial(s, white));
        SceneMesh shell = makeSphereMesh(shellRadius);
        shell.material = addMaterial(s, black);
        shell.emission = glm::vec3(1.0f);
        shell.twoSided = true;
        s.meshes.push_back(shell);
        s.integrator.maxDepth = 50;
        for (uint32_t mode : {MIS_BOTH, MIS_LIGHT_ONLY, MIS_BSDF_ONLY}) {
            SCOPED_TRACE("shell " + std::to_string(shellRadius) + ", mis mode " + std::to_string(mode));
            if (mode == MIS_LIGHT_ONLY && shellRadius < 2.0f) {
                // Close to the shell only 12% of uniformly placed light samples are above a
                // point's horizon, so at 32 spp about 2% of pixels draw no visible sample at all
                // (0.88^32) and per-pixel statistics mean nothing: judge the image mean.
                ZStats z = zScores(render(s, 64, 3, mode), glm::vec3(1.0f));
                EXPECT_LT(z.imageZ, 4.0);
                continue;
            }
            expectEveryPixel(render(s, 32, 3, mode), 1.0f, 1e-4);
        }
    }
}

// An environment map that is dark but for one bright texel lights a diffuse floor and a rough
// conductor sphere: MIS, light sampling alone and BSDF sampling alone must agree (image mean
// within 4 standard errors): each technique is unbiased on its own, so a disagreement is a pdf
// or weight error in one of them. Over five seed sets the three z values ranged 0.05-3.3 (the
// per-pixel variance estimates are heavy-tailed here); a 10% error in the environment pdf gave
// 3.8, 6.9 and 8.0.
TEST(Render, OneBrightTexelMisAgreesWithEachTechnique) {
    Scene s = baseScene(24, {0, -4, 1.5f}, {0, 0, 0.5f});
    SceneMaterial rough;
    rough.type = SceneMaterial::Type::Conductor;
    rough.eta = {0.2f, 0.92f, 1.1f};
    rough.k = {3.9f, 2.45f, 2.14f};
    rough.alphaX = rough.alphaY = 0.3f;
    SceneMesh ball = makeSphereMesh(0.6f);
    for (glm::vec3& p : ball.positions) p += glm::vec3(0, 0, 0.6f);
    ball.material = addMaterial(s, rough);
    s.meshes.push_back(ball);
    addQuad(s, 5.0f, 0);
    SceneLight env;
    env.type = SceneLight::Type::Infinite;
    env.filename = "one-texel";
    env.width = env.height = 8;  // coarse, so BSDF sampling finds the bright texel often enough
    env.emission = glm::vec3(1.0f);
    env.rgb.assign(8 * 8 * 3, 0.02f);
    for (int c = 0; c < 3; ++c) env.rgb[3 * (2 * 8 + 5) + c] = 40.0f;
    s.lights.push_back(env);
    s.integrator.maxDepth = 3;
    Image mis = render(s, 64, 11, MIS_BOTH), light = render(s, 64, 12, MIS_LIGHT_ONLY), bsdf = render(s, 256, 7, MIS_BSDF_ONLY);
    RecordProperty("zMisLight", std::to_string(meanDifferenceZ(mis, light)));
    RecordProperty("zMisBsdf", std::to_string(meanDifferenceZ(mis, bsdf)));
    EXPECT_LT(meanDifferenceZ(mis, light), 4.0);
    EXPECT_LT(meanDifferenceZ(mis, bsdf), 4.0);
    EXPECT_LT(meanDifferenceZ(light, bsdf), 4.0);
    double meanMis = 0.0;
    for (float v : mis.rgb) meanMis += v;
    EXPECT_GT(meanMis / mis.rgb.size(), 0.05) << "the bright texel should light the scene";
}

// Past the first bounce the footprint follows the ray cone: width w = width0 + spread * t across
// the ray, w / cos(theta) along its projection on the surface (uv = (x + 10, y + 10) / 20 here).
TEST(Render, SecondaryFootprintFollowsRayCone) {
    ocl::Context& ctx = test::deviceContext();
    SceneMesh quad;
    quad.positions = {{-10, -10, 0}, {10, -10, 0}, {10, 10, 0}, {-10, 10, 0}};
    quad.uvs = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    quad.indices = {0, 1, 2, 0, 2, 3};
    Scene s = baseScene(4, {0, 0, 5}, {0, 0, 0}, {0, 1, 0});
    s.meshes.push_back(quad);
    SceneArrays a = flattenScene(s);
    ocl::Buffer nodes = ocl::Buffer::fromVector(ctx, a.nodes), tris = ocl::Buffer::fromVector(ctx, a.triangles),
                infos = ocl::Buffer::fromVector(ctx, a.infos), verts = ocl::Buffer::fromVector(ctx, a.vertices),
                out(ctx, 4 * sizeof(dev::float4));
    for (float thetaDeg : {0.0f, 60.0f}) {
        float th = glm::radians(thetaDeg);
        dev::float4 o{2.0f * std::sin(th), 0.0f, 2.0f * std::cos(th), 0.0f}, d{-std::sin(th), 0.0f, -std::cos(th), 0.0f};
        float width = 0.01f, spread = 0.001f;
        ctx.kernel("kernels/probe_primary_hits.cl", "probe_cone_hit").arg(0, nodes).arg(1, tris).arg(2, infos).arg(3, verts)
            .arg(4, o).arg(5, d).arg(6, width).arg(7, spread).arg(8, out).run(1, 1);
        std::vector<dev::float4> r = out.readVector<dev::float4>(4);
        ASSERT_EQ(r[0].w, 1.0f);
        float w = width + spread * 2.0f;  // the plane is 2 away along the ray
        glm::vec3 dpdx(r[1].x, r[1].y, r[1].z), dpdy(r[2].x, r[2].y, r[2].z);
        EXPECT_NEAR(glm::length(dpdx), w / std::cos(th), 1e-5f) << thetaDeg;
        EXPECT_NEAR(glm::length(dpdy), w, 1e-5f) << thetaDeg;
        EXPECT_NEAR(std::abs(glm::dot(dpdx, dpdy)), 0.0f, 1e-8f);
        EXPECT_NEAR(std::hypot(r[3].x, r[3].y), w / std::cos(th) / 20.0f, 1e-6f);  // |duv/dx|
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
    // Cutting each pass into many small launches (as big films are, to bound a launch's time)
    // changes nothing either.
    Renderer r(test::deviceContext(), s);
    RenderOptions o;
    o.spp = 4;
    o.seed = 7;
    o.samplesPerLaunch = 2;
    o.maxPixelSamplesPerLaunch = 100;  // 50-pixel slices
    RenderStats stats;
    EXPECT_EQ(r.render(o, stats).rgb, a.rgb);
}

}  // namespace kettle
