// Fresnel reflectance (unpolarised): a conductor with complex IOR eta + i k per RGB channel, and a
// dielectric with real relative IOR.
#ifndef KETTLE_BSDF_FRESNEL_CL
#define KETTLE_BSDF_FRESNEL_CL

#include "common/math.cl"

// Complex numbers as float2 (re, im).
static inline float2 c_mul(float2 a, float2 b) { return (float2)(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x); }
static inline float2 c_div(float2 a, float2 b) {
    float s = 1.0f / (b.x * b.x + b.y * b.y);
    return (float2)((a.x * b.x + a.y * b.y) * s, (a.y * b.x - a.x * b.y) * s);
}
static inline float c_norm(float2 a) { return a.x * a.x + a.y * a.y; }
// Principal square root without trigonometry (atan2/cos/sin made the conductor Fresnel ~10x
// slower on PoCL): sqrt((|z| + x) / 2) for the larger part, the other from y = 2 re im, so
// neither part suffers the cancellation in |z| - |x|.
static inline float2 c_sqrt(float2 z) {
    float r = sqrt(c_norm(z));
    if (r == 0.0f) return (float2)(0.0f, 0.0f);
    if (z.x >= 0.0f) {
        float re = sqrt(0.5f * (r + z.x));
        return (float2)(re, 0.5f * z.y / re);
    }
    float im = copysign(sqrt(0.5f * (r - z.x)), z.y);
    return (float2)(0.5f * z.y / im, im);
}

static inline float fresnel_complex_1(float cos_i, float eta, float k) {
    cos_i = clamp(cos_i, 0.0f, 1.0f);
    if (cos_i == 0.0f) return 1.0f;  // grazing: total reflection (and no 0/0 below)
    float2 e = (float2)(eta, k);
    float sin2_i = 1.0f - cos_i * cos_i;
    float2 sin2_t = c_div((float2)(sin2_i, 0.0f), c_mul(e, e));  // Snell: sin_t = sin_i / eta
    float2 cos_t = c_sqrt((float2)(1.0f - sin2_t.x, -sin2_t.y));
    float2 ci = (float2)(cos_i, 0.0f);
    float2 e_ci = e * cos_i;
    float2 r_parl = c_div(e_ci - cos_t, e_ci + cos_t);
    float2 e_ct = c_mul(e, cos_t);
    float2 r_perp = c_div(ci - e_ct, ci + e_ct);
    return 0.5f * (c_norm(r_parl) + c_norm(r_perp));
}

static inline float3 fresnel_conductor(float cos_i, float3 eta, float3 k) {
    return (float3)(fresnel_complex_1(cos_i, eta.x, k.x), fresnel_complex_1(cos_i, eta.y, k.y),
                    fresnel_complex_1(cos_i, eta.z, k.z));
}

// Dielectric: cos_i >= 0 on the incident side, eta = n_transmitted / n_incident. Exact for real
// eta; 1 under total internal reflection. *cos_t receives the refracted cosine (0 under TIR).
static inline float fresnel_dielectric_cos_t(float cos_i, float eta, float* cos_t) {
    cos_i = clamp(cos_i, 0.0f, 1.0f);
    float sin2_t = (1.0f - cos_i * cos_i) / (eta * eta);  // Snell
    *cos_t = 0.0f;
    if (sin2_t >= 1.0f) return 1.0f;  // total internal reflection (also eta = 1 at grazing: no 0/0)
    float ct = sqrt(1.0f - sin2_t);
    *cos_t = ct;
    float r_parl = (eta * cos_i - ct) / (eta * cos_i + ct);
    float r_perp = (cos_i - eta * ct) / (cos_i + eta * ct);
    return 0.5f * (r_parl * r_parl + r_perp * r_perp);
}

static inline float fresnel_dielectric(float cos_i, float eta) {
    float cos_t;
    return fresnel_dielectric_cos_t(cos_i, eta, &cos_t);
}

// Transmittance 1 - F of a refraction whose both cosines are known (cos_i, cos_t > 0): no
// 1 - sin^2 cancellation near the critical angle, no 1 - F cancellation near grazing, and
// unchanged by swapping the sides (cos_i <-> cos_t, eta -> 1 / eta), so a BTDF built on it is
// reciprocal to rounding. From 1 - r^2 = 4 eta cos_i cos_t / (...)^2 for each polarisation.
static inline float fresnel_dielectric_transmittance(float cos_i, float cos_t, float eta) {
    float a = eta * cos_i + cos_t, b = cos_i + eta * cos_t;
    if (!(a > 0.0f && b > 0.0f)) return 0.0f;
    return 2.0f * eta * cos_i * cos_t * (1.0f / (a * a) + 1.0f / (b * b));
}

#endif
