#include "glints/glint_device.h"

namespace kettle::glints {

GlintDeviceBuffers::GlintDeviceBuffers(ocl::Context& ctx, const GlintArrays& a)
    : maps(ocl::Buffer::fromVector(ctx, a.maps)),
      normals(ocl::Buffer::fromVector(ctx, a.normals)),
      jacobians(ocl::Buffer::fromVector(ctx, a.jacobians)),
      bounds(ocl::Buffer::fromVector(ctx, a.bounds)) {}

cl_uint GlintDeviceBuffers::setArgs(ocl::Kernel& k, cl_uint first) const {
    k.arg(first, maps).arg(first + 1, normals).arg(first + 2, jacobians).arg(first + 3, bounds);
    return first + 4;
}

namespace {
std::vector<dev::float2> toFloat2(const std::vector<glm::vec2>& s) {
    std::vector<dev::float2> out(s.size());
    for (size_t i = 0; i < s.size(); ++i) out[i] = {s[i].x, s[i].y};
    return out;
}
}  // namespace

reference::NormalMapD referenceMap(const SceneNormalMap& map) {
    reference::NormalMapD r;
    r.width = map.width;
    r.height = map.height;
    const size_t texels = size_t(map.width) * size_t(map.height);
    r.nxy.resize(2 * texels);
    for (size_t i = 0; i < texels; ++i) {
        r.nxy[2 * i] = map.normals[3 * i];
        r.nxy[2 * i + 1] = map.normals[3 * i + 1];
    }
    return r;
}

reference::FootprintD referenceFootprint(const NdfQuery& q) {
    reference::FootprintD f;
    f.u = double(q.base.x) + double(q.frac.x);
    f.v = double(q.base.y) + double(q.frac.y);
    f.s00 = q.s00;
    f.s01 = q.s01;
    f.s11 = q.s11;
    return f;
}

std::vector<float> evaluateNdf(ocl::Context& ctx, const GlintDeviceBuffers& g, const NdfQuery& q,
                               const std::vector<glm::vec2>& s, float* mass) {
    if (s.empty()) return {};
    const uint32_t n = (uint32_t)s.size();
    ocl::Buffer sb = ocl::Buffer::fromVector(ctx, toFloat2(s)), out(ctx, n * sizeof(dev::float4));
    ocl::Kernel k = ctx.kernel("kernels/test_glints.cl", "test_glint_ndf_grid");
    cl_uint i = g.setArgs(k);
    k.arg(i, q.baseRecord()).arg(i + 1, q.record0()).arg(i + 2, q.record1()).arg(i + 3, q.record2()).arg(i + 4, sb)
        .arg(i + 5, out).arg(i + 6, n).run(n);
    std::vector<dev::float4> r = out.readVector<dev::float4>(n);
    std::vector<float> d(n);
    for (uint32_t j = 0; j < n; ++j) d[j] = r[j].x;
    if (mass) *mass = r[0].y;
    return d;
}

std::vector<float> evaluateNdfPairs(ocl::Context& ctx, const GlintDeviceBuffers& g, const std::vector<NdfQuery>& q,
                                    const std::vector<glm::vec2>& s) {
    if (s.empty()) return {};
    const uint32_t n = (uint32_t)s.size();
    std::vector<dev::int4> bases(n);
    std::vector<dev::float4> recs(2 * size_t(n));
    for (uint32_t j = 0; j < n; ++j) {
        bases[j] = q[j].baseRecord();
        recs[2 * j] = q[j].record0();
        recs[2 * j + 1] = q[j].record1();
    }
    ocl::Buffer bb = ocl::Buffer::fromVector(ctx, bases), rb = ocl::Buffer::fromVector(ctx, recs),
                sb = ocl::Buffer::fromVector(ctx, toFloat2(s)), out(ctx, n * sizeof(dev::float4));
    ocl::Kernel k = ctx.kernel("kernels/test_glints.cl", "test_glint_ndf");
    cl_uint i = g.setArgs(k);
    k.arg(i, bb).arg(i + 1, rb).arg(i + 2, sb).arg(i + 3, out).arg(i + 4, n).run(n);
    std::vector<dev::float4> r = out.readVector<dev::float4>(n);
    std::vector<float> d(n);
    for (uint32_t j = 0; j < n; ++j) d[j] = r[j].x;
    return d;
}

}  // namespace kettle::glints
