// The glint material in renders: its highlights sit where the normal map points, in the same
// place as pbrt-v4's normal-mapped conductor (a flipped tangent axis in either path would mirror
// them), every kind of light reaches it, and nothing goes NaN.
#include "test_scenes.h"

#include <glm/glm.hpp>
#include <gtest/gtest.h>

#include <cmath>

namespace kettle {
namespace {
using namespace test;

SceneNormalMap constantNormalMap(glm::vec2 nxy, int size = 16) {
    SceneNormalMap m;
    m.width = m.height = size;
    m.filename = "<constant>";
    float nz = std::sqrt(1.0f - glm::dot(nxy, nxy));
    for (int i = 0; i < size * size; ++i) m.normals.insert(m.normals.end(), {nxy.x, nxy.y, nz});
    return m;
}

// Camera 4 above the plane looking down (image up = world +y), a point light beside the camera.
Scene plateScene(glm::vec2 nxy, bool glint) {
    Scene s = baseScene(64, {0, 0, 4}, {0, 0, 0}, {0, 1, 0}, 40.0f);
    s.normalMaps.push_back(constantNormalMap(nxy));
    SceneMaterial m;
    m.type = glint ? SceneMaterial::Type::Glint : SceneMaterial::Type::Conductor;
    m.eta = glm::vec3(1.0f);
    m.k = glm::vec3(1e3f);
    m.normalMap = 0;
    m.sigmaR = 0.02f;
    m.alphaX = m.alphaY = glint ? 0.0f : 0.028f;  // GGX of about the same spread (sqrt(2) sigma_r)
    addQuad(s, 2.0f, addMaterial(s, m), 1.0f);
    addLight(s, SceneLight::Type::Point, glm::vec3(20.0f), {0, 0, 4.01f});
    s.integrator.maxDepth = 1;
    return s;
}

// Intensity-weighted centroid of the image (pixels).
glm::vec2 centroid(const Image& img) {
    double sx = 0, sy = 0, sw = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            double w = img.rgb[3 * (size_t(y) * img.width + x)];
            sx += w * (x + 0.5);
            sy += w * (y + 0.5);
            sw += w;
        }
    return sw > 0 ? glm::vec2(sx / sw, sy / sw) : glm::vec2(NAN);
}

// Where the mirror highlight of a tilted normal (nx, ny, nz) lands: the plane point p whose
// direction to the (co-located) camera and light is the normal, p = cam - 4 n / nz, projected
// by the camera of plateScene.
glm::vec2 predictedPixel(glm::vec2 nxy) {
    float nz = std::sqrt(1.0f - glm::dot(nxy, nxy));
    glm::vec2 p = -4.0f * nxy / nz;  // world x, y on the plane
    // pbrt's LookAt down -z with up +y: camera x = up x dir = (0,1,0) x (0,0,-1) = (-1, 0, 0).
    float t = std::tan(glm::radians(20.0f));
    float sx = -p.x / 4.0f, sy = p.y / 4.0f;
    return {(sx / t + 1.0f) * 32.0f, (1.0f - sy / t) * 32.0f};
}

}  // namespace

TEST(GlintRender, HighlightsSitWhereTheNormalMapPointsLikeTheNormalMappedConductor) {
    for (glm::vec2 n : {glm::vec2(0.1f, 0.0f), glm::vec2(0.0f, 0.1f), glm::vec2(-0.08f, 0.06f)}) {
        SCOPED_TRACE("n = (" + std::to_string(n.x) + ", " + std::to_string(n.y) + ")");
        glm::vec2 want = predictedPixel(n);
        glm::vec2 g = centroid(render(plateScene(n, true), 16));
        glm::vec2 c = centroid(render(plateScene(n, false), 16));
        EXPECT_NEAR(g.x, want.x, 1.0f);
        EXPECT_NEAR(g.y, want.y, 1.0f);
        EXPECT_NEAR(c.x, want.x, 1.0f);
        EXPECT_NEAR(c.y, want.y, 1.0f);
    }
}

// Point, distant, area and environment light all light the glint (the seed's metal ignored point
// lights), and a glint scene renders without NaN/Inf samples (render() checks).
TEST(GlintRender, EveryLightReachesTheGlint) {
    auto lit = [](auto addLights) {
        Scene s = plateScene({0.05f, 0.02f}, true);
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

}  // namespace kettle
