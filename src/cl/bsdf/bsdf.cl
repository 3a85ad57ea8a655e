// The materials' BSDFs, in the local shading frame with wo.z > 0 (the caller flips the frame to
// the side wo is on, so every BSDF responds from both sides, as in pbrt-v4).
// bsdf_eval returns f (no cosine) and the solid-angle pdf bsdf_sample would have had.
#ifndef KETTLE_BSDF_CL
#define KETTLE_BSDF_CL

#include "shared/types.h"
#include "common/math.cl"
#include "bsdf/microfacet.cl"
#include "bsdf/fresnel.cl"

typedef struct {
    float3 wi;      // sampled direction (local)
    float3 weight;  // f |cos wi| / pdf
    float pdf;      // solid angle; for delta lobes the discrete probability (1)
    bool is_delta;
} BsdfSample;

inline bool bsdf_is_delta(__global const Material* m) {
    return m->type == MATERIAL_CONDUCTOR && ggx_is_smooth(m->alpha_x, m->alpha_y);
}

inline float3 sample_cosine_hemisphere(float2 u) {
    float r = sqrt(u.x), phi = 2.0f * PI_F * u.y;
    return (float3)(r * cos(phi), r * sin(phi), safe_sqrt(1.0f - u.x));
}

inline float3 bsdf_eval(__global const Material* m, float3 wo, float3 wi, float* pdf) {
    *pdf = 0.0f;
    if (wi.z <= 0.0f || wo.z <= 0.0f) return (float3)(0.0f);  // both are reflection-only
    if (m->type == MATERIAL_DIFFUSE) {
        *pdf = wi.z * INV_PI_F;
        return m->reflectance.xyz * INV_PI_F;
    }
    float ax = m->alpha_x, ay = m->alpha_y;
    if (ggx_is_smooth(ax, ay)) return (float3)(0.0f);
    float3 wm = wo + wi;
    float len2 = dot(wm, wm);
    if (!(len2 > 0.0f)) return (float3)(0.0f);
    wm *= rsqrt(len2);
    float d = ggx_d(wm, ax, ay);
    float3 f = fresnel_conductor(dot(wo, wm), m->eta.xyz, m->k.xyz);
    *pdf = ggx_pdf_visible_normal(wo, wm, ax, ay) / (4.0f * dot(wo, wm));
    return f * (d * ggx_g(wo, wi, ax, ay) / (4.0f * wo.z * wi.z));
}

inline bool bsdf_sample(__global const Material* m, float3 wo, float2 u, BsdfSample* s) {
    if (wo.z <= 0.0f) return false;
    if (m->type == MATERIAL_DIFFUSE) {
        s->wi = sample_cosine_hemisphere(u);
        if (s->wi.z <= 0.0f) return false;
        s->pdf = s->wi.z * INV_PI_F;
        s->weight = m->reflectance.xyz;  // (R/pi) cos / (cos/pi)
        s->is_delta = false;
        return true;
    }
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
    s->weight = fresnel_conductor(cos_om, m->eta.xyz, m->k.xyz) *
                (ggx_g(wo, wi, ax, ay) / ggx_g1(wo, ax, ay));
    s->is_delta = false;
    return s->pdf > 0.0f;
}

#endif
