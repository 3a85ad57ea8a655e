#include "glints/glint_map.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace kettle::glints {

namespace {

int wrap(int i, int n) {
    int m = i % n;
    return m < 0 ? m + n : m;
}

// The normal of element (x, y), y up: image row height - 1 - y.
const float* texel(const SceneNormalMap& map, int x, int y) {
    int row = map.height - 1 - wrap(y, map.height);
    return &map.normals[3 * (size_t(row) * size_t(map.width) + size_t(wrap(x, map.width)))];
}

}  // namespace

glm::vec2 elementNormal(const SceneNormalMap& map, int x, int y) {
    const float* n = texel(map, x, y);
    return {n[0], n[1]};
}

glm::mat2 elementJacobian(const SceneNormalMap& map, int x, int y) {
    glm::vec2 du = 0.5f * (elementNormal(map, x + 1, y) - elementNormal(map, x - 1, y));
    glm::vec2 dv = 0.5f * (elementNormal(map, x, y + 1) - elementNormal(map, x, y - 1));
    return glm::mat2(du, dv);  // glm is column-major: column 0 = d/dU
}

glm::vec2 smithAlphaFromSlopes(const SceneNormalMap& map) {
    double sx = 0.0, sy = 0.0;
    const size_t n = size_t(map.width) * size_t(map.height);
    for (size_t i = 0; i < n; ++i) {
        const float* v = &map.normals[3 * i];
        sx += double(v[0] / v[2]) * double(v[0] / v[2]);
        sy += double(v[1] / v[2]) * double(v[1] / v[2]);
    }
    return {float(std::sqrt(2.0 * sx / double(n))), float(std::sqrt(2.0 * sy / double(n)))};
}

int appendGlintMap(GlintArrays& arrays, const SceneNormalMap& map) {
    const int w = map.width, h = map.height;
    // The query packs level-0 block indices in 14 bits (glints/glint_ndf.cl).
    const int maxSide = GLINT_LEAF_SIZE << 14;
    if (w > maxSide || h > maxSide)
        throw SceneError(map.loc, "normal map \"" + map.filename + "\" is " + std::to_string(w) + "x" +
                                      std::to_string(h) + ": glint maps can be at most " + std::to_string(maxSide) +
                                      " texels on a side");
    dev::GlintMap gm{};
    gm.element_offset = uint32_t(arrays.normals.size());
    gm.width = uint32_t(w);
    gm.height = uint32_t(h);

    // Elements, and the box of normals each reaches within GLINT_PRUNE_SIGMAS spatial deviations.
    std::vector<dev::float4> boxes(size_t(w) * size_t(h));
    const float reach = GLINT_PRUNE_SIGMAS * GLINT_SIGMA_H;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            glm::vec2 n = elementNormal(map, x, y);
            glm::mat2 j = elementJacobian(map, x, y);
            arrays.normals.push_back({n.x, n.y});
            arrays.jacobians.push_back({j[0][0], j[1][0], j[0][1], j[1][1]});
            float ex = reach * (std::fabs(j[0][0]) + std::fabs(j[1][0]));
            float ey = reach * (std::fabs(j[0][1]) + std::fabs(j[1][1]));
            boxes[size_t(y) * size_t(w) + size_t(x)] = {n.x - ex, n.y - ey, n.x + ex, n.y + ey};
        }

    // Pyramid: level 0 over GLINT_LEAF_SIZE^2 blocks of elements, each level above over 2x2
    // nodes of the one below, up to a single root.
    auto merge = [](dev::float4& a, const dev::float4& b) {
        a.x = std::min(a.x, b.x);
        a.y = std::min(a.y, b.y);
        a.z = std::max(a.z, b.z);
        a.w = std::max(a.w, b.w);
    };
    const dev::float4 empty{INFINITY, INFINITY, -INFINITY, -INFINITY};
    int lw = (w + GLINT_LEAF_SIZE - 1) / GLINT_LEAF_SIZE, lh = (h + GLINT_LEAF_SIZE - 1) / GLINT_LEAF_SIZE;
    std::vector<dev::float4> level(size_t(lw) * size_t(lh), empty);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            merge(level[size_t(y / GLINT_LEAF_SIZE) * size_t(lw) + size_t(x / GLINT_LEAF_SIZE)],
                  boxes[size_t(y) * size_t(w) + size_t(x)]);
    uint32_t l = 0;
    for (;; ++l) {
        if (l >= GLINT_MAX_LEVELS)  // unreachable within maxSide; kept as the stack bound's guard
            throw SceneError(map.loc, "normal map \"" + map.filename + "\" needs more than " +
                                          std::to_string(GLINT_MAX_LEVELS) + " pyramid levels");
        gm.level_offset[l] = uint32_t(arrays.bounds.size());
        gm.level_width[l] = uint32_t(lw);
        gm.level_height[l] = uint32_t(lh);
        arrays.bounds.insert(arrays.bounds.end(), level.begin(), level.end());
        if (lw == 1 && lh == 1) break;
        int pw = (lw + 1) / 2, ph = (lh + 1) / 2;
        std::vector<dev::float4> parent(size_t(pw) * size_t(ph), empty);
        for (int y = 0; y < lh; ++y)
            for (int x = 0; x < lw; ++x)
                merge(parent[size_t(y / 2) * size_t(pw) + size_t(x / 2)], level[size_t(y) * size_t(lw) + size_t(x)]);
        level.swap(parent);
        lw = pw;
        lh = ph;
    }
    gm.level_count = l + 1;
    arrays.maps.push_back(gm);
    return int(arrays.maps.size() - 1);
}

double bytesPerTexel(const GlintArrays& a) {
    double texels = double(a.normals.size());
    if (texels == 0.0) return 0.0;
    double bytes = double(a.normals.size() * sizeof(dev::float2) + a.jacobians.size() * sizeof(dev::float4) +
                          a.bounds.size() * sizeof(dev::float4));
    return bytes / texels;
}

}  // namespace kettle::glints
