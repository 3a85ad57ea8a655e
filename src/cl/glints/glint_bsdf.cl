// The glint material's BRDF: a conductor whose microfacet distribution is the footprint's P-NDF
// (glints/glint_ndf.cl), in the local shading frame (x along dp/du, as the normal map):
//   f(wo, wi) = F(wo.h) D(s) G2(wo, wi) / (4 cos_o cos_i),  s = (h.x, h.y)
//   pdf(wi)   = D(s) / E * h.z / (4 wo.h)
// F is the conductor's Fresnel; G2 the height-correlated Smith term of GGX with the material's
// alphas (a heuristic for the normal map's own shadowing: the P-NDF has no Smith function).
// D is a density over the projected disk, so it is already the solid-angle NDF of h (no extra
// cosine). Sampling draws (u, i) with density G_p(u) N(u; u_i, sigma_h^2) / E, exactly the
// mixture D is made of (by rejection against the lattice's bound W_max), then s from element i:
// the pdf is D(s) / E, E the P-NDF's total mass (1 to < 1e-3; glint_lattice_mass).
#ifndef KETTLE_GLINTS_GLINT_BSDF_CL
#define KETTLE_GLINTS_GLINT_BSDF_CL

#include "shared/types.h"
#include "common/math.cl"
#include "common/rng.cl"
#include "bsdf/microfacet.cl"
#include "bsdf/fresnel.cl"
#include "glints/glint_ndf.cl"

#define GLINT_SAMPLE_TRIES 16
// Lattice points per axis around a sampled position whose elements can be picked: +-4 texels
// (the nearest left out is 3.5 texels = 5 sigma_h away).
#define GLINT_PICK_WIDTH 9

// The map's half-vector coordinates of a local s. Seen from the back (entering false) the frame
// is (t, -b, -n) and the facing micro-normal of map normal (mx, my, mz) is (-mx, my, mz) there.
static inline float2 glint_map_s(float2 s, bool entering) { return entering ? s : (float2)(-s.x, s.y); }

static inline float glint_pdf_from_ndf(float d, float mass, float3 wo, float3 wm) {
    float cos_om = dot(wo, wm);
    return cos_om > 0.0f ? d / mass * wm.z / (4.0f * cos_om) : 0.0f;
}

static inline float3 glint_bsdf_eval(const Material* m, const GlintBuffers* g, const GlintQuery* q, float3 wo,
                                     float3 wi, bool entering, float* pdf) {
    *pdf = 0.0f;
    if (!(wo.z > 0.0f) || !(wi.z > 0.0f)) return (float3)(0.0f);
    float3 wm = wo + wi;
    float len2 = dot(wm, wm);
    if (!(len2 > 0.0f)) return (float3)(0.0f);
    wm *= rsqrt(len2);
    float d = glint_ndf_eval(g, q, glint_map_s(wm.xy, entering));
    if (!(d > 0.0f)) return (float3)(0.0f);
    *pdf = glint_pdf_from_ndf(d, q->mass, wo, wm);
    float3 f = fresnel_conductor(dot(wo, wm), m->eta.xyz, m->k.xyz);
    return f * (d * ggx_g(wo, wi, m->alpha_x, m->alpha_y) / (4.0f * wo.z * wi.z));
}

// Two standard normals from two uniforms (Box-Muller; u.x in [0, 1) so 1 - u.x > 0).
static inline float2 glint_gaussian2(float2 u) {
    float r = sqrt(-2.0f * log(1.0f - u.x));
    return r * unit_circle(u.y);
}

#define GLINT_PICK_HALF (GLINT_PICK_WIDTH / 2)

// Weights of the GLINT_PICK_WIDTH lattice points of one axis nearest to offset x in [0, 1)
// (point k at k - GLINT_PICK_HALF + 1/2): exp(-(x - u_k)^2 / (2 sigma_h^2)); returns their sum.
static inline float glint_axis_weights(float x, float* wts) {
    float sum = 0.0f;
    for (int k = 0; k < GLINT_PICK_WIDTH; ++k) {
        float d = x - ((float)(k - GLINT_PICK_HALF) + 0.5f);
        wts[k] = exp(-0.5f * d * d / (GLINT_SIGMA_H * GLINT_SIGMA_H));
        sum += wts[k];
    }
    return sum;
}

static inline int glint_axis_pick(const float* wts, float sum, float u) {
    float t = u * sum;
    for (int k = 0; k < GLINT_PICK_WIDTH - 1; ++k) {
        if (t < wts[k]) return k;
        t -= wts[k];
    }
    return GLINT_PICK_WIDTH - 1;
}

