// The materials' BSDFs, in the local shading frame with wo.z > 0 (the caller flips the frame to
// the side wo is on, so every BSDF responds from both sides, as in pbrt-v4).
//
// Interface
//   bsdf_eval(ctx, m, wo, wi, entering, &pdf): f (no cosine) and the solid-angle pdf bsdf_sample
//     would have had for wi. wi.z > 0 is a reflection, wi.z < 0 a transmission (dielectric only).
//   bsdf_sample(ctx, m, wo, entering, uc, u, &s): one direction from the 1D number uc (lobe
//     choice) and the 2D number u (direction within the lobe).
//   bsdf_eval_and_sample: both of them in one call (a glint material shares their P-NDF walk).
//   ctx: what a BSDF may need beyond the material and the directions: the glint buffers and,
//     for a glint material, the hit's P-NDF query (footprint and position; bsdf_context_glint).
//   entering: wo is on the side the geometric normal points to (the outside). Only dielectrics
//     use it: the relative IOR of a crossing is eta.x when entering, 1 / eta.x when leaving.
//   An unknown material type is an error, not a fallback: eval returns NaN (the render counts
//     and reports non-finite samples) and sample fails.
//   We trace radiance: a transmitted f (and so the weight) includes the non-symmetric factor
//   1 / eta^2, eta = BsdfSample.eta = n(wi side) / n(wo side). Reflection: f(wo, wi) = f(wi, wo);
//   transmission: f(wo, wi) / n(wo side)^2 = f(wi, wo) / n(wi side)^2.
#ifndef KETTLE_BSDF_CL
#define KETTLE_BSDF_CL

#include "shared/types.h"
#include "common/math.cl"
#include "bsdf/microfacet.cl"
#include "bsdf/fresnel.cl"
#include "bsdf/dielectric.cl"
#include "glints/glint_ndf.cl"
#include "glints/glint_bsdf.cl"

typedef struct {
    float3 wi;            // sampled direction (local); wi.z < 0 exactly when is_transmission
    float3 weight;        // f |cos wi| / pdf, radiance (transmission: includes 1 / eta^2)
    float pdf;            // solid angle; for delta lobes the discrete probability of the lobe
    float eta;            // relative IOR crossed, n(wi side) / n(wo side); 1 when not transmitted
    bool is_delta;
    bool is_transmission; // wi is on the other side of the surface
} BsdfSample;

typedef struct {
    GlintBuffers glints;
    GlintQuery glint;     // MATERIAL_GLINT: the hit's P-NDF query
    bool pdf_used;        // false: nobody reads BsdfSample.pdf, and a sample may leave it 0 where
                          // it costs (the glint material: a P-NDF walk)
} BsdfContext;

// A context for materials that need nothing but themselves (tests of the other BSDFs).
static inline BsdfContext bsdf_context_none(void) {
    BsdfContext c;
    c.glints.maps = 0;
    c.glints.normals = 0;
    c.glints.jacobians = 0;
    c.glints.bounds = 0;
    c.glint.valid = 0u;
    c.pdf_used = true;
    return c;
}

// Relative IOR of a transmission from wo's side; a non-physical eta (<= 0, NaN) passes through.
static inline float dielectric_oriented_eta(const Material* m, bool entering) {
    float eta = m->eta.x;
    if (!(eta > 0.0f) || !isfinite(eta)) return 1.0f;
    return entering ? eta : 1.0f / eta;
}

static inline bool bsdf_is_delta(const Material* m) {
    switch (m->type) {
        case MATERIAL_INTERFACE: return true;
        case MATERIAL_DIELECTRIC: return dielectric_is_delta(dielectric_oriented_eta(m, true), m->alpha_x, m->alpha_y);
        case MATERIAL_CONDUCTOR: return ggx_is_smooth(m->alpha_x, m->alpha_y);
        default: return false;
    }
}

static inline float3 sample_cosine_hemisphere(float2 u) {
    float2 disk = sqrt(u.x) * unit_circle(u.y);
    return (float3)(disk.x, disk.y, safe_sqrt(1.0f - u.x));
}

static inline float3 conductor_eval(const Material* m, float3 wo, float3 wi, float* pdf) {
    float ax = m->alpha_x, ay = m->alpha_y;
    if (wi.z <= 0.0f || ggx_is_smooth(ax, ay)) return (float3)(0.0f);
    float3 wm = wo + wi;
    float len2 = dot(wm, wm);
    if (!(len2 > 0.0f)) return (float3)(0.0f);
    wm *= rsqrt(len2);
    float d = ggx_d(wm, ax, ay);
    float3 f = fresnel_conductor(dot(wo, wm), m->eta.xyz, m->k.xyz);
    *pdf = ggx_pdf_visible_normal(wo, wm, ax, ay) / (4.0f * dot(wo, wm));
    return f * (d * ggx_g(wo, wi, ax, ay) / (4.0f * wo.z * wi.z));
}

