// Glint maps on a device, and bulk evaluation of the P-NDF through kernels/test_glints.cl: what
// `kettle glint-ndf` draws and what the glint tests hold against the double reference.
#pragma once

#include "cl/runtime.h"
#include "glints/glint_map.h"
#include "reference/glint_reference.h"

#include <glm/glm.hpp>

#include <vector>

namespace kettle::glints {

struct GlintDeviceBuffers {
    ocl::Buffer maps, normals, jacobians, bounds;
    GlintDeviceBuffers(ocl::Context& ctx, const GlintArrays& arrays);
    // Sets arguments first..first+3 (the kernels' GLINT_BUFFER_PARAMS); returns first + 4.
    cl_uint setArgs(ocl::Kernel& k, cl_uint first = 0) const;
};

// One P-NDF query: footprint centre (U, V) in texels as an integer texel plus a fraction in
// [0, 1), covariance in texel^2, intrinsic roughness; prune = false evaluates every element of the
// window (the pruned-equals-unpruned test).
struct NdfQuery {
    int map = 0;
    glm::ivec2 base{0};
    glm::vec2 frac{0.5f};
    float s00 = 1.0f, s01 = 0.0f, s11 = 1.0f;
    float sigmaR = 0.005f;
    bool prune = true;
    // A curved surface's footprint (glint_query_set_curvature): K = (dsx/dU, dsx/dV, dsy/dU,
    // dsy/dV) per texel and the half-vector shift K (u_hit - u_p). Zero: flat.
    glm::vec4 curvature{0.0f};
    glm::vec2 shift{0.0f};

    dev::int4 baseRecord() const { return {base.x, base.y, map, prune ? 1 : 0}; }
    dev::float4 record0() const { return {frac.x, frac.y, sigmaR, shift.x}; }
    dev::float4 record1() const { return {s00, s01, s11, shift.y}; }
    dev::float4 record2() const { return {curvature.x, curvature.y, curvature.z, curvature.w}; }
};

// The same map and query as the double reference takes them (the reference depends on nothing of
// kettle's, so the conversion lives here).
reference::NormalMapD referenceMap(const SceneNormalMap& map);
reference::FootprintD referenceFootprint(const NdfQuery& q);

// D(s) for one query at many s; `mass` (if given) receives the query's E.
std::vector<float> evaluateNdf(ocl::Context& ctx, const GlintDeviceBuffers& g, const NdfQuery& q,
                               const std::vector<glm::vec2>& s, float* mass = nullptr);
// D(s[i]) of query q[i], pairwise: flat queries only (curvature and shift are not passed).
std::vector<float> evaluateNdfPairs(ocl::Context& ctx, const GlintDeviceBuffers& g, const std::vector<NdfQuery>& q,
                                    const std::vector<glm::vec2>& s);

}  // namespace kettle::glints
