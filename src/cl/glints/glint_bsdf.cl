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

// The half vector of (wo, wi), false where f = 0 (either below the surface, or opposite).
static inline bool glint_half_vector(float3 wo, float3 wi, float3* wm) {
    if (!(wo.z > 0.0f) || !(wi.z > 0.0f)) return false;
    float3 h = wo + wi;
    float len2 = dot(h, h);
    if (!(len2 > 0.0f)) return false;
    *wm = h * rsqrt(len2);
    return true;
}

// f and pdf at wi from wi's half vector wm and D there.
static inline float3 glint_bsdf_from_ndf(const Material* m, const GlintQuery* q, float3 wo, float3 wi, float3 wm,
                                         float d, float* pdf) {
    *pdf = 0.0f;
    if (!(d > 0.0f)) return (float3)(0.0f);
    *pdf = glint_pdf_from_ndf(d, q->mass, wo, wm);
    float3 f = fresnel_conductor(dot(wo, wm), m->eta.xyz, m->k.xyz);
    return f * (d * ggx_g(wo, wi, m->alpha_x, m->alpha_y) / (4.0f * wo.z * wi.z));
}

static inline float3 glint_bsdf_eval(const Material* m, const GlintBuffers* g, const GlintQuery* q, float3 wo,
                                     float3 wi, bool entering, float* pdf) {
    *pdf = 0.0f;
    float3 wm;
    if (!glint_half_vector(wo, wi, &wm)) return (float3)(0.0f);
    float d = glint_ndf_eval(g, q, glint_map_s(wm.xy, entering));
    return glint_bsdf_from_ndf(m, q, wo, wi, wm, d, pdf);
}

// Two standard normals from two uniforms (Box-Muller; u.x in [0, 1) so 1 - u.x > 0).
static inline float2 glint_gaussian2(float2 u) {
    float r = sqrt(-2.0f * log_fast(1.0f - u.x));
    return r * unit_circle(u.y);
}

#define GLINT_PICK_HALF (GLINT_PICK_WIDTH / 2)

