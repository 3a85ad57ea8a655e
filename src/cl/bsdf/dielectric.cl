// Dielectric BSDF: smooth (delta reflection + refraction) and rough (GGX microfacet reflection +
// transmission, Walter et al. 2007, visible-normal sampling). Local frame with wo.z > 0; wi.z < 0
// is a transmission. `eta` is the relative IOR of the crossing, n(wi side) / n(wo side), already
// oriented by the caller (bsdf.cl). Radiance transport: transmitted f carries the 1/eta^2 factor.
#ifndef KETTLE_BSDF_DIELECTRIC_CL
#define KETTLE_BSDF_DIELECTRIC_CL

#include "common/math.cl"
#include "bsdf/microfacet.cl"
#include "bsdf/fresnel.cl"

// eta = 1 has no refraction (no generalized half vector either): it is a delta pass-through.
static inline bool dielectric_is_delta(float eta, float ax, float ay) {
    return eta == 1.0f || ggx_is_smooth(ax, ay);
}

// f(wo, wi) and the pdf dielectric_sample_rough would have had; 0 for a backfacing microfacet.
static inline float dielectric_eval_rough(float3 wo, float3 wi, float eta, float ax, float ay, float* pdf) {
    *pdf = 0.0f;
    if (!(wo.z > 0.0f) || wi.z == 0.0f) return 0.0f;
    bool reflect = wi.z > 0.0f;
    // Generalized half vector (wo + wi for reflection), turned to the upper hemisphere.
    float3 wm = reflect ? wo + wi : wo + eta * wi;
    float len2 = dot(wm, wm);
    if (!(len2 > 0.0f)) return 0.0f;
    wm *= rsqrt(len2);
    if (wm.z < 0.0f) wm = -wm;
    float cos_om = dot(wo, wm), cos_im = dot(wi, wm);
    // Both directions must see the front of the microfacet: wo above it, wi on its own side.
    if (!(cos_om > 0.0f) || !(cos_im * wi.z > 0.0f)) return 0.0f;
    float d = ggx_d(wm, ax, ay), g = ggx_g(wo, wi, ax, ay);
    float pdf_wm = ggx_pdf_visible_normal(wo, wm, ax, ay);
    float f, p;
    if (reflect) {
        float r = fresnel_dielectric(cos_om, eta);
        f = d * g * r / (4.0f * wo.z * wi.z);
        p = pdf_wm / (4.0f * cos_om) * r;
    } else {
        // Walter's (wo.wm + eta wi.wm)^2 is |wo + eta wi|^2 = len2 (wm is along wo + eta wi), which
        // avoids cancelling two dot products. Walter's f_t with n(wo side) = 1 already carries the
        // radiance factor n_o^2 / n_i^2 = 1 / eta^2.
        float t = fresnel_dielectric_transmittance(cos_om, -cos_im, eta);
        f = t * d * g * fabs(cos_im) * cos_om / (fabs(wi.z) * wo.z * len2);
        p = pdf_wm * (eta * eta * fabs(cos_im) / len2) * t;  // dwm/dwi of refraction
    }
    if (!(isfinite(f) && isfinite(p) && f >= 0.0f && p >= 0.0f)) return 0.0f;  // grazing underflow
    *pdf = p;
    return f;
}

// Refraction of wo through the plane with normal n (cos_o = wo.n > 0, cos_t from Fresnel).
static inline float3 dielectric_refract(float3 wo, float3 n, float cos_o, float cos_t, float eta) {
    return -wo / eta + (cos_o / eta - cos_t) * n;
}

// Smooth: reflect with probability F, refract with 1 - F (delta lobes: pdf = that probability).
static inline void dielectric_sample_smooth(float3 wo, float eta, float uc, float3* wi, float* pdf, float* weight,
                                     bool* transmission) {
    float cos_t;
    float r = fresnel_dielectric_cos_t(wo.z, eta, &cos_t);
    if (uc < r) {
        *wi = (float3)(-wo.x, -wo.y, wo.z);
        *pdf = r;
        *weight = 1.0f;  // (F / |cos|) |cos| / F
        *transmission = false;
    } else {
        *wi = dielectric_refract(wo, (float3)(0.0f, 0.0f, 1.0f), wo.z, cos_t, eta);
        *pdf = 1.0f - r;
        *weight = 1.0f / (eta * eta);  // ((1 - F) / eta^2 / |cos|) |cos| / (1 - F)
        *transmission = true;
    }
}

// Rough: sample a visible microfacet normal, then reflect (probability F at that normal) or
// refract. Returns false where the sample leaves the lobe's valid hemisphere.
static inline bool dielectric_sample_rough(float3 wo, float eta, float ax, float ay, float uc, float2 u, float3* wi_out,
                                    float* pdf, float* weight, bool* transmission) {
    float3 wm = ggx_sample_visible_normal(wo, u, ax, ay);
    float cos_om = dot(wo, wm);
    if (!(cos_om > 0.0f)) return false;
    float cos_t;
    float r = fresnel_dielectric_cos_t(cos_om, eta, &cos_t);
    float pdf_wm = ggx_pdf_visible_normal(wo, wm, ax, ay);
    float g1 = ggx_g1(wo, ax, ay);
    float3 wi;
    if (uc < r) {
        wi = 2.0f * cos_om * wm - wo;
        if (!(wi.z > 0.0f)) return false;
        *pdf = pdf_wm / (4.0f * cos_om) * r;
        *weight = ggx_g(wo, wi, ax, ay) / g1;  // f cos / pdf = G / G1(wo)
        *transmission = false;
    } else {
        if (!(cos_t > 0.0f)) return false;  // TIR: r = 1 and uc < 1 cannot get here, but be safe
        wi = normalize(dielectric_refract(wo, wm, cos_om, cos_t, eta));
        if (!(wi.z < 0.0f)) return false;  // refracted back above the macro surface
        float cos_im = dot(wi, wm);
        float3 h = wo + eta * wi;  // |h|^2 is the Jacobian's denominator, as in the eval
        float len2 = dot(h, h);
        if (!(len2 > 0.0f)) return false;
        // The eval's transmittance (equal to 1 - r up to rounding), so pdf and eval agree.
        float t = fresnel_dielectric_transmittance(cos_om, -cos_im, eta);
        *pdf = pdf_wm * (eta * eta * fabs(cos_im) / len2) * t;
        *weight = ggx_g(wo, wi, ax, ay) / (g1 * eta * eta);  // f cos / pdf = G / (G1(wo) eta^2)
        *transmission = true;
    }
    *wi_out = wi;
    return *pdf > 0.0f && isfinite(*pdf) && isfinite(*weight);
}

#endif
