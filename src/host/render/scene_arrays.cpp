#include "render/scene_arrays.h"

#include <chrono>

namespace kettle {
namespace {

dev::float4 f4(const glm::vec3& v, float w = 0.0f) { return {v.x, v.y, v.z, w}; }

// Reorders triangles by the BVH built over them.
void buildAccel(SceneArrays& out, const std::vector<glm::vec3>& positions,
                const std::vector<dev::TriangleInfo>& infos, const BvhBuildOptions& options) {
    auto start = std::chrono::steady_clock::now();
    Bvh bvh = buildBvh(positions, options);
    out.bvhSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.bvhDepth = bvh.depth;
    out.nodes = std::move(bvh.nodes);
    out.triangles.resize(bvh.order.size());
    out.infos.resize(bvh.order.size());
    for (size_t i = 0; i < bvh.order.size(); ++i) {
        uint32_t t = bvh.order[i];
        out.triangles[i] = {f4(positions[3 * t]), f4(positions[3 * t + 1]), f4(positions[3 * t + 2])};
        out.infos[i] = infos[t];
    }
}

}  // namespace

SceneArrays flattenScene(const Scene& scene, const BvhBuildOptions& options) {
    SceneArrays out;
    std::vector<glm::vec3> positions;
    std::vector<dev::TriangleInfo> infos;
    for (const SceneMesh& mesh : scene.meshes) {
        uint32_t base = (uint32_t)out.vertices.size();
        bool hasN = !mesh.normals.empty(), hasUV = !mesh.uvs.empty();
        for (size_t v = 0; v < mesh.positions.size(); ++v) {
            dev::Vertex vx;
            vx.normal = hasN ? f4(mesh.normals[v], 1.0f) : dev::float4{0, 0, 1, 0};
            vx.uv = hasUV ? dev::float4{mesh.uvs[v].x, mesh.uvs[v].y, 1.0f, 0.0f} : dev::float4{0, 0, 0, 0};
            out.vertices.push_back(vx);
        }
        for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
            uint32_t i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
            positions.push_back(mesh.positions[i0]);
            positions.push_back(mesh.positions[i1]);
            positions.push_back(mesh.positions[i2]);
            infos.push_back({base + i0, base + i1, base + i2, (uint32_t)mesh.material});
        }
    }
    out.sceneTriangles = infos.size();
    if (infos.empty()) {
        // An empty world still needs a root: one zero-area triangle, which no ray can hit.
        out.vertices.push_back({{0, 0, 1, 0}, {0, 0, 0, 0}});
        positions.assign(3, glm::vec3(0.0f));
        infos.push_back({0, 0, 0, 0});
    }
    buildAccel(out, positions, infos, options);

    for (const SceneMaterial& m : scene.materials) {
        dev::Material d{};
        d.reflectance = f4(m.reflectance);
        d.eta = f4(m.eta);
        d.k = f4(m.k);
        d.alpha_x = m.alphaX;
        d.alpha_y = m.alphaY;
        d.reflectance_texture = -1;
        switch (m.type) {
            case SceneMaterial::Type::Diffuse: d.type = MATERIAL_DIFFUSE; break;
            case SceneMaterial::Type::Conductor: d.type = MATERIAL_CONDUCTOR; break;
            case SceneMaterial::Type::Dielectric: d.type = MATERIAL_DIELECTRIC; d.eta.x = m.dielectricEta; break;
            case SceneMaterial::Type::Interface: d.type = MATERIAL_INTERFACE; break;
        }
        out.materials.push_back(d);
    }
    if (out.materials.empty()) out.materials.push_back(dev::Material{{0.5f, 0.5f, 0.5f, 0}, {}, {}, 0, 0, MATERIAL_DIFFUSE, -1});

    for (const SceneLight& l : scene.lights) {
        if (l.type == SceneLight::Type::Infinite) {
            // Constant infinite lights add up to one: a single entry samples their sum.
            out.envRadiance += l.emission;
            if (out.envLightIndex == ~0u) {
                out.envLightIndex = (uint32_t)out.lights.size();
                out.lights.push_back(dev::Light{});
            }
            continue;
        }
        dev::Light d{};
        d.type = l.type == SceneLight::Type::Point ? LIGHT_POINT : LIGHT_DISTANT;
        d.position = f4(l.type == SceneLight::Type::Point ? l.position : l.direction);
        d.emission = f4(l.emission);
        out.lights.push_back(d);
    }
    if (out.envLightIndex != ~0u) {
        dev::Light& env = out.lights[out.envLightIndex];
        env.type = LIGHT_INFINITE;
        env.emission = f4(out.envRadiance);
    }
    return out;
}

SceneArrays flattenTriangles(const std::vector<glm::vec3>& positions, const BvhBuildOptions& options) {
    SceneArrays out;
    std::vector<dev::TriangleInfo> infos(positions.size() / 3);
    for (size_t t = 0; t < infos.size(); ++t)
        infos[t] = {(uint32_t)(3 * t), (uint32_t)(3 * t + 1), (uint32_t)(3 * t + 2), 0};
    out.sceneTriangles = infos.size();
    buildAccel(out, positions, infos, options);
    return out;
}

}  // namespace kettle
