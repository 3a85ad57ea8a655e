// For `kettle bench-glints` (src/host/bench/bench_glints.cpp): the glint P-NDF query
// (glints/glint_ndf.cl) many queries per launch for timing, work counters, and a NAIVE float form
// of the element term for contrast: C_i = sigma_r^2 I + J Sigma_u J^T formed explicitly,
// det C = C00 C11 - C01^2 and v^T C^-1 v from the explicit inverse (what quadratic-coefficient
// accumulation, as in the authors' released code, amounts to). The naive form and the counters
// walk every element of the query's window (no pyramid): bench-only loops, not the renderer's;
// the counters evaluate the renderer's terms through glint_row_terms.
//
// Query records as in kernels/test_glints.cl: base = (base.x, base.y, map, prune),
// r0 = (frac.x, frac.y, sigma_r, 0), r1 = Sigma_p (s00, s01, s11, 0) in texel^2; flat (no curvature).
#include "shared/types.h"
#include "common/kernel.h"
#include "glints/glint_ndf.cl"

// The renderer's query, one per work item: out[i] = D(s[i]).
KETTLE_KERNEL void bench_glint_ndf(GLINT_BUFFER_PARAMS, __global const int4* bases, __global const float4* recs,
                                   __global const float2* s, __global float* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    GlintBuffers g = glint_buffers_make(maps, normals, jacobians, bounds);
    GlintQuery q = glint_query_from_record(bases[i], recs[2 * i], recs[2 * i + 1], (float4)(0.0f));
    out[i] = glint_ndf_eval(&g, &q, s[i]);
}

// Sigma_u = sigma_h^2 S^-1 Sigma_p as a plain matrix product (00, 01, 11), the naive way.
static inline float4 bench_naive_sigma_u(const GlintQuery* q) {
    const float h2 = GLINT_SIGMA_H * GLINT_SIGMA_H;
    float4 a = q->s_inv, p = q->sigma_p;
    float u00 = h2 * (a.x * p.x + a.y * p.y);
    float u01 = h2 * (a.x * p.y + a.y * p.z);
    float u11 = h2 * (a.y * p.y + a.z * p.z);
    return (float4)(u00, u01, u11, 0.0f);
}

// The naive element term, a_i w_i N(s; m_i, C_i) without q->norm (glint_row_terms' lanes, naively).
static inline float bench_naive_term(const GlintQuery* q, float4 su, float2 n, float4 j, float2 d, float2 s) {
    float qs = q->s_inv.x * d.x * d.x + 2.0f * q->s_inv.y * d.x * d.y + q->s_inv.z * d.y * d.y;
    float2 kd = (float2)(q->k.x * d.x + q->k.y * d.y, q->k.y * d.x + q->k.z * d.y);
    float2 m = n + (float2)(j.x * kd.x + j.y * kd.y, j.z * kd.x + j.w * kd.y);
    float2 v = s - m;
    // A = J Sigma_u, C = sigma_r^2 I + A J^T.
    float a00 = j.x * su.x + j.y * su.y, a01 = j.x * su.y + j.y * su.z;
    float a10 = j.z * su.x + j.w * su.y, a11 = j.z * su.y + j.w * su.z;
    float sr2 = q->sigma_r * q->sigma_r;
    float c00 = sr2 + a00 * j.x + a01 * j.y;
    float c01 = a00 * j.z + a01 * j.w;
    float c11 = sr2 + a10 * j.z + a11 * j.w;
    float det = c00 * c11 - c01 * c01;
    float i00 = c11 / det, i01 = -c01 / det, i11 = c00 / det;
    float qn = i00 * v.x * v.x + 2.0f * i01 * v.x * v.y + i11 * v.y * v.y;
    return exp(-0.5f * (qs + qn)) * rsqrt(det);
}

// Sum of the naive term over every element of the query's window, tile by tile (the map wraps).
// absolute: offsets u_p - u_i from float absolute positions (as code that keeps u in one float
// does) instead of exact integer texel offsets plus the fraction.
static inline float bench_naive_sum(const GlintBuffers* g, const GlintQuery* q, float2 s, bool absolute) {
    if (!q->valid || !(dot(s, s) < 1.0f)) return 0.0f;
    __global const GlintMap* map = &g->maps[q->map];
    const int w = (int)map->width, h = (int)map->height;
    __global const float2* normals = g->normals + map->element_offset;
    __global const float4* jacobians = g->jacobians + map->element_offset;
    const float4 su = bench_naive_sigma_u(q);
    const float2 up = (float2)((float)q->base.x + q->frac.x, (float)q->base.y + q->frac.y);
    float sum = 0.0f;
    int ty0 = glint_floor_div(q->lo.y, h), ty1 = glint_floor_div(q->hi.y, h);
    int tx0 = glint_floor_div(q->lo.x, w), tx1 = glint_floor_div(q->hi.x, w);
    for (int ty = ty0; ty <= ty1; ++ty)
        for (int tx = tx0; tx <= tx1; ++tx) {
            int x0 = max(q->lo.x - tx * w, 0), x1 = min(q->hi.x - tx * w, w - 1);
            int y0 = max(q->lo.y - ty * h, 0), y1 = min(q->hi.y - ty * h, h - 1);
            int2 shift = q->base - (int2)(tx * w, ty * h);
            for (int y = y0; y <= y1; ++y)
                for (int x = x0; x <= x1; ++x) {
                    uint i = (uint)y * (uint)w + (uint)x;
                    float2 d = (float2)((float)(shift.x - x), (float)(shift.y - y)) + (q->frac - 0.5f);
                    if (absolute)
                        d = up - (float2)((float)(x + tx * w) + 0.5f, (float)(y + ty * h) + 0.5f);
                    sum += bench_naive_term(q, su, normals[i], jacobians[i], d, s);
                }
        }
    return sum;
}

