// Layout.ProbeMatchesHost: every shared struct has the same size and member offsets on the device
// as on the host (the kernel reads what the host wrote).
#include "cl/layout.h"
#include "device_fixture.h"

#include <gtest/gtest.h>

namespace kettle {

TEST(Layout, ProbeMatchesHost) {
    ocl::Context& ctx = test::deviceContext();
    std::vector<LayoutEntry> host = hostLayout();
    const uint32_t capacity = 256;
    ocl::Buffer out(ctx, (capacity + 1) * sizeof(uint32_t));
    out.fillZero();
    ocl::Kernel k = ctx.kernel("kernels/probe_layout.cl", "probe_layout");
    k.arg(0, out).arg(1, capacity).run(1, 1);
    std::vector<uint32_t> dev = out.readVector<uint32_t>(capacity + 1);
    ASSERT_EQ(dev[0], host.size()) << "probe and host list different field counts";
    for (size_t i = 0; i < host.size(); ++i) EXPECT_EQ(dev[1 + i], host[i].value) << host[i].what;
}

}  // namespace kettle