// An upper bound of W(u) = sum_i N(u; u_i, sigma_h^2 I) over u: its value at a lattice point,
// (sum_k exp(-k^2 / (2 sigma_h^2)))^2 / (2 pi sigma_h^2), with the first-term rounding margin.
static inline float glint_lattice_max(void) {
    float sum = 0.0f;
    for (int k = -GLINT_PICK_HALF; k <= GLINT_PICK_HALF; ++k)
        sum += exp(-0.5f * (float)(k * k) / (GLINT_SIGMA_H * GLINT_SIGMA_H));
    return 1.0001f * sum * sum / (2.0f * PI_F * GLINT_SIGMA_H * GLINT_SIGMA_H);
}

// wi from wo: returns false when the draw leaves the disk or the hemisphere. `u` and `uc` seed a
// private stream (the rejection loop needs a varying count of numbers).
static inline bool glint_bsdf_sample(const Material* m, const GlintBuffers* g, const GlintQuery* q, float3 wo,
                                     bool entering, float uc, float2 u, float3* wi, float* pdf, float3* weight) {
    if (!q->valid || !(wo.z > 0.0f)) return false;
    // Keyed by a hash of the three: float bits are too regular to key pcg4d directly (the
    // sampler's chi-square failed for one dimension layout).
    uint4 key = rng_pcg4d((uint4)(as_uint(u.x), as_uint(u.y), as_uint(uc), 0x9e3779b9u));
    Rng rng = rng_make(key.x, key.y, key.z);
    // Footprint's Cholesky factor (Sigma_p is SPD after the footprint's floor; PSD works too).
    float w01 = q->sigma_p.y * q->sigma_p.y;
    float det_p = fmax(fma(q->sigma_p.x, q->sigma_p.z, -w01) + fma(-q->sigma_p.y, q->sigma_p.y, w01), 0.0f);
    float4 lp = glint_cholesky(q->sigma_p.x, q->sigma_p.y, q->sigma_p.z, det_p);
    float2 s = (float2)(2.0f);
    const float lattice_max = glint_lattice_max();
    for (int t = 0; t < GLINT_SAMPLE_TRIES; ++t) {
        float2 z = glint_gaussian2(rng_next2(&rng));
        float2 off = q->frac + (float2)(lp.x * z.x, lp.y * z.x + lp.z * z.y);  // u - base
        float2 cell = floor(off);
        float2 x = off - cell;  // in [0, 1)
        float wx[GLINT_PICK_WIDTH], wy[GLINT_PICK_WIDTH];
        float sx = glint_axis_weights(x.x, wx), sy = glint_axis_weights(x.y, wy);
        float lattice = sx * sy / (2.0f * PI_F * GLINT_SIGMA_H * GLINT_SIGMA_H);  // W(u)
        if (rng_next(&rng) * lattice_max >= lattice) continue;
        int kx = glint_axis_pick(wx, sx, rng_next(&rng)), ky = glint_axis_pick(wy, sy, rng_next(&rng));
        // The element, wrapped into the map, and u - u_i.
        __global const GlintMap* map = &g->maps[q->map];
        int ex = q->base.x + (int)cell.x + kx - GLINT_PICK_HALF, ey = q->base.y + (int)cell.y + ky - GLINT_PICK_HALF;
        int mx = ex % (int)map->width, my = ey % (int)map->height;
        if (mx < 0) mx += (int)map->width;
        if (my < 0) my += (int)map->height;
        uint i = map->element_offset + (uint)my * map->width + (uint)mx;
        float2 du = x - ((float2)((float)(kx - GLINT_PICK_HALF), (float)(ky - GLINT_PICK_HALF)) + 0.5f);
        float2 n = g->normals[i];
        float4 j = g->jacobians[i];
        float2 zs = glint_gaussian2(rng_next2(&rng));
        s = n + (float2)(j.x * du.x + j.y * du.y, j.z * du.x + j.w * du.y) + q->sigma_r * zs;
        break;
    }
    float2 s_map = s;  // the map's coordinates; s from here on the local frame's
    s = glint_map_s(s, entering);
    float s2 = dot(s, s);
    if (!(s2 < 1.0f)) return false;
    float3 wm = (float3)(s, sqrt(1.0f - s2));
    float cos_om = dot(wo, wm);
    if (!(cos_om > 0.0f)) return false;
    float3 w = 2.0f * cos_om * wm - wo;
    if (!(w.z > 0.0f)) return false;
    float d = glint_ndf_eval(g, q, s_map);
    float p = glint_pdf_from_ndf(d, q->mass, wo, wm);
    if (!(p > 0.0f)) return false;
    *wi = w;
    *pdf = p;
    // f cos_i / pdf = F G2 (wo.h) E / (cos_o h.z): D cancels.
    *weight = fresnel_conductor(cos_om, m->eta.xyz, m->k.xyz) *
              (ggx_g(wo, w, m->alpha_x, m->alpha_y) * cos_om * q->mass / (wo.z * wm.z));
    return true;
}

#endif
