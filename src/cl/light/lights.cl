// Point, distant and constant infinite lights: sampling toward a shading point and the pdf of
// reaching an infinite light by another technique (for MIS).
#ifndef KETTLE_LIGHT_CL
#define KETTLE_LIGHT_CL

#include "shared/types.h"
#include "common/math.cl"

typedef struct {
    float3 wi;        // unit direction toward the light (world)
    float distance;   // to the light; INFINITY for distant and infinite lights
    float3 radiance;  // arriving radiance (delta lights: irradiance-like, divided by the pdf 1)
    float pdf;        // solid angle; 1 for delta lights
    bool is_delta;
} LightSample;

inline float3 sample_uniform_sphere(float2 u) {
    float z = 1.0f - 2.0f * u.x;
    float r = safe_sqrt(1.0f - z * z);
    float phi = 2.0f * PI_F * u.y;
    return (float3)(r * cos(phi), r * sin(phi), z);
}

inline float light_infinite_pdf(void) { return INV_4PI_F; }

inline bool light_sample(__global const Light* l, float3 p, float2 u, LightSample* s) {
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
    // Constant infinite light: uniform directions (its radiance is the same everywhere).
    s->wi = sample_uniform_sphere(u);
    s->distance = INFINITY;
    s->radiance = l->emission.xyz;
    s->pdf = light_infinite_pdf();
    s->is_delta = false;
    return true;
}

#endif
