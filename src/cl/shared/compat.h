// Lets the structs in this folder compile as both OpenCL C and host C++ with identical layouts.
// Host side: 16-byte aligned float4/uint4 stand-ins, uint. Device side: the built-in types.
#ifndef KETTLE_SHARED_COMPAT_H
#define KETTLE_SHARED_COMPAT_H

#ifdef __OPENCL_C_VERSION__
#define KETTLE_DEVICE 1
#else
#include <cstdint>
namespace kettle::dev {
typedef uint32_t uint;
struct alignas(8) float2 {
    float x, y;
};
struct alignas(16) float4 {
    float x, y, z, w;
};
struct alignas(16) uint4 {
    uint32_t x, y, z, w;
};
struct alignas(16) int4 {
    int32_t x, y, z, w;
};
}  // namespace kettle::dev
#endif

#endif
