// Directions from a medium collision, aimed at point lights: the phase function, or with
// probability MEDIA_AIM_PROB (shared/types.h) a point light chosen in proportion to I / r^2
// (luminance), with the angle a between wi and the direction to it uniform in [0, pi/2] and the
// azimuth uniform, so
//   p_aim(wi) = sum_l s_l [a_l(wi) < pi/2] / (pi^2 sin a_l(wi)),   s_l = (I_l / r_l^2) / sum_k I_k / r_k^2.
// Why: equi-angular sampling on the next segment estimates the light scattered along it as about
// theta / D, D the segment's closest approach to the light; phase sampling draws segments passing
// within D of a light at distance R with probability ~ (D / R)^2, so that estimate's variance
// diverges like log D (the fireflies of a light inside steam under multiple scattering). With
// p_aim ~ 1 / sin a ~ R / D, theta / D over the pdf stays bounded. Directions away from the light
// (a > pi/2) pass nowhere near it: the phase function alone covers them. Where no point light
// counts, the sampler is the phase function alone.
#ifndef KETTLE_MEDIA_AIM_CL
#define KETTLE_MEDIA_AIM_CL

#include "light/lights.cl"
#include "media/medium.cl"
#include "media/phase.cl"

// Point light `l`'s aiming weight from x in medium m (0: not a point light, outside m's box,
// where no segment from x passes near it inside the medium, or no weight), and the unit direction
// toward it.
static inline float media_aim_light_weight(__global const Light* l, const Medium* m, float3 x, float3* axis) {
    if (l->type != LIGHT_POINT || !medium_box_contains(m, l->position.xyz)) return 0.0f;
    float3 to = l->position.xyz - x;
    float r2 = dot(to, to);
    float w = luminance(l->emission.xyz) / r2;
    if (!(r2 > 0.0f) || !(w > 0.0f) || !isfinite(w)) return 0.0f;
    *axis = to * rsqrt(r2);
    return w;
}

// The point lights are among the lights before the first emitting triangle (point, distant and
// infinite lights come first: render/scene_arrays.cpp).
static inline uint media_aim_light_end(const LightSet* lset) {
    uint n = 0u;
    while (n < lset->count && lset->lights[n].type != LIGHT_TRIANGLE) ++n;
    return n;
}

// The point lights' summed weight from x (0: no aiming from x).
static inline float media_aim_total(const LightSet* lset, const Medium* m, float3 x) {
    float sum = 0.0f;
    float3 axis;
    uint end = media_aim_light_end(lset);
    for (uint i = 0u; i < end; ++i) sum += media_aim_light_weight(&lset->lights[i], m, x, &axis);
    return sum;
}

// p_aim(wi) from x (solid angle); *total is the lights' summed weight (0: no aiming from x).
static inline float media_aim_pdf(const LightSet* lset, const Medium* m, float3 x, float3 wi, float* total) {
    float sum = 0.0f, pdf = 0.0f;
    uint end = media_aim_light_end(lset);
    for (uint i = 0u; i < end; ++i) {
        float3 axis;
        float w = media_aim_light_weight(&lset->lights[i], m, x, &axis);
        if (!(w > 0.0f)) continue;
        sum += w;
        if (!(dot(wi, axis) > 0.0f)) continue;  // the hemisphere away from the light
        float sin_a = length(cross(wi, axis));  // accurate where wi points at the light
        pdf += w / (PI_F * PI_F * fmax(sin_a, 1e-30f));
    }
    *total = sum;
    return sum > 0.0f ? pdf / sum : 0.0f;
}

// The pdf of media_aim_sample's wi (wo toward the previous vertex, g the phase asymmetry).
static inline float media_aim_direction_pdf(const LightSet* lset, bool aim, const Medium* m, float3 x, float3 wo,
                                            float3 wi) {
    float phase = phase_eval(wo, wi, m->g);
    if (!aim) return phase;
    float total, p_aim = media_aim_pdf(lset, m, x, wi, &total);
    return total > 0.0f ? (1.0f - MEDIA_AIM_PROB) * phase + MEDIA_AIM_PROB * p_aim : phase;
}

// wi from x with pdf media_aim_direction_pdf (returned); *weight = phase / pdf. u_choice picks
// phase or aim and, rescaled, the light; u the direction.
static inline float media_aim_sample(const LightSet* lset, bool aim, const Medium* m, float3 x, float3 wo,
                                     float u_choice, float2 u, float3* wi, float* weight) {
    float g = m->g;
    float total = aim ? media_aim_total(lset, m, x) : 0.0f;
    if (!(total > 0.0f)) {
        *weight = 1.0f;
        return phase_sample(wo, g, u, wi);
    }
    if (u_choice < MEDIA_AIM_PROB) {
        float pick = (u_choice / MEDIA_AIM_PROB) * total, acc = 0.0f;
        float3 axis = (float3)(0.0f, 0.0f, 1.0f), a_i;
        uint end = media_aim_light_end(lset);
        for (uint i = 0u; i < end; ++i) {
            float w = media_aim_light_weight(&lset->lights[i], m, x, &a_i);
            if (!(w > 0.0f)) continue;
            axis = a_i;  // the last light with weight catches pick's rounding
            acc += w;
            if (pick < acc) break;
        }
        float half_u = 0.5f * u.x, sin_a = sinpi(half_u);  // a = (pi / 2) u.x
        float2 circle = sin_a * unit_circle(u.y);
        *wi = frame_to_world(frame_from_normal(axis), (float3)(circle.x, circle.y, cospi(half_u)));
    } else {
        phase_sample(wo, g, u, wi);
    }
    float pdf = media_aim_direction_pdf(lset, true, m, x, wo, *wi);
    *weight = pdf > 0.0f && isfinite(pdf) ? phase_eval(wo, *wi, g) / pdf : 0.0f;
    return pdf;
}

#endif