static inline float3 bsdf_eval(const BsdfContext* ctx, const Material* m, float3 wo, float3 wi, bool entering, float* pdf) {
    *pdf = 0.0f;
    if (!(wo.z > 0.0f)) return (float3)(0.0f);
    switch (m->type) {
        case MATERIAL_INTERFACE: return (float3)(0.0f);
        case MATERIAL_DIELECTRIC: {
            float eta = dielectric_oriented_eta(m, entering);
            if (dielectric_is_delta(eta, m->alpha_x, m->alpha_y)) return (float3)(0.0f);
            return (float3)(dielectric_eval_rough(wo, wi, eta, m->alpha_x, m->alpha_y, pdf));
        }
        case MATERIAL_DIFFUSE:
            if (wi.z <= 0.0f) return (float3)(0.0f);
            *pdf = wi.z * INV_PI_F;
            return m->reflectance.xyz * INV_PI_F;
        case MATERIAL_CONDUCTOR: return conductor_eval(m, wo, wi, pdf);
        case MATERIAL_GLINT: return glint_bsdf_eval(m, &ctx->glints, &ctx->glint, wo, wi, entering, pdf);
        default: return (float3)(NAN);
    }
}

static inline bool conductor_sample(const Material* m, float3 wo, float2 u, BsdfSample* s) {
    float ax = m->alpha_x, ay = m->alpha_y;
    if (ggx_is_smooth(ax, ay)) {
        s->wi = (float3)(-wo.x, -wo.y, wo.z);
        s->pdf = 1.0f;
        s->weight = fresnel_conductor(wo.z, m->eta.xyz, m->k.xyz);
        s->is_delta = true;
        return true;
    }
    float3 wm = ggx_sample_visible_normal(wo, u, ax, ay);
    float cos_om = dot(wo, wm);
    if (!(cos_om > 0.0f)) return false;
    float3 wi = 2.0f * cos_om * wm - wo;
    if (wi.z <= 0.0f) return false;
    s->wi = wi;
    s->pdf = ggx_pdf_visible_normal(wo, wm, ax, ay) / (4.0f * cos_om);
    // f cos / pdf reduces to F G / G1(wo) for visible-normal sampling.
    s->weight = fresnel_conductor(cos_om, m->eta.xyz, m->k.xyz) * (ggx_g(wo, wi, ax, ay) / ggx_g1(wo, ax, ay));
    s->is_delta = false;
    return s->pdf > 0.0f;
}

static inline bool dielectric_sample(const Material* m, float3 wo, bool entering, float uc, float2 u, BsdfSample* s) {
    float ax = m->alpha_x, ay = m->alpha_y;
    float eta = dielectric_oriented_eta(m, entering);
    float w;
    bool transmission;
    if (dielectric_is_delta(eta, ax, ay)) {
        dielectric_sample_smooth(wo, eta, uc, &s->wi, &s->pdf, &w, &transmission);
        s->is_delta = true;
    } else {
        if (!dielectric_sample_rough(wo, eta, ax, ay, uc, u, &s->wi, &s->pdf, &w, &transmission)) return false;
        s->is_delta = false;
    }
    s->weight = (float3)(w);
    s->is_transmission = transmission;
    s->eta = transmission ? eta : 1.0f;
    return true;
}

// What a sample is unless its lobe says otherwise: not delta, a reflection, no IOR crossed.
static inline void bsdf_sample_reset(BsdfSample* s) {
    s->eta = 1.0f;
    s->is_transmission = false;
    s->is_delta = false;
}

static inline bool bsdf_sample(const BsdfContext* ctx, const Material* m, float3 wo, bool entering, float uc, float2 u,
                               BsdfSample* s) {
    if (!(wo.z > 0.0f)) return false;
    bsdf_sample_reset(s);
    switch (m->type) {
        case MATERIAL_INTERFACE:
            s->wi = -wo;
            s->pdf = 1.0f;
            s->weight = (float3)(1.0f);
            s->is_delta = true;
            s->is_transmission = true;
            return true;
        case MATERIAL_DIFFUSE:
            s->wi = sample_cosine_hemisphere(u);
            if (s->wi.z <= 0.0f) return false;
            s->pdf = s->wi.z * INV_PI_F;
            s->weight = m->reflectance.xyz;  // (R/pi) cos / (cos/pi)
            return true;
        case MATERIAL_DIELECTRIC: return dielectric_sample(m, wo, entering, uc, u, s);
        case MATERIAL_CONDUCTOR: return conductor_sample(m, wo, u, s);
        case MATERIAL_GLINT:
            return glint_bsdf_sample(m, &ctx->glints, &ctx->glint, wo, entering, ctx->pdf_used, uc, u, &s->wi, &s->pdf,
                                     &s->weight);
        default: return false;
    }
}

// bsdf_eval at wi and bsdf_sample from (uc, u) in one call, with the results of the two: a glint
// material evaluates both of its P-NDF values in one walk over the query's elements.
static inline float3 bsdf_eval_and_sample(const BsdfContext* ctx, const Material* m, float3 wo, bool entering,
                                          float3 wi, float* pdf, float uc, float2 u, BsdfSample* s, bool* sampled) {
    if (m->type == MATERIAL_GLINT && wo.z > 0.0f) {
        bsdf_sample_reset(s);
        return glint_bsdf_eval_and_sample(m, &ctx->glints, &ctx->glint, wo, entering, wi, pdf, ctx->pdf_used, uc, u,
                                          sampled, &s->wi, &s->pdf, &s->weight);
    }
    float3 f = bsdf_eval(ctx, m, wo, wi, entering, pdf);
    *sampled = bsdf_sample(ctx, m, wo, entering, uc, u, s);
    return f;
}

#endif
