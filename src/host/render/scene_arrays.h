// The parsed scene flattened into the device's arrays (shared/types.h layouts), triangles in BVH
// order. Pure host code, so tests can inspect exactly what a kernel will see.
#pragma once

#include "accel/bvh_builder.h"
#include "glints/glint_map.h"
#include "render/environment.h"
#include "scene/scene.h"
#include "shared/types.h"

#include <vector>

namespace kettle {

// A point or direction as the device's float4 (w as given: 0 for directions and padding).
inline dev::float4 f4(const glm::vec3& v, float w = 0.0f) { return {v.x, v.y, v.z, w}; }

struct SceneArrays {
    std::vector<dev::BvhNode> nodes;
    std::vector<dev::Triangle> triangles;    // BVH order
    std::vector<dev::TriangleInfo> infos;    // BVH order
    std::vector<uint32_t> order;             // order[i] = input triangle at BVH position i
    std::vector<dev::Vertex> vertices;       // all meshes, concatenated
    std::vector<dev::Material> materials;
    std::vector<dev::Light> lights;          // each with its power-proportional select_pdf
    std::vector<float> lightCdf;             // lights.size() + 1 entries, for selection
    std::vector<int32_t> triangleLight;      // BVH order: index into lights, or -1
    glm::vec3 envRadiance{0.0f};             // sum of constant infinite lights
    uint32_t envLightIndex = ~0u;            // one entry in `lights` stands for all of them
    EnvironmentArrays environment;           // the image of the infinite light, if any
    glm::mat3 envLightFromWorld{1.0f};
    std::vector<dev::TextureInfo> textures;
    std::vector<dev::float4> texels;         // all textures' texels (normal maps: unit normals)
    glints::GlintArrays glints;              // the glint materials' elements and pyramids
    std::vector<uint32_t> triangleMedium;    // BVH order: MEDIUM_PACK(inside, outside)
    std::vector<dev::Medium> media;          // empty unless the integrator renders media
    std::vector<float> mediumDensity;        // the grid media's samples, concatenated
    uint32_t cameraMedium = MEDIUM_NONE;
    float sceneRadius = 1.0f;                // bounding sphere of the geometry (light power)
    int bvhDepth = 0;
    double bvhSeconds = 0.0;
    size_t sceneTriangles = 0;               // before the placeholder added to empty scenes
};

SceneArrays flattenScene(const Scene& scene, const BvhBuildOptions& options = {});

// Triangles given directly (tests, benchmarks): positions three per triangle, no shading data.
SceneArrays flattenTriangles(const std::vector<glm::vec3>& positions, const BvhBuildOptions& options = {});

}  // namespace kettle
