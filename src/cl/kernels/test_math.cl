// For tests: common/math.cl's fast elementary functions in bulk, so the host can hold them against
// double precision.
#include "shared/types.h"
#include "common/kernel.h"
#include "common/math.cl"

// out[i] = atan2_fast(in[i].x, in[i].y) (the environment map lookups').
KETTLE_KERNEL void test_atan2_fast(__global const float2* in, __global float* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    out[i] = atan2_fast(in[i].x, in[i].y);
}

// out[i] = log_fast(in[i]) (free-flight distances').
KETTLE_KERNEL void test_log_fast(__global const float* in, __global float* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    out[i] = log_fast(in[i]);
}