// The naive form over the whole window: out[i] = D(s[i]). absolute != 0: float absolute positions.
KETTLE_KERNEL void bench_glint_naive(GLINT_BUFFER_PARAMS, __global const int4* bases, __global const float4* recs,
                                     __global const float2* s, uint absolute, __global float* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    GlintBuffers g = glint_buffers_make(maps, normals, jacobians, bounds);
    GlintQuery q = glint_query_from_record(bases[i], recs[2 * i], recs[2 * i + 1], (float4)(0.0f));
    out[i] = bench_naive_sum(&g, &q, s[i], absolute != 0u) * q.norm;
}

// The element box test of glint_row_terms (a mirror, for counting only: an element passes when
// its normals within GLINT_PRUNE_SIGMAS spatial deviations, widened by tol, can reach s).
static inline bool bench_reaches(float2 n, float4 j, float2 s, float tol) {
    const float reach = GLINT_PRUNE_SIGMAS * GLINT_SIGMA_H;
    return fabs(s.x - n.x) <= reach * (fabs(j.x) + fabs(j.y)) + tol &&
           fabs(s.y - n.y) <= reach * (fabs(j.z) + fabs(j.w)) + tol;
}

// Work of one query over its window (the pyramid only skips blocks none of whose elements pass
// the box test, so these are the counts of glint_ndf_eval): out[i] = (window elements, elements
// passing the box test, lanes computed = 4 x leaf rows with at least one passing element,
// elements whose term is >= `fraction` of D). Saturates at 2^32 - 1.
KETTLE_KERNEL void bench_glint_count(GLINT_BUFFER_PARAMS, __global const int4* bases, __global const float4* recs,
                                     __global const float2* s, float fraction, __global uint4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    GlintBuffers g = glint_buffers_make(maps, normals, jacobians, bounds);
    GlintQuery q = glint_query_from_record(bases[i], recs[2 * i], recs[2 * i + 1], (float4)(0.0f));
    const float2 sv = s[i];
    float window = (float)(q.hi.x - q.lo.x + 1) * (float)(q.hi.y - q.lo.y + 1);
    uint reaching = 0u, lanes = 0u, above = 0u;
    if (q.valid && dot(sv, sv) < 1.0f) {
        __global const GlintMap* map = &g.maps[q.map];
        const int w = (int)map->width, h = (int)map->height;
        const float tol = GLINT_PRUNE_SIGMAS * q.sigma_r;
        __global const float2* nrm = g.normals + map->element_offset;
        __global const float4* jac = g.jacobians + map->element_offset;
        int ty0 = glint_floor_div(q.lo.y, h), ty1 = glint_floor_div(q.hi.y, h);
        int tx0 = glint_floor_div(q.lo.x, w), tx1 = glint_floor_div(q.hi.x, w);
        // Pass 0: D (before q.norm) and the counts; pass 1: the elements above fraction D.
        float sum = 0.0f;
        for (int pass = 0; pass < 2; ++pass)
            for (int ty = ty0; ty <= ty1; ++ty)
                for (int tx = tx0; tx <= tx1; ++tx) {
                    int x0 = max(q.lo.x - tx * w, 0), x1 = min(q.hi.x - tx * w, w - 1);
                    int y0 = max(q.lo.y - ty * h, 0), y1 = min(q.hi.y - ty * h, h - 1);
                    int2 shift = q.base - (int2)(tx * w, ty * h);
                    for (int y = y0; y <= y1; ++y)
                        for (int x4 = (x0 / GLINT_LEAF_SIZE) * GLINT_LEAF_SIZE; x4 <= x1; x4 += GLINT_LEAF_SIZE) {
                            int ex0 = max(x4, x0), ex1 = min(x4 + GLINT_LEAF_SIZE - 1, x1);
                            if (pass == 0) {
                                uint n = 0u;
                                for (int x = ex0; x <= ex1; ++x) {
                                    uint k = (uint)y * (uint)w + (uint)x;
                                    n += bench_reaches(nrm[k], jac[k], sv, tol) ? 1u : 0u;
                                }
                                reaching += n;
                                lanes += n > 0u ? (uint)GLINT_LEAF_SIZE : 0u;
                                sum += glint_row_terms(&q, nrm, jac, w, y, x4, ex0, ex1, shift, sv, tol);
                            } else {
                                for (int x = ex0; x <= ex1; ++x)
                                    if (glint_row_terms(&q, nrm, jac, w, y, x4, x, x, shift, sv, tol) >= fraction * sum && sum > 0.0f)
                                        ++above;
                            }
                        }
                }
    }
    out[i] = (uint4)(q.valid ? (uint)fmin(window, 4294967295.0f) : 0u, reaching, lanes, above);
}
