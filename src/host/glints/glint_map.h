// Host side of the glints: a normal map turned into Gaussian position-normal elements (one per
// texel: normal and Jacobian) and the min/max pyramid of their normal bounds that lets a query
// skip texel blocks whose normals cannot reach the half vector (shared/types.h: GlintMap).
#pragma once

#include "scene/scene.h"
#include "shared/types.h"

#include <glm/glm.hpp>

#include <vector>

namespace kettle::glints {

// Every glint map of a scene, concatenated: what the device sees.
struct GlintArrays {
    std::vector<dev::GlintMap> maps;
    std::vector<dev::float2> normals;    // element normals (x, y), per map in y-up order
    std::vector<dev::float4> jacobians;  // (dnx/dU, dnx/dV, dny/dU, dny/dV), texel units
    std::vector<dev::float4> bounds;     // pyramid nodes: (min nx, min ny, max nx, max ny)
};

// Appends `map`'s elements and pyramid; returns the index of its GlintMap.
int appendGlintMap(GlintArrays& arrays, const SceneNormalMap& map);

// Element (x, y) of `map` (y up from the bottom row), with wrap: normal and Jacobian by periodic
// central differences of the unit normals' x, y.
glm::vec2 elementNormal(const SceneNormalMap& map, int x, int y);
glm::mat2 elementJacobian(const SceneNormalMap& map, int x, int y);  // columns: d/dU, d/dV

// GGX alphas (along U, V) for the Smith term of a glint without "roughness": sqrt(2) times the
// RMS slope of the map's normals (the Beckmann alpha of the same slope variance).
glm::vec2 smithAlphaFromSlopes(const SceneNormalMap& map);

// Device bytes of `arrays` per texel of its maps (elements and pyramid), for the report.
double bytesPerTexel(const GlintArrays& arrays);

}  // namespace kettle::glints
