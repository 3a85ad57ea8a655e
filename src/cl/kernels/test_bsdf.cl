// For tests: BSDF sampling and evaluation in bulk, in the local shading frame, so the host can
// hold samplers against their pdfs (chi-square), weights against f cos / pdf, and check
// reciprocity and non-negativity.
#ifdef KETTLE_HAS_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif
#include "shared/types.h"
#include "common/rng.cl"
#include "bsdf/bsdf.cl"

// out[2i] = (wi, pdf), out[2i+1] = (weight, ok ? 1 : 0); one random pair per work item.
__kernel void test_bsdf_sample(__global const Material* m, float4 wo, uint seed, __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    Rng rng = rng_make(i, 0u, seed);
    BsdfSample s;
    bool ok = bsdf_sample(m, wo.xyz, rng_next2(&rng), &s);
    out[2 * i] = ok ? (float4)(s.wi, s.pdf) : (float4)(0.0f);
    out[2 * i + 1] = ok ? (float4)(s.weight, 1.0f) : (float4)(0.0f);
}

// dirs[2i] = wo, dirs[2i+1] = wi; out[i] = (f, pdf).
__kernel void test_bsdf_eval(__global const Material* m, __global const float4* dirs, __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    float pdf;
    float3 f = bsdf_eval(m, dirs[2 * i].xyz, dirs[2 * i + 1].xyz, &pdf);
    out[i] = (float4)(f, pdf);
}
