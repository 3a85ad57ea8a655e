// The glint material in renders: its highlights sit where the normal map points, in the same
// place as pbrt-v4's normal-mapped conductor (a flipped tangent axis in either path would mirror
// them), every kind of light reaches it, and nothing goes NaN.
#include "test_scenes.h"

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

namespace kettle {
namespace {
using namespace test;

// A normal map from (x, y) in [0, 1)^2 (y up, as v) to the normal's (x, y).
SceneNormalMap fieldNormalMap(int size, const std::function<glm::vec2(glm::vec2)>& nxy) {
    SceneNormalMap m;
    m.width = m.height = size;
    m.filename = "<field>";
    for (int row = 0; row < size; ++row)
        for (int x = 0; x < size; ++x) {
            glm::vec2 n = nxy({(x + 0.5f) / size, (size - 1 - row + 0.5f) / size});
            m.normals.insert(m.normals.end(), {n.x, n.y, std::sqrt(1.0f - glm::dot(n, n))});
        }
    return m;
}

// Camera 4 above (below: 4 under) the plate looking at it (image up = world +y), a point light
// beside the camera. The plate's uv runs with world x, y; seen from below it shows its back.
// The map repeats uvScale times across the plate.
Scene plateScene(const SceneNormalMap& map, bool glint, bool below = false, int res = 64, float uvScale = 1.0f) {
    float z = below ? -4.0f : 4.0f;
    Scene s = baseScene(res, {0, 0, z}, {0, 0, 0}, {0, 1, 0}, 40.0f);
    s.normalMaps.push_back(map);
    SceneMaterial m;
    m.type = glint ? SceneMaterial::Type::Glint : SceneMaterial::Type::Conductor;
    m.eta = glm::vec3(1.0f);
    m.k = glm::vec3(1e3f);
    m.normalMap = 0;
    m.sigmaR = 0.02f;
    m.alphaX = m.alphaY = glint ? 0.0f : 0.028f;  // GGX of about the same spread (sqrt(2) sigma_r)
    addQuad(s, 2.0f, addMaterial(s, m), uvScale);
    addLight(s, SceneLight::Type::Point, glm::vec3(20.0f), {0, 0, z * 1.0025f});
    s.integrator.maxDepth = 1;
    return s;
}

SceneNormalMap constantNormalMap(glm::vec2 nxy) {
    static glm::vec2 n;
    n = nxy;
    return fieldNormalMap(16, [](glm::vec2) { return n; });
}

// Intensity-weighted centroid of the image (pixels) and total.
glm::vec3 centroid(const Image& img) {
    double sx = 0, sy = 0, sw = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            double w = img.rgb[3 * (size_t(y) * img.width + x)];
            sx += w * (x + 0.5);
            sy += w * (y + 0.5);
            sw += w;
        }
    return sw > 0 ? glm::vec3(sx / sw, sy / sw, sw) : glm::vec3(NAN, NAN, 0);
}

// Where the mirror highlight of a tilted map normal (nx, ny, nz) lands, for the co-located camera
// and light. Above: the plane point p = cam - 4 n / nz; camera x = up x dir = -world x, so
// screen (x, y) = (n.x, -n.y) / nz. Below, the facing normal is -n: p = cam + 4 n / nz and
// camera x = +world x: screen (n.x, n.y) / nz.
glm::vec2 predictedPixel(glm::vec2 nxy, bool below) {
    float nz = std::sqrt(1.0f - glm::dot(nxy, nxy));
    float t = std::tan(glm::radians(20.0f));
    float sx = nxy.x / nz, sy = (below ? nxy.y : -nxy.y) / nz;
    return {(sx / t + 1.0f) * 32.0f, (1.0f - sy / t) * 32.0f};
}

}  // namespace

