// For tests and `kettle glint-ndf`: the glint P-NDF, footprint and BRDF in bulk, so the host can
// hold them against the double reference (src/host/reference/glint_reference.cpp), exact answers
// and the sampler's pdf (chi-square).
#ifdef KETTLE_HAS_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif
#include "shared/types.h"
#include "common/kernel.h"
#include "common/rng.cl"
#include "bsdf/bsdf.cl"
#include "glints/footprint.cl"

// One flat query per work item: bases[i], recs[2i], recs[2i+1]; s[i].xy. out[i] = (D, E, 0, 0).
KETTLE_KERNEL void test_glint_ndf(GLINT_BUFFER_PARAMS, __global const int4* bases, __global const float4* recs,
                                  __global const float2* s, __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    GlintBuffers g = glint_buffers_make(maps, normals, jacobians, bounds);
    GlintQuery q = glint_query_from_record(bases[i], recs[2 * i], recs[2 * i + 1], (float4)(0.0f));
    out[i] = (float4)(glint_ndf_eval(&g, &q, s[i]), q.mass, 0.0f, 0.0f);
}

// One query for all work items, many half vectors: out[i] = (D(s[i]), E, 0, 0).
KETTLE_KERNEL void test_glint_ndf_grid(GLINT_BUFFER_PARAMS, int4 base, float4 r0, float4 r1, float4 r2,
                                       __global const float2* s, __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    GlintBuffers g = glint_buffers_make(maps, normals, jacobians, bounds);
    GlintQuery q = glint_query_from_record(base, r0, r1, r2);
    out[i] = (float4)(glint_ndf_eval(&g, &q, s[i]), q.mass, 0.0f, 0.0f);
}

// The BSDF context of a glint hit with the query of a host record.
static inline BsdfContext test_glint_context(GlintBuffers g, int4 base, float4 r0, float4 r1, float4 r2) {
    BsdfContext ctx = bsdf_context_none();
    ctx.glints = g;
    ctx.glint = glint_query_from_record(base, r0, r1, r2);
    return ctx;
}

// A work item's numbers for bsdf_sample from (seed, i): (uc, u), uc drawn first.
static inline float3 test_sample_numbers(uint i, uint seed) {
    Rng rng = rng_make(i, 0u, seed);
    float uc = rng_next(&rng);
    return (float3)(uc, rng_next2(&rng));
}

// A BSDF sample as two records: (wi, pdf), (weight, ok); zeros when not ok.
static inline void test_store_sample(__global float4* o, bool ok, const BsdfSample* s) {
    o[0] = ok ? (float4)(s->wi, s->pdf) : (float4)(0.0f);
    o[1] = ok ? (float4)(s->weight, 1.0f) : (float4)(0.0f);
}

// BRDF samples of one query: out[2i] = (wi, pdf), out[2i+1] = (weight, ok).
KETTLE_KERNEL void test_glint_sample(GLINT_BUFFER_PARAMS, __global const Material* material, int4 base, float4 r0,
                                     float4 r1, float4 r2, float4 wo, uint seed, __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    BsdfContext ctx = test_glint_context(glint_buffers_make(maps, normals, jacobians, bounds), base, r0, r1, r2);
    const Material m = *material;
    float3 n = test_sample_numbers(i, seed);
    BsdfSample s;
    test_store_sample(&out[2 * i], bsdf_sample(&ctx, &m, wo.xyz, true, n.x, n.yz, &s), &s);
}

// BRDF of one query for pairs: dirs[2i] = wo, dirs[2i+1] = wi; out[i] = (f, pdf).
KETTLE_KERNEL void test_glint_eval(GLINT_BUFFER_PARAMS, __global const Material* material, int4 base, float4 r0,
                                   float4 r1, float4 r2, __global const float4* dirs, __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    BsdfContext ctx = test_glint_context(glint_buffers_make(maps, normals, jacobians, bounds), base, r0, r1, r2);
    const Material m = *material;
    float pdf;
    float3 f = bsdf_eval(&ctx, &m, dirs[2 * i].xyz, dirs[2 * i + 1].xyz, true, &pdf);
    out[i] = (float4)(f, pdf);
}

