#include "scene/shapes.h"

#include <cmath>
#include <utility>

namespace kettle {

SceneMesh makeSphereMesh(float radius) {
    constexpr int nTheta = kSphereThetaBands;
    constexpr int nPhi = kSpherePhiSegments;
    constexpr double kPi = 3.14159265358979323846;
    const double r = radius;

    SceneMesh mesh;
    auto add = [&](glm::dvec3 unit, double u, double v) {
        mesh.positions.push_back(glm::vec3(unit * r));
        mesh.normals.push_back(glm::vec3(unit));
        mesh.uvs.push_back(glm::vec2(float(u), float(v)));
        return uint32_t(mesh.positions.size() - 1);
    };

    // Vertex rows, theta measured from +z. Poles: one copy per segment, u at the segment centre.
    // Inner rings: nPhi + 1 vertices, the last a copy of the first with u = 1.
    std::vector<uint32_t> north(nPhi), south(nPhi);
    std::vector<std::vector<uint32_t>> ring(nTheta + 1);
    for (int j = 0; j < nPhi; ++j) north[j] = add({0.0, 0.0, 1.0}, (j + 0.5) / nPhi, 1.0);
    for (int i = 1; i < nTheta; ++i) {
        double theta = kPi * i / nTheta;
        double st = std::sin(theta), ct = std::cos(theta);
        double v = 1.0 - double(i) / nTheta;
        for (int j = 0; j < nPhi; ++j) {
            double phi = 2.0 * kPi * j / nPhi;
            ring[i].push_back(add({st * std::cos(phi), st * std::sin(phi), ct}, double(j) / nPhi, v));
        }
        // Seam copy: bit-identical position and normal, u = 1.
        uint32_t first = ring[i][0];
        mesh.positions.push_back(mesh.positions[first]);
        mesh.normals.push_back(mesh.normals[first]);
        mesh.uvs.push_back(glm::vec2(1.0f, float(v)));
        ring[i].push_back(uint32_t(mesh.positions.size() - 1));
    }
    for (int j = 0; j < nPhi; ++j) south[j] = add({0.0, 0.0, -1.0}, (j + 0.5) / nPhi, 0.0);

    // Counter-clockwise seen from outside (outward geometric normals, as pbrt's sphere).
    auto tri = [&](uint32_t a, uint32_t b, uint32_t c) { mesh.indices.insert(mesh.indices.end(), {a, b, c}); };
    for (int j = 0; j < nPhi; ++j) tri(north[j], ring[1][j], ring[1][j + 1]);
    for (int i = 1; i + 1 < nTheta; ++i)
        for (int j = 0; j < nPhi; ++j) {
            uint32_t a = ring[i][j], b = ring[i][j + 1], c = ring[i + 1][j], d = ring[i + 1][j + 1];
            tri(a, c, d);
            tri(a, d, b);
        }
    for (int j = 0; j < nPhi; ++j) tri(ring[nTheta - 1][j], south[j], ring[nTheta - 1][j + 1]);
    return mesh;
}

namespace {


// float(d) is undefined beyond float range, so check in double first.
bool fitsFloat(const glm::dvec3& v) {
    const double kMax = 3.4028234663852886e38;
    return std::fabs(v.x) <= kMax && std::fabs(v.y) <= kMax && std::fabs(v.z) <= kMax;
}

}  // namespace

void transformMesh(SceneMesh& mesh, const glm::mat4& worldFromObject, const SourceLoc& loc,
                   bool reverseOrientation) {
    // Double precision: the normal matrix of a badly scaled transform loses little this way.
    const glm::dmat4 m(worldFromObject);
    if (!allFinite(m)) throw SceneError(loc, "the current transform is not finite");
    // The linear part decides invertibility of the normal matrix and handedness.
    const double det = glm::determinant(glm::dmat3(m));
    if (!(std::fabs(det) > 0.0) || !std::isfinite(det))
        throw SceneError(loc, "the current transform is singular");
    const glm::dmat3 normalMatrix = glm::transpose(glm::inverse(glm::dmat3(m)));

    for (glm::vec3& p : mesh.positions) {
        glm::dvec4 q = m * glm::dvec4(glm::dvec3(p), 1.0);
        glm::dvec3 w = glm::dvec3(q) / q.w;
        if (!allFinite(w) || !fitsFloat(w)) throw SceneError(loc, "a transformed vertex position is not finite");
        p = glm::vec3(w);
    }
    for (glm::vec3& n : mesh.normals) {
        glm::dvec3 t = normalMatrix * glm::dvec3(n);
        double len = glm::length(t);
        if (!(len > 0.0) || !std::isfinite(len)) throw SceneError(loc, "a transformed normal is degenerate");
        n = glm::vec3(t / len);
        if (reverseOrientation) n = -n;  // pbrt-v4 negates a reversed mesh's normals too
    }
    if ((det < 0.0) != reverseOrientation)
        for (size_t i = 0; i + 2 < mesh.indices.size(); i += 3) std::swap(mesh.indices[i + 1], mesh.indices[i + 2]);
}

}  // namespace kettle
