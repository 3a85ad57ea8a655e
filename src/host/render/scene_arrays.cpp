#include "render/scene_arrays.h"

#include "glints/glint_map.h"
#include "scene/spectrum.h"

#include <chrono>
#include <utility>
#include <cmath>

namespace kettle {
namespace {

// Reorders triangles by the BVH built over them.
void buildAccel(SceneArrays& out, const std::vector<glm::vec3>& positions,
                const std::vector<dev::TriangleInfo>& infos, const BvhBuildOptions& options) {
    auto start = std::chrono::steady_clock::now();
    Bvh bvh = buildBvh(positions, options);
    out.bvhSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    out.bvhDepth = bvh.depth;
    out.order = bvh.order;
    out.nodes = std::move(bvh.nodes);
    out.triangles.resize(bvh.order.size());
    out.infos.resize(bvh.order.size());
    for (size_t i = 0; i < bvh.order.size(); ++i) {
        uint32_t t = bvh.order[i];
        out.triangles[i] = {f4(positions[3 * t]), f4(positions[3 * t + 1]), f4(positions[3 * t + 2])};
        out.infos[i] = infos[t];
    }
}

// The device light list: point and distant lights as given, all constant infinite lights and
// the environment image as one entry, and one entry per emitting triangle, with their selection
// probabilities (see below). `positions` are the triangle vertices in input order.
void buildLights(SceneArrays& out, const Scene& scene, const std::vector<glm::vec3>& positions) {
    glm::vec3 lo(INFINITY), hi(-INFINITY);
    for (const glm::vec3& p : positions) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    out.sceneRadius = out.sceneTriangles > 0 ? std::max(1e-3f, 0.5f * glm::length(hi - lo)) : 1.0f;
    const double diskArea = M_PI * out.sceneRadius * out.sceneRadius;  // what distant light reaches

    std::vector<double> power;
    const SceneLight* image = nullptr;
    for (const SceneLight& l : scene.lights) {
        if (l.type == SceneLight::Type::Infinite) {
            if (!l.filename.empty()) {
                if (image) throw SceneError(l.loc, "kettle supports one environment image; another was given at " + image->loc.str());
                image = &l;
            } else {
                out.envRadiance += l.emission;
            }
            if (out.envLightIndex == ~0u) {
                out.envLightIndex = (uint32_t)out.lights.size();
                out.lights.push_back(dev::Light{});
                power.push_back(0.0);  // set below, once the image is known
            }
            continue;
        }
        dev::Light d{};
        d.type = l.type == SceneLight::Type::Point ? LIGHT_POINT : LIGHT_DISTANT;
        d.position = f4(l.type == SceneLight::Type::Point ? l.position : l.direction);
        d.emission = f4(l.emission);
        out.lights.push_back(d);
        power.push_back(l.type == SceneLight::Type::Point ? 4.0 * M_PI * luminance(glm::dvec3(l.emission))
                                                          : diskArea * luminance(glm::dvec3(l.emission)));
    }
    if (out.envLightIndex != ~0u) {
        out.environment = buildEnvironment(image, out.envRadiance);
        if (image) out.envLightFromWorld = glm::inverse(glm::mat3(image->worldFromLight));
        dev::Light& env = out.lights[out.envLightIndex];
        env.type = LIGHT_INFINITE;
        env.emission = f4(out.envRadiance);
        power[out.envLightIndex] = diskArea * 4.0 * M_PI * out.environment.averageLuminance;
    }

    // Emitting triangles, in BVH order, so the kernel finds a hit triangle's light directly.
    out.triangleLight.assign(out.triangles.size(), -1);
    std::vector<const SceneMesh*> meshOfTriangle;
    for (const SceneMesh& mesh : scene.meshes)
        for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) meshOfTriangle.push_back(&mesh);
    for (size_t i = 0; i < out.triangles.size() && i < out.order.size(); ++i) {
        const SceneMesh* mesh = meshOfTriangle.empty() ? nullptr : meshOfTriangle[out.order[i]];
        if (!mesh || luminance(glm::dvec3(mesh->emission)) <= 0.0) continue;
        const dev::Triangle& t = out.triangles[i];
        glm::vec3 p0(t.v0.x, t.v0.y, t.v0.z), p1(t.v1.x, t.v1.y, t.v1.z), p2(t.v2.x, t.v2.y, t.v2.z);
        float area = 0.5f * glm::length(glm::cross(p1 - p0, p2 - p0));
        if (!(area > 0.0f)) continue;  // zero-area triangles emit nothing
        dev::Light d{};
        d.type = LIGHT_TRIANGLE;
        d.position = t.v0;
        d.p1 = t.v1;
        d.p2 = t.v2;
        // A one-sided light emits on the side of (p1 - p0) x (p2 - p0). With vertex normals,
        // pbrt-v4 turns the geometric normal toward the shading normal, so the normals decide:
        // swapping p1 and p2 turns the emitting side (the triangle is the same).
        const dev::TriangleInfo& info = out.infos[i];
        if (!mesh->normals.empty() && out.vertices[info.i0].normal.w > 0.0f) {
            glm::vec3 ns(0.0f);
            for (uint32_t v : {info.i0, info.i1, info.i2})
                ns += glm::vec3(out.vertices[v].normal.x, out.vertices[v].normal.y, out.vertices[v].normal.z);
            if (glm::dot(glm::cross(p1 - p0, p2 - p0), ns) < 0.0f) std::swap(d.p1, d.p2);
        }
        d.emission = f4(mesh->emission);
        d.two_sided = mesh->twoSided ? 1u : 0u;
        d.area = area;
        out.triangleLight[i] = (int32_t)out.lights.size();
        out.lights.push_back(d);
        power.push_back(luminance(glm::dvec3(mesh->emission)) * area * M_PI * (mesh->twoSided ? 2.0 : 1.0));
    }

