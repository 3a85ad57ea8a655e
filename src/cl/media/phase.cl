// Henyey-Greenstein phase function. mu is the cosine of the scattering angle between the
// directions light travels before and after scattering, so g > 0 scatters forward. At a path
// vertex with wo toward the previous vertex (the camera side) and wi toward the next (the
// light side), light travels along -wi, then along wo: mu = -dot(wo, wi).
#ifndef KETTLE_MEDIA_PHASE_CL
#define KETTLE_MEDIA_PHASE_CL

#include "common/math.cl"

// Below this |g| the phase function is sampled as isotropic (the inversion below divides by g).
#define PHASE_ISOTROPIC_G 1e-3f

static inline float phase_hg(float mu, float g) {
    float denom = 1.0f + g * g - 2.0f * g * mu;
    return INV_4PI_F * (1.0f - g * g) / (denom * sqrt(denom));
}

// The pdf of wi given wo (solid angle), which equals the phase function: it integrates to 1.
static inline float phase_eval(float3 wo, float3 wi, float g) { return phase_hg(-dot(wo, wi), g); }

// wi with pdf phase_eval(wo, wi, g); returns that pdf. Inverts the cdf of mu,
// F(mu) = (1 - g^2) / (2g) ((1 + g^2 - 2 g mu)^(-1/2) - 1 / (1 + g)).
static inline float phase_sample(float3 wo, float g, float2 u, float3* wi) {
    float mu;
    if (fabs(g) < PHASE_ISOTROPIC_G) {
        mu = 1.0f - 2.0f * u.x;
    } else {
        float s = (1.0f - g * g) / (1.0f - g + 2.0f * g * u.x);
        mu = clamp((1.0f + g * g - s * s) / (2.0f * g), -1.0f, 1.0f);
    }
    float sin_t = safe_sqrt(1.0f - mu * mu);
    float2 circle = sin_t * unit_circle(u.y);
    // mu is measured from the direction of travel, -wo.
    Frame f = frame_from_normal(-wo);
    *wi = frame_to_world(f, (float3)(circle.x, circle.y, mu));
    return phase_eval(wo, *wi, g);
}

#endif
