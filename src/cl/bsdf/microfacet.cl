// Anisotropic GGX (Trowbridge-Reitz) in the local shading frame (z = normal, x = dp/du),
// height-correlated Smith masking-shadowing, visible-normal sampling (Heitz 2018, JCGT 7(4)).
#ifndef KETTLE_BSDF_MICROFACET_CL
#define KETTLE_BSDF_MICROFACET_CL

#include "common/math.cl"

// Below this alpha the surface is treated as a perfect mirror (pbrt-v4 uses the same 1e-3).
#define GGX_SMOOTH_ALPHA 1e-3f

static inline bool ggx_is_smooth(float ax, float ay) { return fmax(ax, ay) < GGX_SMOOTH_ALPHA; }

static inline float ggx_d(float3 wm, float ax, float ay) {
    float cos2 = wm.z * wm.z;
    if (!(cos2 > 0.0f)) return 0.0f;
    // 1 + tan^2 (cos^2 phi / ax^2 + sin^2 phi / ay^2), written without tan or phi
    float e = (sqr(wm.x / ax) + sqr(wm.y / ay)) / cos2;
    return 1.0f / (PI_F * ax * ay * cos2 * cos2 * sqr(1.0f + e));
}

static inline float ggx_lambda(float3 w, float ax, float ay) {
    float cos2 = w.z * w.z;
    if (!(cos2 > 0.0f)) return INFINITY;
    float alpha2_tan2 = (sqr(ax * w.x) + sqr(ay * w.y)) / cos2;
    return (sqrt(1.0f + alpha2_tan2) - 1.0f) * 0.5f;
}

static inline float ggx_g1(float3 w, float ax, float ay) { return 1.0f / (1.0f + ggx_lambda(w, ax, ay)); }

static inline float ggx_g(float3 wo, float3 wi, float ax, float ay) {
    return 1.0f / (1.0f + ggx_lambda(wo, ax, ay) + ggx_lambda(wi, ax, ay));
}

// Density of visible normals seen from wo (wo.z > 0): G1(wo) max(0, wo.wm) D(wm) / wo.z.
static inline float ggx_pdf_visible_normal(float3 wo, float3 wm, float ax, float ay) {
    return ggx_g1(wo, ax, ay) * fmax(0.0f, dot(wo, wm)) * ggx_d(wm, ax, ay) / fabs(wo.z);
}

static inline float3 ggx_sample_visible_normal(float3 wo, float2 u, float ax, float ay) {
    float3 wh = normalize((float3)(ax * wo.x, ay * wo.y, wo.z));  // stretch to the unit-alpha view
    float3 t1 = wh.z < 0.99999f ? normalize(cross((float3)(0.0f, 0.0f, 1.0f), wh))
                                : (float3)(1.0f, 0.0f, 0.0f);
    float3 t2 = cross(wh, t1);
    float2 circle = sqrt(u.x) * unit_circle(u.y);
    float p1 = circle.x, p2 = circle.y;
    float s = 0.5f * (1.0f + wh.z);  // warp the disk to the visible half of the projected hemisphere
    p2 = (1.0f - s) * safe_sqrt(1.0f - p1 * p1) + s * p2;
    float3 nh = p1 * t1 + p2 * t2 + safe_sqrt(1.0f - p1 * p1 - p2 * p2) * wh;
    return normalize((float3)(ax * nh.x, ay * nh.y, fmax(1e-6f, nh.z)));
}

#endif
