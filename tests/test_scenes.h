// Scenes built in code for render tests: each test states its whole setup (camera, materials,
// shapes, lights) and renders it on the test device.
#pragma once

#include "device_fixture.h"
#include "render/renderer.h"
#include "scene/shapes.h"

#include <glm/glm.hpp>
#include <gtest/gtest.h>

namespace kettle::test {

inline Scene baseScene(int res, glm::vec3 eye, glm::vec3 look, glm::vec3 up = {0, 0, 1}, float fov = 30.0f) {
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

inline int addMaterial(Scene& s, SceneMaterial m) {
    s.materials.push_back(m);
    return (int)s.materials.size() - 1;
}

inline void addSphere(Scene& s, float radius, int material) {
    SceneMesh m = makeSphereMesh(radius);
    m.material = material;
    s.meshes.push_back(m);
}

// A square of half-size h in the plane z = 0, normal +z; with uv (0, 0) at (-h, -h) to
// (uvScale, uvScale) at (h, h) when uvScale > 0.
inline void addQuad(Scene& s, float h, int material, float uvScale = 0.0f) {
    SceneMesh m;
    m.positions = {{-h, -h, 0}, {h, -h, 0}, {h, h, 0}, {-h, h, 0}};
    m.indices = {0, 1, 2, 0, 2, 3};
    if (uvScale > 0.0f) m.uvs = {{0, 0}, {uvScale, 0}, {uvScale, uvScale}, {0, uvScale}};
    m.material = material;
    s.meshes.push_back(m);
}

inline void addLight(Scene& s, SceneLight::Type type, glm::vec3 emission, glm::vec3 posOrDir = {}) {
    SceneLight l;
    l.type = type;
    l.emission = emission;
    if (type == SceneLight::Type::Point) l.position = posOrDir;
    if (type == SceneLight::Type::Distant) l.direction = glm::normalize(posOrDir);
    s.lights.push_back(l);
}

// A render with the given options on the test device; every sample must be finite.
inline Image renderWith(const Scene& scene, const RenderOptions& o) {
    Renderer r(test::deviceContext(), scene);
    RenderStats stats;
    Image img = r.render(o, stats);
    EXPECT_EQ(stats.nonfinite, 0u);
    return img;
}

inline Image render(const Scene& scene, int spp, uint32_t seed = 1, uint32_t misMode = MIS_BOTH,
                    uint32_t mediaSampling = MEDIA_SAMPLING_MIS, int transmittance = -1) {
    RenderOptions o;
    o.spp = spp;
    o.seed = seed;
    o.misMode = misMode;
    o.mediaSampling = mediaSampling;
    o.transmittance = transmittance;
    return renderWith(scene, o);
}

}  // namespace kettle::test