// A hit's next-event evaluation and BSDF sample, both ways the renderer takes them: wo = dirs[2i],
// wi = dirs[2i+1], numbers from (seed, i), seen from the back (entering false) for every third i.
// out[6i..6i+5]: bsdf_eval's (f, pdf) and bsdf_sample's (wi, pdf), (weight, ok), separately; then
// bsdf_eval_and_sample's, the same three; out[6 count + 3i..]: bsdf_eval_and_sample's without
// pdf_used, the same three.
KETTLE_KERNEL void test_glint_eval_and_sample(GLINT_BUFFER_PARAMS, __global const Material* material, int4 base,
                                              float4 r0, float4 r1, float4 r2, __global const float4* dirs, uint seed,
                                              __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    BsdfContext ctx = test_glint_context(glint_buffers_make(maps, normals, jacobians, bounds), base, r0, r1, r2);
    const Material m = *material;
    float3 n = test_sample_numbers(i, seed);
    float3 wo = dirs[2 * i].xyz, wi = dirs[2 * i + 1].xyz;
    bool entering = i % 3u != 0u;
    float pdf;
    BsdfSample s;
    float3 f = bsdf_eval(&ctx, &m, wo, wi, entering, &pdf);
    out[6 * i] = (float4)(f, pdf);
    test_store_sample(&out[6 * i + 1], bsdf_sample(&ctx, &m, wo, entering, n.x, n.yz, &s), &s);
    for (int used = 1; used >= 0; --used) {
        ctx.pdf_used = used != 0;
        BsdfSample t;
        bool sampled;
        f = bsdf_eval_and_sample(&ctx, &m, wo, entering, wi, &pdf, n.x, n.yz, &t, &sampled);
        __global float4* o = used ? &out[6 * i + 3] : &out[6 * count + 3 * i];
        o[0] = (float4)(f, pdf);
        test_store_sample(&o[1], sampled, &t);
    }
}

// Footprints: in[i] = (du/dx, du/dy) in texels per pixel; out[i] = Sigma_p (s00, s01, s11, 0).
KETTLE_KERNEL void test_glint_footprint(__global const float4* in, float scale, uint mode, __global float4* out,
                                        uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    out[i] = glint_footprint(in[i].xy, in[i].zw, scale, mode);
}

// out[i] = (base.x, base.y as floats, frac.x, frac.y), out[count + i] = Sigma_p (NaN: invalid).
static void store_query(__global float4* out, uint i, uint count, GlintQuery q) {
    out[i] = (float4)((float)q.base.x, (float)q.base.y, q.frac.x, q.frac.y);
    out[count + i] = q.valid ? q.sigma_p : (float4)(NAN);
}

// Queries made from a hit's uv and differentials (the renderer's path): in[2i] = (uv, duv/dx),
// in[2i+1] = (duv/dy, sigma_r, 0); out as store_query.
KETTLE_KERNEL void test_glint_query_for_hit(__global const GlintMap* maps, __global const float4* in, float scale,
                                            __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    float4 a = in[2 * i], b = in[2 * i + 1];
    store_query(out, i, count, glint_query_for_hit(maps, 0u, a.xy, a.zw, b.xy, scale, GLINT_FOOTPRINT_FULL, b.z));
}

// A path's hit under the render's footprint rule: in[4i] = (uv, duv/dx), in[4i+1] = (duv/dy,
// film offset), in[4i+2] = (1: PIXEL's query for a camera hit's delta lights, 0: the path's query;
// sigma_r, 0, 0), in[4i+3] = the curvature per uv (PIXEL's); out as store_query, then
// out[2 count + i] = K per texel, out[3 count + i] = (shift, curv_tol); zeros when flat.
KETTLE_KERNEL void test_glint_query_for_path_hit(__global const RenderParams* prm, __global const GlintMap* maps,
                                                 __global const float4* in, __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    float4 a = in[4 * i], b = in[4 * i + 1], c = in[4 * i + 2];
    GlintQuery q = c.x != 0.0f ? glint_pixel_query(prm, maps, 0u, a.xy, a.zw, b.xy, b.zw, c.y, in[4 * i + 3])
                               : glint_query_for_path_hit(prm, maps, 0u, a.xy, a.zw, b.xy, c.y);
    store_query(out, i, count, q);
    out[2 * count + i] = q.curved ? q.curv : (float4)(0.0f);
    out[3 * count + i] = q.curved ? (float4)(q.s_shift, q.curv_tol) : (float4)(0.0f);
}
