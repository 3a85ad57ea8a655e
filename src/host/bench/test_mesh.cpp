#include "bench/test_mesh.h"

#include <cmath>
#include <stdexcept>

namespace kettle {

std::vector<glm::vec3> IndexedMesh::triangleSoup() const {
    std::vector<glm::vec3> soup;
    soup.reserve(indices.size());
    for (uint32_t i : indices) soup.push_back(positions[i]);
    return soup;
}

IndexedMesh makeKnotMesh(int along, int around) {
    if (along < 8 || around < 3) throw std::invalid_argument("makeKnotMesh: too coarse");
    const double twoPi = 6.283185307179586;
    auto curve = [](double s) {  // (2,3) torus knot
        double r = 2.0 + std::cos(3.0 * s);
        return glm::dvec3(r * std::cos(2.0 * s), r * std::sin(2.0 * s), -std::sin(3.0 * s));
    };
    IndexedMesh m;
    m.positions.reserve((size_t)along * around);
    for (int i = 0; i < along; ++i) {
        double s = twoPi * i / along, ds = 1e-4;
        glm::dvec3 c = curve(s);
        glm::dvec3 t = glm::normalize(curve(s + ds) - curve(s - ds));
        glm::dvec3 n = glm::normalize(glm::cross(t, glm::dvec3(0, 0, 1)));
        glm::dvec3 b = glm::cross(t, n);
        for (int j = 0; j < around; ++j) {
            double a = twoPi * j / around;
            double radius = 0.45 + 0.06 * std::sin(17.0 * s) * std::cos(5.0 * a);  // bumps
            glm::dvec3 p = c + radius * (std::cos(a) * n + std::sin(a) * b);
            m.positions.push_back(glm::vec3(p));
        }
    }
    m.indices.reserve((size_t)6 * along * around);
    for (int i = 0; i < along; ++i) {
        int i1 = (i + 1) % along;
        for (int j = 0; j < around; ++j) {
            int j1 = (j + 1) % around;
            uint32_t a = i * around + j, b = i1 * around + j, c = i1 * around + j1, d = i * around + j1;
            m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
        }
    }
    return m;
}

}  // namespace kettle
