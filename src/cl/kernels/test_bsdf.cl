// For tests: BSDF sampling and evaluation in bulk, in the local shading frame, so the host can
// hold samplers against their pdfs (chi-square), weights against f cos / pdf, and check
// reciprocity, non-negativity and the white-furnace albedo.
#ifdef KETTLE_HAS_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif
#include "shared/types.h"
#include "common/kernel.h"
#include "common/rng.cl"
#include "bsdf/bsdf.cl"

// out[3i] = (wi, pdf), out[3i+1] = (weight, ok ? 1 : 0),
// out[3i+2] = (eta, is_transmission, is_delta, bsdf_is_delta(m)); one (uc, u) triple per work item.
KETTLE_KERNEL void test_bsdf_sample(__global const Material* material, float4 wo, uint entering, uint seed, __global float4* out,
                               uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    const Material mat = *material;  // the BSDF takes private materials (textures resolve into them)
    const Material* m = &mat;
    const BsdfContext ctx = bsdf_context_none();
    Rng rng = rng_make(i, 0u, seed);
    float uc = rng_next(&rng);
    float2 u = rng_next2(&rng);
    BsdfSample s;
    bool ok = bsdf_sample(&ctx, m, wo.xyz, entering != 0u, uc, u, &s);
    out[3 * i] = ok ? (float4)(s.wi, s.pdf) : (float4)(0.0f);
    out[3 * i + 1] = ok ? (float4)(s.weight, 1.0f) : (float4)(0.0f);
    out[3 * i + 2] = ok ? (float4)(s.eta, s.is_transmission ? 1.0f : 0.0f, s.is_delta ? 1.0f : 0.0f,
                                   bsdf_is_delta(m) ? 1.0f : 0.0f)
                        : (float4)(0.0f);
}

// dirs[2i] = (wo, entering ? 1 : 0), dirs[2i+1] = wi; out[i] = (f, pdf).
KETTLE_KERNEL void test_bsdf_eval(__global const Material* material, __global const float4* dirs, __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    const Material mat = *material;  // the BSDF takes private materials (textures resolve into them)
    const Material* m = &mat;
    const BsdfContext ctx = bsdf_context_none();
    float pdf;
    float4 wo = dirs[2 * i];
    float3 f = bsdf_eval(&ctx, m, wo.xyz, dirs[2 * i + 1].xyz, wo.w != 0.0f, &pdf);
    out[i] = (float4)(f, pdf);
}

// One wo for many wi (pdf grids): out[i] = (f(wo, wi[i]), pdf).
KETTLE_KERNEL void test_bsdf_eval_wo(__global const Material* material, float4 wo, uint entering, __global const float4* wi,
                                __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    const Material mat = *material;  // the BSDF takes private materials (textures resolve into them)
    const Material* m = &mat;
    const BsdfContext ctx = bsdf_context_none();
    float pdf;
    float3 f = bsdf_eval(&ctx, m, wo.xyz, wi[i].xyz, entering != 0u, &pdf);
    out[i] = (float4)(f, pdf);
}

// White furnace: each work item draws per_item samples and sums the x channel of their weights.
// Energy counts a transmitted weight times eta^2 (undoing the radiance factor 1 / eta^2).
// out[2i] = (sum reflected weight, sum transmitted weight, sum transmitted weight * eta^2,
//            sum energy^2), out[2i+1] = (transmitted count, failed count, 0, 0).
KETTLE_KERNEL void test_bsdf_albedo(__global const Material* material, float4 wo, uint entering, uint seed, uint per_item,
                               __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    const Material mat = *material;  // the BSDF takes private materials (textures resolve into them)
    const Material* m = &mat;
    const BsdfContext ctx = bsdf_context_none();
    float sum_r = 0.0f, sum_t = 0.0f, sum_te = 0.0f, sum_e2 = 0.0f, n_t = 0.0f, n_fail = 0.0f;
    for (uint j = 0; j < per_item; ++j) {
        Rng rng = rng_make(i, j, seed);
        float uc = rng_next(&rng);
        float2 u = rng_next2(&rng);
        BsdfSample s;
        if (!bsdf_sample(&ctx, m, wo.xyz, entering != 0u, uc, u, &s)) { n_fail += 1.0f; continue; }
        float w = s.weight.x, e = w;
        if (s.is_transmission) {
            e = w * s.eta * s.eta;
            sum_t += w;
            sum_te += e;
            n_t += 1.0f;
        } else {
            sum_r += w;
        }
        sum_e2 += e * e;
    }
    out[2 * i] = (float4)(sum_r, sum_t, sum_te, sum_e2);
    out[2 * i + 1] = (float4)(n_t, n_fail, 0.0f, 0.0f);
}
