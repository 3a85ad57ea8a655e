// Sphere tessellation (accuracy, watertightness, orientation, pbrt uv) and transformMesh.
#include "scene/shapes.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <map>
#include <tuple>

namespace kettle {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Closest point to `p` on triangle abc (Ericson, Real-Time Collision Detection, 5.1.5), in double.
glm::dvec3 closestOnTriangle(glm::dvec3 p, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
    glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
    double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return a;
    glm::dvec3 bp = p - b;
    double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return b;
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
    glm::dvec3 cp = p - c;
    double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return c;
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
    double denom = 1.0 / (va + vb + vc);
    return a + ab * (vb * denom) + ac * (vc * denom);
}

// Positions compared bit for bit: welding for the watertightness check.
using Key = std::tuple<uint32_t, uint32_t, uint32_t>;
Key key(glm::vec3 p) {
    uint32_t x, y, z;
    std::memcpy(&x, &p.x, 4);
    std::memcpy(&y, &p.y, 4);
    std::memcpy(&z, &p.z, 4);
    return {x, y, z};
}

TEST(Sphere, CountsAndIndices) {
    SceneMesh m = makeSphereMesh(1.0f);
    EXPECT_EQ(m.indices.size(), size_t(3 * kSphereTriangles));
    EXPECT_GE(kSphereTriangles, 20000);
    EXPECT_LE(kSphereTriangles, 40000);
    EXPECT_EQ(m.normals.size(), m.positions.size());
    EXPECT_EQ(m.uvs.size(), m.positions.size());
    for (uint32_t i : m.indices) ASSERT_LT(i, m.positions.size());
}

TEST(Sphere, VerticesOnSphereWithExactNormals) {
    const float r = 2.5f;
    SceneMesh m = makeSphereMesh(r);
    for (size_t i = 0; i < m.positions.size(); ++i) {
        EXPECT_NEAR(glm::length(m.positions[i]), r, 1e-6f * r);
        EXPECT_NEAR(glm::length(m.normals[i]), 1.0f, 1e-6f);
        EXPECT_LT(glm::length(m.normals[i] - m.positions[i] / r), 1e-6f);
    }
}

TEST(Sphere, FacetsStayWithinTheDocumentedDistance) {
    SceneMesh m = makeSphereMesh(1.0f);
    double worst = 0.0;
    for (size_t t = 0; t < m.indices.size(); t += 3) {
        glm::dvec3 a(m.positions[m.indices[t]]), b(m.positions[m.indices[t + 1]]), c(m.positions[m.indices[t + 2]]);
        worst = std::max(worst, 1.0 - glm::length(closestOnTriangle(glm::dvec3(0.0), a, b, c)));
    }
    EXPECT_LE(worst, double(kSphereMaxRelativeError));
    EXPECT_GE(worst, 0.95 * double(kSphereMaxRelativeError)) << "the documented bound is loose: " << worst;
}

TEST(Sphere, WatertightEveryEdgeSharedByTwoTriangles) {
    SceneMesh m = makeSphereMesh(1.0f);
    std::map<Key, int> id;
    auto weld = [&](uint32_t i) {
        auto it = id.emplace(key(m.positions[i]), int(id.size())).first;
        return it->second;
    };
    std::map<std::pair<int, int>, int> edges;
    for (size_t t = 0; t < m.indices.size(); t += 3) {
        int v[3] = {weld(m.indices[t]), weld(m.indices[t + 1]), weld(m.indices[t + 2])};
        ASSERT_TRUE(v[0] != v[1] && v[1] != v[2] && v[0] != v[2]) << "degenerate triangle " << t / 3;
        for (int e = 0; e < 3; ++e) ++edges[{std::min(v[e], v[(e + 1) % 3]), std::max(v[e], v[(e + 1) % 3])}];
    }
    for (const auto& [edge, count] : edges) ASSERT_EQ(count, 2) << edge.first << "-" << edge.second;
    // A closed genus-0 surface: V - E + F = 2.
    EXPECT_EQ(int(id.size()) - int(edges.size()) + kSphereTriangles, 2);
}

TEST(Sphere, TrianglesFaceOutward) {
    SceneMesh m = makeSphereMesh(1.0f);
    for (size_t t = 0; t < m.indices.size(); t += 3) {
        glm::dvec3 a(m.positions[m.indices[t]]), b(m.positions[m.indices[t + 1]]), c(m.positions[m.indices[t + 2]]);
        ASSERT_GT(glm::dot(glm::cross(b - a, c - a), a + b + c), 0.0) << "triangle " << t / 3;
    }
}

TEST(Sphere, PbrtUvParameterisation) {
    SceneMesh m = makeSphereMesh(1.0f);
    for (size_t i = 0; i < m.positions.size(); ++i) {
        glm::vec3 p = m.positions[i];
        glm::vec2 uv = m.uvs[i];
        ASSERT_GE(uv.x, 0.0f);
        ASSERT_LE(uv.x, 1.0f);
        // v = 1 - theta / pi with theta from +z: 0 at the south pole, 1 at the north.
        double theta = std::acos(std::clamp(double(p.z), -1.0, 1.0));
        EXPECT_NEAR(uv.y, 1.0 - theta / kPi, 1e-5);
        // u = phi / 2 pi with phi = atan2(y, x) in [0, 2 pi), except at the poles (u is undefined
        // there) and on the u = 1 side of the seam.
        if (std::fabs(p.z) < 1.0f && uv.x < 1.0f) {
            double phi = std::atan2(double(p.y), double(p.x));
            if (phi < 0) phi += 2 * kPi;
            if (phi > 2 * kPi - 1e-6) phi = 0;  // round-off at phi = 0
            EXPECT_NEAR(uv.x, phi / (2 * kPi), 1e-5) << i;
        }
    }
}

TEST(TransformMesh, MovesPositionsAndNormals) {
    SceneMesh m;
    m.positions = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    m.normals = {{1, 1, 0}, {0, 0, 1}, {0, 0, 1}};
    m.indices = {0, 1, 2};
    glm::mat4 t(1.0f);
    t[0][0] = 2.0f;  // Scale 2 1 1
    t[3] = glm::vec4(0, 0, 5, 1);
    transformMesh(m, t, SourceLoc{"x", 1, 1});
    EXPECT_EQ(m.positions[0], glm::vec3(2, 0, 5));
    glm::vec3 n = glm::normalize(glm::vec3(0.5f, 1, 0));
    EXPECT_NEAR(glm::length(m.normals[0] - n), 0.0f, 1e-6f);
    EXPECT_EQ(m.indices, (std::vector<uint32_t>{0, 1, 2}));
}

TEST(TransformMesh, MirroredSphereStillFacesOutward) {
    SceneMesh m = makeSphereMesh(1.0f);
    glm::mat4 mirror(1.0f);
    mirror[0][0] = -1.0f;
    transformMesh(m, mirror, SourceLoc{});
    for (size_t t = 0; t < m.indices.size(); t += 3) {
        glm::dvec3 a(m.positions[m.indices[t]]), b(m.positions[m.indices[t + 1]]), c(m.positions[m.indices[t + 2]]);
        ASSERT_GT(glm::dot(glm::cross(b - a, c - a), a + b + c), 0.0);
    }
    // Normals still outward too.
    for (size_t i = 0; i < m.positions.size(); i += 101) EXPECT_GT(glm::dot(m.normals[i], m.positions[i]), 0.99f);
}

TEST(TransformMesh, SingularTransformIsAnError) {
    SceneMesh m = makeSphereMesh(1.0f);
    glm::mat4 flat(1.0f);
    flat[2][2] = 0.0f;
    try {
        transformMesh(m, flat, SourceLoc{"s.pbrt", 3, 1});
        FAIL() << "no error";
    } catch (const SceneError& e) {
        EXPECT_EQ(std::string(e.what()), "s.pbrt:3:1: the current transform is singular");
    }
}

TEST(TransformMesh, NonFiniteTransformIsAnError) {
    SceneMesh m = makeSphereMesh(1.0f);
    glm::mat4 bad(1.0f);
    bad[3][0] = INFINITY;
    EXPECT_THROW(transformMesh(m, bad, SourceLoc{}), SceneError);
}

}  // namespace
}  // namespace kettle