TEST(GlintRender, HighlightsSitWhereTheNormalMapPointsLikeTheNormalMappedConductor) {
    for (bool below : {false, true})
        for (glm::vec2 n : {glm::vec2(0.1f, 0.0f), glm::vec2(0.0f, 0.1f), glm::vec2(-0.08f, 0.06f)}) {
            SCOPED_TRACE(std::string(below ? "from below, " : "from above, ") + "n = (" + std::to_string(n.x) + ", " +
                         std::to_string(n.y) + ")");
            glm::vec2 want = predictedPixel(n, below);
            glm::vec3 g = centroid(render(plateScene(constantNormalMap(n), true, below), 16));
            glm::vec3 c = centroid(render(plateScene(constantNormalMap(n), false, below), 16));
            EXPECT_NEAR(g.x, want.x, 1.0f);
            EXPECT_NEAR(g.y, want.y, 1.0f);
            EXPECT_NEAR(c.x, want.x, 1.0f);
            EXPECT_NEAR(c.y, want.y, 1.0f);
        }
}

// Each quadrant of the map tilts its normals by 0.07 per axis so that its highlight lies inside
// that quadrant (4 highlights): toward the plate's centre for the view from above, away from it
// for the view from below (where the facing normal is -n). A map mirrored in u or v, or a back
// face seen through a mirrored frame, moves every highlight into a quadrant whose normals cannot
// make it, and the image goes dark. Both the glint and the normal-mapped conductor.
TEST(GlintRender, QuadrantMapKeepsItsHighlightsInPlace) {
    SceneNormalMap inward = fieldNormalMap(64, [](glm::vec2 uv) {
        return glm::vec2(uv.x > 0.5f ? -0.07f : 0.07f, uv.y > 0.5f ? -0.07f : 0.07f);
    });
    SceneNormalMap outward = fieldNormalMap(64, [](glm::vec2 uv) {
        return glm::vec2(uv.x > 0.5f ? 0.07f : -0.07f, uv.y > 0.5f ? 0.07f : -0.07f);
    });
    double constantTotal = centroid(render(plateScene(constantNormalMap({0.07f, 0.07f}), true), 16)).z;
    for (bool below : {false, true})
        for (bool glint : {true, false}) {
            SCOPED_TRACE(std::string(below ? "from below, " : "from above, ") + (glint ? "glint" : "conductor"));
            glm::vec3 c = centroid(render(plateScene(below ? outward : inward, glint, below), 16));
            EXPECT_GT(c.z, 2.0 * constantTotal);  // four highlights, not none (one for the constant map)
            EXPECT_NEAR(c.x, 32.0f, 1.0f);
            EXPECT_NEAR(c.y, 32.0f, 1.0f);
        }
}

// Point, distant, area and environment light all light the glint (the seed's metal ignored point
// lights), and a glint scene renders without NaN/Inf samples (render() checks).
TEST(GlintRender, EveryLightReachesTheGlint) {
    auto lit = [](auto addLights) {
        Scene s = plateScene(constantNormalMap({0.05f, 0.02f}), true);
        s.lights.clear();
        addLights(s);
        Image img = render(s, 4);
        double sum = 0;
        for (float v : img.rgb) sum += v;
        return sum;
    };
    EXPECT_GT(lit([](Scene& s) { addLight(s, SceneLight::Type::Point, glm::vec3(20.0f), {0.3f, 0.2f, 4.0f}); }), 0.0);
    EXPECT_GT(lit([](Scene& s) { addLight(s, SceneLight::Type::Distant, glm::vec3(5.0f), {0.1f, 0.0f, 1.0f}); }), 0.0);
    EXPECT_GT(lit([](Scene& s) { addLight(s, SceneLight::Type::Infinite, glm::vec3(1.0f)); }), 0.0);
    EXPECT_GT(lit([](Scene& s) {
        SceneMesh m;  // an emitting square above the plate, facing down
        m.positions = {{-1, -1, 5}, {-1, 1, 5}, {1, 1, 5}, {1, -1, 5}};
        m.indices = {0, 1, 2, 0, 2, 3};
        m.emission = glm::vec3(3.0f);
        m.material = 0;
        s.meshes.push_back(m);
    }), 0.0);
}