    // Selection: lights without a position (distant, infinite) have a "power" that grows with
    // the scene's bounding disk, which starves nearby point and area lights (measured on
    // scenes/spheres.pbrt at 16 spp: relMSE 0.32 by pure power against 0.031 uniformly). So, as
    // pbrt-v4's BVH light sampler does, they form one group chosen with probability
    // n_unbounded / (n_unbounded + 1) and sampled uniformly; the bounded lights (point, area)
    // share the rest in proportion to power.
    size_t unbounded = 0;
    double boundedPower = 0.0;
    for (size_t i = 0; i < out.lights.size(); ++i) {
        bool isUnbounded = out.lights[i].type == LIGHT_DISTANT || out.lights[i].type == LIGHT_INFINITE;
        if (isUnbounded) ++unbounded;
        else boundedPower += power[i];
    }
    size_t bounded = out.lights.size() - unbounded;
    double pUnbounded = bounded == 0 ? 1.0 : unbounded == 0 ? 0.0 : (double)unbounded / (unbounded + 1.0);
    out.lightCdf.assign(out.lights.size() + 1, 0.0f);
    double acc = 0.0;
    for (size_t i = 0; i < out.lights.size(); ++i) {
        bool isUnbounded = out.lights[i].type == LIGHT_DISTANT || out.lights[i].type == LIGHT_INFINITE;
        double pdf = isUnbounded ? pUnbounded / unbounded
                                 : (1.0 - pUnbounded) * (boundedPower > 0.0 ? power[i] / boundedPower : 1.0 / bounded);
        out.lights[i].select_pdf = (float)pdf;
        acc += pdf;
        out.lightCdf[i + 1] = (float)acc;
    }
    if (!out.lights.empty()) out.lightCdf.back() = 1.0f;
}

// Image textures: one descriptor each, texels concatenated.
void buildTextures(SceneArrays& out, const Scene& scene) {
    for (const SceneTexture& t : scene.textures) {
        dev::TextureInfo info{};
        info.offset = (uint32_t)out.texels.size();
        info.width = (uint32_t)t.width;
        info.height = (uint32_t)t.height;
        info.uscale = t.uscale;
        info.vscale = t.vscale;
        info.udelta = t.udelta;
        info.vdelta = t.vdelta;
        out.textures.push_back(info);
        for (size_t i = 0; i + 2 < t.rgb.size(); i += 3) out.texels.push_back({t.rgb[i], t.rgb[i + 1], t.rgb[i + 2], 0.0f});
    }
}

// A normal map as an image texture whose texels are the unit normals themselves (bilinear in the
// normals, then normalised: pbrt-v4 interpolates 2 rgb - 1, the same up to the normalisation).
int appendNormalMapTexture(SceneArrays& out, const SceneNormalMap& map) {
    dev::TextureInfo info{};
    info.offset = (uint32_t)out.texels.size();
    info.width = (uint32_t)map.width;
    info.height = (uint32_t)map.height;
    info.uscale = info.vscale = 1.0f;
    out.textures.push_back(info);
    for (size_t i = 0; i + 2 < map.normals.size(); i += 3)
        out.texels.push_back({map.normals[i], map.normals[i + 1], map.normals[i + 2], 0.0f});
    return int(out.textures.size() - 1);
}

dev::Material deviceMaterial(SceneArrays& out, const Scene& scene, const SceneMaterial& m,
                             std::vector<int>& normalTexture, std::vector<int>& glintMap) {
    dev::Material d{};
    d.reflectance = f4(m.reflectance);
    d.eta = f4(m.eta);
    d.k = f4(m.k);
    d.alpha_x = m.alphaX;
    d.alpha_y = m.alphaY;
    d.reflectance_texture = m.reflectanceTexture;
    d.normal_map = -1;
    d.glint_map = -1;
    d.sigma_r = m.sigmaR;
    switch (m.type) {
        case SceneMaterial::Type::Diffuse: d.type = MATERIAL_DIFFUSE; break;
        case SceneMaterial::Type::Conductor: d.type = MATERIAL_CONDUCTOR; break;
        case SceneMaterial::Type::Dielectric: d.type = MATERIAL_DIELECTRIC; d.eta.x = m.dielectricEta; break;
        case SceneMaterial::Type::Interface: d.type = MATERIAL_INTERFACE; break;
        case SceneMaterial::Type::Glint: d.type = MATERIAL_GLINT; break;
    }
    if (m.normalMap < 0) {
        if (m.type == SceneMaterial::Type::Glint)  // the parser requires one; scenes built in code too
            throw SceneError(m.loc, "material \"glint\" needs a normal map");
        return d;
    }
    const SceneNormalMap& map = scene.normalMaps[size_t(m.normalMap)];
    if (m.type == SceneMaterial::Type::Glint) {
        // The glint's normal map is its NDF, not a shading normal.
        int& g = glintMap[size_t(m.normalMap)];
        if (g < 0) g = glints::appendGlintMap(out.glints, map);
        d.glint_map = g;
        if (m.smithFromMap) {
            glm::vec2 a = glints::smithAlphaFromSlopes(map);
            d.alpha_x = a.x;
            d.alpha_y = a.y;
        }
    } else {
        int& t = normalTexture[size_t(m.normalMap)];
        if (t < 0) t = appendNormalMapTexture(out, map);
        d.normal_map = t;
    }
    return d;
}

// A grid's majorant cells of MEDIUM_MAJORANT_CELL voxels over its box, after its densities in
// mediumDensity: each the largest sigma_t channel times the largest sample its trilinear
// footprint reads (the samples floor(p) and floor(p) + 1 of every point p in the cell), rounded
// up. Empty space gets majorant 0 and tracking skips it.
void appendMajorantGrid(SceneArrays& out, const SceneMedium& m, float maxSigmaT, dev::Medium& d) {
    const float cell = MEDIUM_MAJORANT_CELL;
    const int n[3] = {m.nx, m.ny, m.nz};
    int cells[3];
    for (int a = 0; a < 3; ++a) cells[a] = std::max(1, int(std::ceil((m.gridHi[a] - m.gridLo[a]) / cell)));
    // The sample range [first, last] a cell's points read on axis a.
    auto range = [&](int a, int c, int& first, int& last) {
        float lo = m.gridLo[a] + c * cell, hi = m.gridLo[a] + (c + 1) * cell;
        first = std::max(0, int(std::floor(lo)));
        last = std::min(n[a] - 1, int(std::floor(hi)) + 1);
    };
    d.majorant_offset = (uint32_t)out.mediumDensity.size();
    d.mx = (uint32_t)cells[0];
    d.my = (uint32_t)cells[1];
    d.mz = (uint32_t)cells[2];
    d.cell_size = cell;
    for (int k = 0; k < cells[2]; ++k)
        for (int j = 0; j < cells[1]; ++j)
            for (int i = 0; i < cells[0]; ++i) {
                int x0, x1, y0, y1, z0, z1;
                range(0, i, x0, x1);
                range(1, j, y0, y1);
                range(2, k, z0, z1);
                float dmax = 0.0f;
                for (int z = z0; z <= z1; ++z)
                    for (int y = y0; y <= y1; ++y)
                        for (int x = x0; x <= x1; ++x)
                            dmax = std::max(dmax, m.density[(size_t(z) * n[1] + y) * n[0] + x]);
                out.mediumDensity.push_back(dmax > 0.0f ? std::nextafter(maxSigmaT * dmax, INFINITY) : 0.0f);
            }
}

// The media (when the integrator renders them) and every triangle's MediumInterface, in BVH
// order. Delta tracking needs a majorant: the largest sigma_t channel times the largest density.
void buildMedia(SceneArrays& out, const Scene& scene, const std::vector<uint32_t>& triangleMedium) {
    const bool render = scene.integrator.volumetric && !scene.media.empty();
    out.triangleMedium.assign(out.order.size(), MEDIUM_PACK(MEDIUM_NONE, MEDIUM_NONE));
    if (!render) return;
    if (scene.media.size() >= MEDIUM_NONE) throw SceneError(scene.media.back().loc, "too many media (at most 65534)");
    for (size_t i = 0; i < out.order.size() && out.order[i] < triangleMedium.size(); ++i)
        out.triangleMedium[i] = triangleMedium[out.order[i]];
    for (const SceneMedium& m : scene.media) {
        dev::Medium d{};
        d.sigma_a = f4(m.sigmaA);
        d.sigma_s = f4(m.sigmaS);
        d.g = m.g;
        glm::vec3 sigmaT = m.sigmaA + m.sigmaS;
        float maxSigmaT = std::max(sigmaT.x, std::max(sigmaT.y, sigmaT.z));
        if (m.type == SceneMedium::Type::Homogeneous) {
            d.type = MEDIUM_HOMOGENEOUS;
            d.majorant = maxSigmaT;
        } else {
            d.type = MEDIUM_GRID;
            float maxDensity = 0.0f;
            for (float v : m.density) maxDensity = std::max(maxDensity, v);
            // Rounded up: a majorant below a true sigma_t would bias the tracking.
            d.majorant = std::nextafter(maxSigmaT * maxDensity, INFINITY);
            d.density_offset = (uint32_t)out.mediumDensity.size();
            if (out.mediumDensity.size() + m.density.size() > UINT32_MAX)
                throw SceneError(m.loc, "the media's grids hold more than 2^32 samples together");
            out.mediumDensity.insert(out.mediumDensity.end(), m.density.begin(), m.density.end());
            d.nx = (uint32_t)m.nx;
            d.ny = (uint32_t)m.ny;
            d.nz = (uint32_t)m.nz;
            for (int r = 0; r < 3; ++r)  // glm: [c][r]
                d.grid_from_world[r] = {m.gridFromWorld[0][r], m.gridFromWorld[1][r], m.gridFromWorld[2][r],
                                        m.gridFromWorld[3][r]};
            d.grid_lo = f4(m.gridLo);
            d.grid_hi = f4(m.gridHi);
            appendMajorantGrid(out, m, maxSigmaT, d);
        }
        out.media.push_back(d);
    }
    out.cameraMedium = scene.cameraMedium >= 0 ? (uint32_t)scene.cameraMedium : MEDIUM_NONE;
}

}  // namespace

SceneArrays flattenScene(const Scene& scene, const BvhBuildOptions& options) {
    SceneArrays out;
    std::vector<glm::vec3> positions;
    std::vector<dev::TriangleInfo> infos;
    std::vector<uint32_t> triangleMedium;  // input order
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
            triangleMedium.push_back(MEDIUM_PACK(mesh.mediumInside >= 0 ? mesh.mediumInside : MEDIUM_NONE,
                                                 mesh.mediumOutside >= 0 ? mesh.mediumOutside : MEDIUM_NONE));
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

    buildTextures(out, scene);  // before the normal maps, which append textures of their own
    std::vector<int> normalTexture(scene.normalMaps.size(), -1), glintMap(scene.normalMaps.size(), -1);
    for (const SceneMaterial& m : scene.materials)
        out.materials.push_back(deviceMaterial(out, scene, m, normalTexture, glintMap));
    if (out.materials.empty())
        out.materials.push_back(dev::Material{{0.5f, 0.5f, 0.5f, 0}, {}, {}, 0, 0, MATERIAL_DIFFUSE, -1, -1, -1, 0, 0});

    buildLights(out, scene, positions);
    buildMedia(out, scene, triangleMedium);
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
