#include "cl/layout.h"

#include "shared/layout_fields.h"

#include <cstddef>

namespace kettle {
using namespace kettle::dev;

// The shared structs must be multiples of 16 bytes so arrays of them match float4 alignment.
#define KETTLE_ASSERT_SIZE(T) static_assert(sizeof(T) % 16 == 0, #T " must be a multiple of 16 bytes");
#define KETTLE_ASSERT_NONE(T, m)
KETTLE_LAYOUT_FIELDS(KETTLE_ASSERT_SIZE, KETTLE_ASSERT_NONE)
static_assert(sizeof(BvhNode) == 128, "BvhNode is the 128-byte four-child layout");
static_assert(sizeof(Triangle) == 48 && sizeof(TriangleInfo) == 16 && sizeof(Vertex) == 32);
static_assert(sizeof(GlintMap) == 208 && sizeof(Medium) == 176);
static_assert(sizeof(Material) == 80 && sizeof(Light) == 80 && sizeof(TextureInfo) == 32);


std::vector<LayoutEntry> hostLayout() {
    std::vector<LayoutEntry> out;
#define KETTLE_HOST_SIZE(T) out.push_back({"sizeof(" #T ")", (uint32_t)sizeof(T)});
#define KETTLE_HOST_OFFSET(T, m) out.push_back({#T "." #m, (uint32_t)offsetof(T, m)});
    KETTLE_LAYOUT_FIELDS(KETTLE_HOST_SIZE, KETTLE_HOST_OFFSET)
    return out;
}

}  // namespace kettle