namespace {
// Waves of about 11 texels (waves = 1) or 60 texels (waves = 0.2) on a 256^2 map.
SceneNormalMap bumpyNormalMap(float waves = 1.0f) {
    const float k = waves;
    return fieldNormalMap(256, [k](glm::vec2 uv) {
        return glm::vec2(0.15f * std::sin(2.0f * 3.14159265f * 23.0f * k * uv.x + 3.0f * uv.y),
                         0.15f * std::cos(2.0f * 3.14159265f * 19.0f * k * uv.y - 2.0f * uv.x));
    });
}

Image renderGlints(const Scene& s, uint32_t mode, int footprintSpp, int spp) {
    RenderOptions o;
    o.spp = spp;
    o.seed = 3;
    o.glintFootprintMode = mode;
    o.glintFootprintSpp = footprintSpp;
    return renderWith(s, o);
}

double relativeSquaredDistance(const Image& a, const Image& b) {
    double d = 0, n = 0;
    for (size_t i = 0; i < a.rgb.size(); ++i) {
        d += std::pow(double(a.rgb[i]) - b.rgb[i], 2.0);
        n += std::pow(double(b.rgb[i]), 2.0);
    }
    return d / n;
}

double relativeNoise(const Image& img) {
    double var = 0, sq = 0;
    for (size_t i = 0; i < img.rgb.size(); ++i) {
        var += img.varianceRgb[i];
        sq += double(img.rgb[i]) * img.rgb[i];
    }
    EXPECT_GT(sq, 0.0);
    return var / sq;
}

// --glint-footprint pixel: a camera ray's hit queries the whole pixel filter's footprint centred
// on the pixel, so the samples of a pixel all see the same glints and differ only in where they
// hit (the light's and the camera's directions, a fraction of a pixel apart, which the query
// carries as a turn of the half vector: glint_curvature_uv). Its noise must be a small fraction
// of that of whole-pixel footprints centred on each jittered sample (full with footprint spp 1),
// which see the glints move in and out of their footprints: at most `noise` of theirs. A centre
// off by the sample's own offset (sign flipped) puts the pixel mode's noise above the full mode's.
// And the pixel's footprint is the filter's: its image lies nearer the filter's average of tiny
// jittered footprints (1/64 of the pixel each) than pixel footprints of a filter with twice or
// half the variance do, by the factor `margin` (the footprint is a Gaussian of the filter's
// variance: exact for no filter, close for pbrt's Gaussian, a shape error for a box). It is no
// noise: the footprints are pixel-sized, the reference's noise is common to all three.
void expectPixelFootprintsAreThePixelFilters(const Scene& s, double noise, double margin) {
    double pixel = relativeNoise(renderGlints(s, GLINT_FOOTPRINT_PIXEL, 4, 32));
    double full = relativeNoise(renderGlints(s, GLINT_FOOTPRINT_FULL, 1, 32));
    std::printf("relative variance of the pixel estimates: pixel footprints %.3g, per-sample footprints %.3g\n",
                pixel, full);
    EXPECT_LT(pixel, noise * full);
    Image box = renderGlints(s, GLINT_FOOTPRINT_FULL, 64, 512);
    auto distanceWithVarianceScaled = [&](float k) {
        Scene scaled = s;
        scaled.filter.xRadius *= std::sqrt(k);
        scaled.filter.yRadius *= std::sqrt(k);
        scaled.filter.sigma *= std::sqrt(k);
        return relativeSquaredDistance(renderGlints(scaled, GLINT_FOOTPRINT_PIXEL, 4, 8), box);
    };
    double near = distanceWithVarianceScaled(1.0f), wide = distanceWithVarianceScaled(2.0f),
           narrow = distanceWithVarianceScaled(0.5f);
    std::printf("relative squared distance to the filter's average: pixel footprints %.3g; of twice the "
                "variance %.3g, of half %.3g\n",
                near, wide, narrow);
    EXPECT_LT(near, margin * std::min(wide, narrow));
}
}  // namespace

