#include "glints/glint_device.h"

namespace kettle::glints {

GlintDeviceBuffers::GlintDeviceBuffers(ocl::Context& ctx, const GlintArrays& a)
    : maps(ocl::Buffer::fromVector(ctx, a.maps)),
      normals(ocl::Buffer::fromVector(ctx, a.normals)),
      jacobians(ocl::Buffer::fromVector(ctx, a.jacobians)),
      bounds(ocl::Buffer::fromVector(ctx, a.bounds)) {}

void GlintDeviceBuffers::setArgs(ocl::Kernel& k, cl_uint& index) const {
    k.arg(index++, maps).arg(index++, normals).arg(index++, jacobians).arg(index++, bounds);
}

namespace {
std::vector<dev::float2> toFloat2(const std::vector<glm::vec2>& s) {
    std::vector<dev::float2> out(s.size());
    for (size_t i = 0; i < s.size(); ++i) out[i] = {s[i].x, s[i].y};
    return out;
}
}  // namespace

std::vector<float> evaluateNdf(ocl::Context& ctx, const GlintDeviceBuffers& g, const NdfQuery& q,
                               const std::vector<glm::vec2>& s, float* mass) {
    if (s.empty()) return {};
    const uint32_t n = (uint32_t)s.size();
    ocl::Buffer sb = ocl::Buffer::fromVector(ctx, toFloat2(s)), out(ctx, n * sizeof(dev::float4));
    ocl::Kernel k = ctx.kernel("kernels/test_glints.cl", "test_glint_ndf_grid");
    cl_uint i = 0;
    g.setArgs(k, i);
    k.arg(i++, q.baseRecord()).arg(i++, q.record0()).arg(i++, q.record1()).arg(i++, sb).arg(i++, out).arg(i++, n).run(n);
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
    cl_uint i = 0;
    g.setArgs(k, i);
    k.arg(i++, bb).arg(i++, rb).arg(i++, sb).arg(i++, out).arg(i++, n).run(n);
    std::vector<dev::float4> r = out.readVector<dev::float4>(n);
    std::vector<float> d(n);
    for (uint32_t j = 0; j < n; ++j) d[j] = r[j].x;
    return d;
}

}  // namespace kettle::glints
