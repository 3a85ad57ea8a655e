// The environment image of the infinite light: direction <-> map coordinates for pbrt-v4's
// equal-area octahedral square (Clarberg 2008) and for lat-long maps, nearest-texel radiance
// (texels are constant over their area, so the piecewise-constant sampling distribution is
// exactly proportional to luminance), and importance sampling with its solid-angle pdf.
#ifndef KETTLE_LIGHT_ENVIRONMENT_CL
#define KETTLE_LIGHT_ENVIRONMENT_CL

#include "shared/types.h"
#include "common/math.cl"

typedef struct {
    __global const float4* texels;
    __global const float* dist;  // pdf per texel, alias-table probabilities, alias texel indices
                                 // (as exact floats: maps are capped at 2^24 texels)
    uint width, height, mapping;
    float4 light_from_world[3];  // its rows
    float4 world_from_light[3];  // its inverse's columns
} Environment;

// Unit square -> unit sphere, equal area (pbrt-v4's EqualAreaSquareToSphere convention).
static inline float3 env_equal_area_square_to_sphere(float2 p) {
    float u = 2.0f * p.x - 1.0f, v = 2.0f * p.y - 1.0f;
    float up = fabs(u), vp = fabs(v);
    float signed_distance = 1.0f - (up + vp);
    float d = fabs(signed_distance);
    float r = 1.0f - d;
    float phi_over_pi = (r == 0.0f ? 1.0f : (vp - up) / r + 1.0f) * 0.25f;
    float z = copysign(1.0f - r * r, signed_distance);
    float cos_phi = copysign(cospi(phi_over_pi), u), sin_phi = copysign(sinpi(phi_over_pi), v);
    float s = r * safe_sqrt(2.0f - r * r);
    return (float3)(cos_phi * s, sin_phi * s, z);
}

// Its inverse.
static inline float2 env_equal_area_sphere_to_square(float3 d) {
    float x = fabs(d.x), y = fabs(d.y), z = fabs(d.z);
    float r = safe_sqrt(1.0f - z);
    float a = fmax(x, y), b = fmin(x, y);
    float t = a == 0.0f ? 0.0f : b / a;
    float phi = atan_unit_fast(t) * (2.0f / PI_F);
    if (x < y) phi = 1.0f - phi;
    float v = phi * r, u = r - v;
    if (d.z < 0.0f) {
        float tmp = u;
        u = 1.0f - v;
        v = 1.0f - tmp;
    }
    u = copysign(u, d.x);
    v = copysign(v, d.y);
    return (float2)(0.5f * (u + 1.0f), 0.5f * (v + 1.0f));
}

// Lat-long with +z up: u = phi / 2 pi (phi = atan2(y, x) in [0, 2 pi)), v = theta / pi.
static inline float3 env_latlong_to_sphere(float2 p) {
    float2 circle = sinpi(p.y) * unit_circle(p.x);  // phi = 2 pi p.x, theta = pi p.y
    return (float3)(circle.x, circle.y, cospi(p.y));
}

static inline float2 env_sphere_to_latlong(float3 d) {
    float phi = atan2_fast(d.y, d.x);
    if (phi < 0.0f) phi += 2.0f * PI_F;
    // atan2 rather than acos(z): acos loses precision near the poles. The fast ones: 2e-7 rad is
    // 1e-4 of a texel of a 4096-wide map.
    return (float2)(phi * (0.5f * INV_PI_F), atan2_fast(length(d.xy), d.z) * INV_PI_F);
}

// The host passes the linear part of the light's transform; normalising keeps a scaled CTM at
// the LightSource from bending the lookups (pbrt-v4 normalises too).
static inline float3 env_to_light(const Environment* e, float3 w) {
    return normalize((float3)(dot(e->light_from_world[0].xyz, w), dot(e->light_from_world[1].xyz, w),
                              dot(e->light_from_world[2].xyz, w)));
}

static inline float3 env_to_world(const Environment* e, float3 w) {  // the inverse direction mapping
    return normalize(e->world_from_light[0].xyz * w.x + e->world_from_light[1].xyz * w.y +
                     e->world_from_light[2].xyz * w.z);
}

// float -> uint of a value outside [0, 2^32) or NaN is undefined in OpenCL C: clamp first.
// fmax(NaN, 0) is 0, so a NaN direction reads texel 0 rather than anywhere.
static inline uint env_index_of(float x, uint n) {
    return (uint)fmin(fmax(x, 0.0f), (float)(n - 1u));
}

static inline uint env_texel_index(const Environment* e, float2 uv) {
    uint x = env_index_of(uv.x * (float)e->width, e->width);
    uint y = env_index_of(uv.y * (float)e->height, e->height);
    return y * e->width + x;
}

static inline float2 env_uv_of(const Environment* e, float3 w_light) {
    return e->mapping == ENV_MAPPING_LATLONG ? env_sphere_to_latlong(w_light) : env_equal_area_sphere_to_square(w_light);
}

// Solid-angle pdf of direction w_light given the pdf over the unit square.
static inline float env_pdf_from_uv(const Environment* e, float pdf_uv, float3 w_light) {
    if (e->mapping == ENV_MAPPING_EQUAL_AREA) return pdf_uv * INV_4PI_F;
    float sin_theta = length(w_light.xy);  // not sqrt(1 - z^2): that cancels near the poles
    return sin_theta > 0.0f ? pdf_uv / (2.0f * PI_F * PI_F * sin_theta) : 0.0f;
}

// Image radiance toward world direction w (without the constant part), and its pdf.
static inline float3 env_lookup(const Environment* e, float3 w, float* pdf) {
    float3 wl = env_to_light(e, w);
    uint i = env_texel_index(e, env_uv_of(e, wl));
    *pdf = env_pdf_from_uv(e, e->dist[i], wl);
    return e->texels[i].xyz;
}

// World direction, its image radiance and its solid-angle pdf. u.x picks an alias-table column,
// u.y accepts it or takes its alias, u.zw place the direction within the texel.
static inline float3 env_sample(const Environment* e, float4 u, float3* w, float* pdf) {
    uint n = e->width * e->height;
    uint column = env_index_of(u.x * (float)n, n);
    uint i = u.y < e->dist[n + column] ? column : env_index_of(e->dist[2u * n + column], n);
    uint row = i / e->width, col = i - row * e->width;
    float2 uv = (float2)(((float)col + u.z) / (float)e->width, ((float)row + u.w) / (float)e->height);
    float3 wl = e->mapping == ENV_MAPPING_LATLONG ? env_latlong_to_sphere(uv) : env_equal_area_square_to_sphere(uv);
    *pdf = env_pdf_from_uv(e, e->dist[i], wl);
    *w = env_to_world(e, wl);
    return e->texels[i].xyz;
}

#endif