// Weights of the GLINT_PICK_WIDTH lattice points of one axis nearest to offset x in [0, 1)
// (point k at k - GLINT_PICK_HALF + 1/2): exp(-d_k^2 / (2 sigma_h^2)), d_k = x - u_k; returns
// their sum. Two exp and a recurrence (d_k steps by -1: w_k+1 = w_k g_k, g_k+1 = g_k
// exp(-1 / sigma_h^2)), not one exp per point (they were 1/8 of a glint render's time). The
// recurrence's rounding moves each weight by up to ~4e-6 of itself, and the sampled density with
// it: far below the sampler's other approximations (and inside glint_lattice_max's margin).
static inline float glint_axis_weights(float x, float* wts) {
    const float inv_h2 = 1.0f / (GLINT_SIGMA_H * GLINT_SIGMA_H);
    float d = x + ((float)GLINT_PICK_HALF - 0.5f);  // d_0
    float w = exp(-0.5f * d * d * inv_h2), g = exp((d - 0.5f) * inv_h2);
    const float step = exp(-inv_h2);
    float sum = 0.0f;
    for (int k = 0; k < GLINT_PICK_WIDTH; ++k) {
        wts[k] = w;
        sum += w;
        w *= g;
        g *= step;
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
// (sum_k exp(-k^2 / (2 sigma_h^2)))^2 / (2 pi sigma_h^2) (the axis weights at x = 1/2), with a
// margin for the weights' rounding.
static inline float glint_lattice_max(void) {
    float wts[GLINT_PICK_WIDTH];
    float sum = glint_axis_weights(0.5f, wts);
    return 1.0001f * sum * sum / (2.0f * PI_F * GLINT_SIGMA_H * GLINT_SIGMA_H);
}

// A half vector drawn from the query's mixture, in the map's coordinates: (2, 2), outside the
// disk, when every try was rejected. `u` and `uc` seed a private stream (the rejection loop
// needs a varying count of numbers).
static inline float2 glint_sample_map_s(const GlintBuffers* g, const GlintQuery* q, float uc, float2 u) {
    // Keyed by a hash of the three: float bits are too regular to key pcg4d directly (the
    // sampler's chi-square failed for one dimension layout).
    uint4 key = rng_pcg4d((uint4)(as_uint(u.x), as_uint(u.y), as_uint(uc), 0x9e3779b9u));
    Rng rng = rng_make(key.x, key.y, key.z);
    // Footprint's Cholesky factor (Sigma_p is SPD after the footprint's floor; PSD works too).
    float w01 = q->sigma_p.y * q->sigma_p.y;
    float det_p = fmax(fma(q->sigma_p.x, q->sigma_p.z, -w01) + fma(-q->sigma_p.y, q->sigma_p.y, w01), 0.0f);
    float4 lp = glint_cholesky(q->sigma_p.x, q->sigma_p.y, q->sigma_p.z, det_p);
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
        float2 s = n + (float2)(j.x * du.x + j.y * du.y, j.z * du.x + j.w * du.y) + q->sigma_r * zs;
        if (q->curved) {  // the centre's frame adds K (u - u_p); back to the hit's frame
            float2 o = off - q->frac;
            s += (float2)(q->curv.x * o.x + q->curv.y * o.y, q->curv.z * o.x + q->curv.w * o.y) - q->s_shift;
        }
        return s;
    }
    return (float2)(2.0f);
}

// The direction of a drawn half vector s_map: false where it leaves the disk or either hemisphere.
static inline bool glint_sampled_direction(float2 s_map, float3 wo, bool entering, float3* wm, float3* wi) {
    float2 s = glint_map_s(s_map, entering);  // the local frame's
    float s2 = dot(s, s);
    if (!(s2 < 1.0f)) return false;
    *wm = (float3)(s, sqrt(1.0f - s2));
    float cos_om = dot(wo, *wm);
    if (!(cos_om > 0.0f)) return false;
    *wi = 2.0f * cos_om * *wm - wo;
    return wi->z > 0.0f;
}

// The sample's pdf from D at its half vector (with_pdf; else pdf = 0 and d unused), and its
// weight f cos_i / pdf = F G2 (wo.h) E / (cos_o h.z), in which D cancels.
static inline bool glint_sample_finish(const Material* m, const GlintQuery* q, float3 wo, float3 wm, float3 w,
                                       bool with_pdf, float d, float3* wi, float* pdf, float3* weight) {
    float p = with_pdf ? glint_pdf_from_ndf(d, q->mass, wo, wm) : 0.0f;
    if (with_pdf && !(p > 0.0f)) return false;
    float cos_om = dot(wo, wm);
    *wi = w;
    *pdf = p;
    *weight = fresnel_conductor(cos_om, m->eta.xyz, m->k.xyz) *
              (ggx_g(wo, w, m->alpha_x, m->alpha_y) * cos_om * q->mass / (wo.z * wm.z));
    return true;
}

// wi from wo: returns false when the draw leaves the disk or the hemisphere. Without with_pdf
// the pdf is left 0 and D not evaluated: the weight does not need it, and a draw where the
// truncated D is 0 (beyond its windows) is kept, as the sampler's own density has it.
static inline bool glint_bsdf_sample(const Material* m, const GlintBuffers* g, const GlintQuery* q, float3 wo,
                                     bool entering, bool with_pdf, float uc, float2 u, float3* wi, float* pdf,
                                     float3* weight) {
    if (!q->valid || !(wo.z > 0.0f)) return false;
    float2 s_map = glint_sample_map_s(g, q, uc, u);
    float3 wm, w;
    if (!glint_sampled_direction(s_map, wo, entering, &wm, &w)) return false;
    float d = with_pdf ? glint_ndf_eval(g, q, s_map) : 0.0f;
    return glint_sample_finish(m, q, wo, wm, w, with_pdf, d, wi, pdf, weight);
}

// glint_bsdf_eval at wi_eval (f and *pdf_eval) and glint_bsdf_sample
// from (uc, u) of one query, with both values of D from one walk over the window's elements
// (glint_ndf_eval_pair): the same results as the two calls, at about 60% of their cost. The
// renderer's next-event estimate and BSDF sample of a hit share a query wherever the light's
// footprint is the hit's own (every light but point and distant ones in GLINT_FOOTPRINT_PIXEL).
static inline float3 glint_bsdf_eval_and_sample(const Material* m, const GlintBuffers* g, const GlintQuery* q,
                                                float3 wo, bool entering, float3 wi_eval, float* pdf_eval,
                                                bool with_pdf, float uc, float2 u, bool* sampled, float3* wi,
                                                float* pdf, float3* weight) {
    *pdf_eval = 0.0f;
    *sampled = false;
    if (!q->valid || !(wo.z > 0.0f)) return (float3)(0.0f);
    float3 wm_e = (float3)(0.0f);
    bool eval = glint_half_vector(wo, wi_eval, &wm_e);
    float2 s_map = glint_sample_map_s(g, q, uc, u);
    float3 wm_s, w;
    bool sample = glint_sampled_direction(s_map, wo, entering, &wm_s, &w);
    if (!eval && !sample) return (float3)(0.0f);
    // Both sums of the pair are exact (each its own walk's); without a sample to evaluate, the
    // evaluated half vector walks alone.
    bool eval_s = sample && with_pdf;
    float2 d = eval ? glint_ndf_eval_pair(g, q, glint_map_s(wm_e.xy, entering), s_map, eval_s)
                    : (float2)(0.0f, eval_s ? glint_ndf_eval(g, q, s_map) : 0.0f);
    if (sample) *sampled = glint_sample_finish(m, q, wo, wm_s, w, with_pdf, d.y, wi, pdf, weight);
    return eval ? glint_bsdf_from_ndf(m, q, wo, wi_eval, wm_e, d.x, pdf_eval) : (float3)(0.0f);
}

#endif