// The plate: the filters have unequal variances across and up, a box of radii 0.5 and 1, and
// pbrt-v4's Gaussian (sigma 0.5) cut at radii 1.5 and 0.75 (variance from the tabulated filter).
// The pixel renders ask for footprint spp 4, which must not reach the camera ray's hit. At this
// pixel (3 x 6 texels, the map's waves 11 texels long) the box's shape error is 0.68 of the wider
// filter's distance (the Gaussian's: 0.11), hence the box's margin 0.9 and the Gaussian's 0.5.
// x and y variances swapped move the images 6.6x (box: 1.08 of the wider's) and 9x (Gaussian:
// 0.55 of it) further away. Noise: 1e-6 (box) and 0.0023 (Gaussian) of the per-sample
// footprints'; without the half vector's turn across the pixel (glint_curvature_uv) it was 0.027
// and 0.024 (each sample saw the pixel's glints from its own half vector), hence 0.01.
TEST(GlintRender, PixelFootprintsGiveEverySampleOfAPixelTheSameGlints) {
    for (int variant = 0; variant < 3; ++variant) {
        SceneFilter::Type type = variant == 0 ? SceneFilter::Type::Box : SceneFilter::Type::Gaussian;
        bool isBox = type == SceneFilter::Type::Box, below = variant == 2;
        SCOPED_TRACE(isBox ? "box filter" : below ? "Gaussian filter, the plate's back" : "Gaussian filter");
        Scene s = plateScene(bumpyNormalMap(), true, below);
        s.filter.type = type;
        s.filter.xRadius = isBox ? 0.5f : 1.5f;
        s.filter.yRadius = isBox ? 1.0f : 0.75f;
        expectPixelFootprintsAreThePixelFilters(s, 0.01, isBox ? 0.9 : 0.5);
    }
}

// The same on a sphere, whose macro normal turns across a pixel by about sigma_r (0.033 rad at
// sigma_r 0.03; the half vector by a quarter of that): one query per pixel holds only if it
// carries both turns (glint_query_set_curvature); each sample seeing the pixel's P-NDF from its
// own normal instead is noise and a second blur. Measured (noise ratio, distance over the nearer
// wrong filter's): 0.0029 and 0.04 with both turns; the normal's alone 0.014 and 0.12; neither
// 0.18 and 0.47; both with the wrong sign 0.79 and 1.1. Hence 0.01 and 0.08.
TEST(GlintRender, PixelFootprintsOnACurvedSurfaceCarryItsTurn) {
    Scene s = baseScene(64, {0, -4, 0}, {0, 0, 0}, {0, 0, 1}, 30.0f);
    s.normalMaps.push_back(bumpyNormalMap());
    SceneMaterial m;
    m.type = SceneMaterial::Type::Glint;
    m.eta = glm::vec3(1.0f);
    m.k = glm::vec3(1e3f);
    m.normalMap = 0;
    m.sigmaR = 0.03f;
    addSphere(s, 1.0f, addMaterial(s, m));
    addLight(s, SceneLight::Type::Point, glm::vec3(20.0f), {0.3f, -4.0f, 0.2f});
    s.integrator.maxDepth = 1;
    s.filter.type = SceneFilter::Type::Gaussian;
    s.filter.xRadius = s.filter.yRadius = 1.5f;
    expectPixelFootprintsAreThePixelFilters(s, 0.01, 0.08);
}

// The pixel footprint's variance per axis is the pixel filter's, in pixels^2: r^2 / 3 for a box,
// and for pbrt-v4's Gaussian exp(-x^2 / 2 s^2) - exp(-r^2 / 2 s^2) on [-r, r] the closed form
// (I2 - c 2 r^3 / 3) / (I0 - 2 r c), c = exp(-r^2 / 2 s^2), I0 = s sqrt(2 pi) erf(r / (s sqrt 2)),
// I2 = s^2 I0 - 2 s^2 r c: 0.918 s^2 cut at 3 s, 0.390 s^2 at 1.5 s (not s^2, not r^2 / 3).
TEST(GlintRender, PixelFootprintVarianceIsThePixelFilters) {
    auto variances = [](SceneFilter f) {
        Scene s = plateScene(constantNormalMap({0.0f, 0.0f}), true);
        s.filter = f;
        dev::RenderParams p = makeRenderParams(s, flattenScene(s));
        return glm::dvec2(p.glint_pixel_var_x, p.glint_pixel_var_y);
    };
    auto gaussian = [](double r, double sg) {
        double c = std::exp(-r * r / (2 * sg * sg)), i0 = sg * std::sqrt(2 * M_PI) * std::erf(r / (sg * std::sqrt(2.0)));
        double i2 = sg * sg * i0 - 2 * sg * sg * r * c;
        return (i2 - c * 2 * r * r * r / 3) / (i0 - 2 * r * c);
    };
    SceneFilter box;
    box.type = SceneFilter::Type::Box;
    box.xRadius = 0.5f;
    box.yRadius = 1.25f;
    glm::dvec2 v = variances(box);
    EXPECT_NEAR(v.x, 0.25 / 3, 1e-6);
    EXPECT_NEAR(v.y, 1.5625 / 3, 1e-6);
    SceneFilter g;
    g.type = SceneFilter::Type::Gaussian;
    g.sigma = 0.5f;
    g.xRadius = 1.5f;
    g.yRadius = 0.75f;
    v = variances(g);
    EXPECT_NEAR(v.x / gaussian(1.5, 0.5), 1.0, 1e-4);
    EXPECT_NEAR(v.y / gaussian(0.75, 0.5), 1.0, 1e-4);
    EXPECT_NEAR(gaussian(1.5, 0.5) / 0.25, 0.918, 1e-3);  // the closed form itself, against the values above
    EXPECT_NEAR(gaussian(0.75, 0.5) / 0.25, 0.390, 1e-3);
}

