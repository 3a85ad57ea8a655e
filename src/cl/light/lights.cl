// Every light kind: sampling toward a shading point (next-event estimation), the solid-angle pdf
// another technique needs for MIS, emitted radiance, and light selection (by select_pdf).
#ifndef KETTLE_LIGHT_CL
#define KETTLE_LIGHT_CL

#include "shared/types.h"
#include "common/math.cl"
#include "light/environment.cl"

typedef struct {
    float3 wi;        // unit direction toward the light (world)
    float distance;   // to the light; INFINITY for distant and infinite lights
    float3 radiance;  // arriving radiance (delta lights: irradiance-like, divided by the pdf 1)
    float pdf;        // solid angle; 1 for delta lights; excludes the selection probability
    bool is_delta;
} LightSample;

typedef struct {
    __global const Light* lights;
    __global const float* cdf;  // light_count + 1 entries
    uint count;
    uint env_index;             // the infinite light, or ~0u
    float3 env_constant;
    Environment env;            // width 0: no image
} LightSet;

static inline float3 sample_uniform_sphere(float2 u) {
    float z = 1.0f - 2.0f * u.x;
    float r = safe_sqrt(1.0f - z * z);
    float2 circle = r * unit_circle(u.y);
    return (float3)(circle.x, circle.y, z);
}

// Index of the light chosen by u, with probability select_pdf (host: render/scene_arrays.cpp).
static inline uint light_select(const LightSet* ls, float u) {
    uint lo = 0, hi = ls->count;
    while (hi - lo > 1u) {
        uint mid = (lo + hi) / 2u;
        if (ls->cdf[mid] <= u) lo = mid; else hi = mid;
    }
    return lo;
}

// --- Infinite light: constant radiance plus the image -----------------------------------------

// Radiance arriving from world direction w, and the solid-angle pdf of sampling w (without
// selection), from one lookup.
static inline float3 light_env_radiance(const LightSet* ls, float3 w, float* pdf) {
    *pdf = INV_4PI_F;
    float3 L = ls->env_constant;
    if (ls->env.width > 0) L += env_lookup(&ls->env, w, pdf);
    return L;
}

// --- Triangle lights ----------------------------------------------------------------------------

static inline float3 light_triangle_normal(__global const Light* l) {
    return cross(l->p1.xyz - l->position.xyz, l->p2.xyz - l->position.xyz);  // unnormalised
}

// Radiance leaving the triangle toward -w (w: direction from the viewer to the light).
static inline float3 light_triangle_emitted(__global const Light* l, float3 w) {
    if (l->two_sided || dot(light_triangle_normal(l), w) < 0.0f) return l->emission.xyz;
    return (float3)(0.0f);
}

// Solid-angle pdf of reaching point y on the triangle from p by uniform area sampling.
static inline float light_triangle_pdf(__global const Light* l, float3 p, float3 y) {
    float3 n = normalize(light_triangle_normal(l));
    float3 d = y - p;
    float d2 = dot(d, d);
    float cos_l = fabs(dot(n, d)) * rsqrt(d2);
    return cos_l > 0.0f ? d2 / (cos_l * l->area) : 0.0f;
}

// A point on the triangle, uniform over its area (square-root parameterisation); pdf 1 / area.
static inline float3 light_triangle_point(__global const Light* l, float2 u) {
    float su = sqrt(u.x);
    float b0 = 1.0f - su, b1 = u.y * su;
    return b0 * l->position.xyz + b1 * l->p1.xyz + (1.0f - b0 - b1) * l->p2.xyz;
}

// --- Sampling any light -------------------------------------------------------------------------

// u: four uniform numbers (the environment uses all four, the others u.xy).
static inline bool light_sample(const LightSet* ls, __global const Light* l, float3 p, float4 u, LightSample* s) {
    if (l->type == LIGHT_POINT) {
        float3 to = l->position.xyz - p;
        float d2 = dot(to, to);
        if (!(d2 > 0.0f)) return false;
        s->distance = sqrt(d2);
        s->wi = to / s->distance;
        s->radiance = l->emission.xyz / d2;
        s->pdf = 1.0f;
        s->is_delta = true;
        return true;
    }
    if (l->type == LIGHT_DISTANT) {
        s->wi = l->position.xyz;
        s->distance = INFINITY;
        s->radiance = l->emission.xyz;
        s->pdf = 1.0f;
        s->is_delta = true;
        return true;
    }
    if (l->type == LIGHT_INFINITE) {
        s->distance = INFINITY;
        s->is_delta = false;
        if (ls->env.width == 0) {  // constant only: uniform directions
            s->wi = sample_uniform_sphere(u.xy);
            s->radiance = ls->env_constant;
            s->pdf = INV_4PI_F;
            return true;
        }
        s->radiance = env_sample(&ls->env, u, &s->wi, &s->pdf) + ls->env_constant;
        return s->pdf > 0.0f;
    }
    // Triangle: uniform over its area, converted to solid angle.
    float3 y = light_triangle_point(l, u.xy);
    float3 to = y - p;
    float d2 = dot(to, to);
    if (!(d2 > 0.0f)) return false;
    s->distance = sqrt(d2);
    s->wi = to / s->distance;
    s->radiance = light_triangle_emitted(l, s->wi);
    s->pdf = light_triangle_pdf(l, p, y);
    s->is_delta = false;
    return s->pdf > 0.0f && isfinite(s->pdf);
}

#endif
