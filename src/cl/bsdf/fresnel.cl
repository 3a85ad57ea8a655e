// Fresnel reflectance of a conductor with complex IOR eta + i k (unpolarised), per RGB channel.
#ifndef KETTLE_BSDF_FRESNEL_CL
#define KETTLE_BSDF_FRESNEL_CL

#include "common/math.cl"

// Complex numbers as float2 (re, im).
inline float2 c_mul(float2 a, float2 b) { return (float2)(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x); }
inline float2 c_div(float2 a, float2 b) {
    float s = 1.0f / (b.x * b.x + b.y * b.y);
    return (float2)((a.x * b.x + a.y * b.y) * s, (a.y * b.x - a.x * b.y) * s);
}
inline float c_norm(float2 a) { return a.x * a.x + a.y * a.y; }
inline float2 c_sqrt(float2 z) {
    float n = sqrt(sqrt(c_norm(z)));  // |z|^(1/2)
    if (n == 0.0f) return (float2)(0.0f, 0.0f);
    float t = 0.5f * atan2(z.y, z.x);
    return (float2)(n * cos(t), n * sin(t));
}

inline float fresnel_complex_1(float cos_i, float eta, float k) {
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

inline float3 fresnel_conductor(float cos_i, float3 eta, float3 k) {
    return (float3)(fresnel_complex_1(cos_i, eta.x, k.x), fresnel_complex_1(cos_i, eta.y, k.y),
                    fresnel_complex_1(cos_i, eta.z, k.z));
}

#endif