// Pixel footprints are for point and distant lights only: under an environment map alone (light
// samples MIS-weighted against the glint's own sampling, both with FULL's footprint) a pixel-mode
// render is FULL's, bit for bit; with a point light added it is not.
TEST(GlintRender, PixelFootprintsLeaveEnvironmentLightToTheSampleFootprints) {
    Scene s = plateScene(bumpyNormalMap(), true, false, 32);
    s.lights.clear();
    addLight(s, SceneLight::Type::Infinite, glm::vec3(1.0f));
    auto same = [&](const Scene& scene) {
        Image a = renderGlints(scene, GLINT_FOOTPRINT_PIXEL, 4, 4), b = renderGlints(scene, GLINT_FOOTPRINT_FULL, 4, 4);
        return a.rgb == b.rgb;
    };
    EXPECT_TRUE(same(s));
    addLight(s, SceneLight::Type::Point, glm::vec3(20.0f), {0, 0, 4.01f});
    EXPECT_FALSE(same(s));
}

// A pixel of about 47 texels under a box of radius 1: the filter's deviation (27 texels) is past
// the 16-texel cap, so each query covers f = 0.35 of the pixel's covariance, and the samples keep
// sqrt(1 - f) of their offsets from the pixel centre to spread over the rest. Centring them all
// on the pixel would integrate the glints over f of the pixel's covariance only, which is what
// the pixel footprints of a box of radius sqrt(f) (just under the cap) do: the image must be much
// nearer the box pixel's average of tiny jittered footprints than theirs. (Measured: 0.061 vs
// 0.34; an independent 64-spp render of the reference's kind is 0.027 from it, mostly its own
// noise; the kernel without the sqrt(1 - f) rule gives 0.29.) The map's waves are about a pixel
// long. The exact centres and covariances: Glint.PixelFootprintQueryIsCentredOnThePixel...
TEST(GlintRender, PixelFootprintsPastTheCapStillCoverThePixel) {
    Scene s = plateScene(bumpyNormalMap(0.2f), true, false, 16, 4.0f);
    s.filter.type = SceneFilter::Type::Box;
    s.filter.xRadius = s.filter.yRadius = 1.0f;
    Image box = renderGlints(s, GLINT_FOOTPRINT_FULL, 64, 256);
    Scene centredOnly = s;
    centredOnly.filter.xRadius = centredOnly.filter.yRadius = 0.59f;
    double near = relativeSquaredDistance(renderGlints(s, GLINT_FOOTPRINT_PIXEL, 1, 64), box);
    double centred = relativeSquaredDistance(renderGlints(centredOnly, GLINT_FOOTPRINT_PIXEL, 1, 64), box);
    double noise = relativeSquaredDistance(renderGlints(s, GLINT_FOOTPRINT_FULL, 16, 64), box);
    std::printf("relative squared distance to the box average: pixel footprints %.3g, centred on the pixel "
                "only %.3g, jittered 1/16 pixel %.3g\n",
                near, centred, noise);
    EXPECT_LT(near, 0.5 * centred);
}

}  // namespace kettle
