// For tests: the media samplers in bulk (tests/media_sampling_test.cpp), so the host can hold them
// against their pdfs (chi-square) and against exact answers: equi-angular distances (and pdfs),
// Henyey-Greenstein directions (and pdfs), directions aimed at point lights (and pdfs),
// delta-tracking collisions, ratio-tracking transmittance, the deterministic distance pdf and the
// grid's trilinear density. One sample per work item, from rng_make(i, 0, seed); every kernel
// guards its index against `count`.
#include "shared/types.h"
#include "common/kernel.h"
#include "common/rng.cl"
#include "media/aim.cl"
#include "media/equiangular.cl"
#include "media/medium.cl"
#include "media/phase.cl"

// Equi-angular t on [a, b] of the ray o + t d toward c (b may be INFINITY).
// out[2i] = (t, pdf returned by the sampler, equiangular_pdf(t), setup ok ? 1 : 0),
// out[2i+1] = (delta, D, theta_d, 0) of the setup (written whether or not it succeeded).
KETTLE_KERNEL void test_equiangular_sample(float4 o, float4 d, float a, float b, float4 c, uint seed,
                                           __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    Rng rng = rng_make(i, 0u, seed);
    float u = rng_next(&rng);
    EquiAngular e;
    bool ok = equiangular_setup(o.xyz, d.xyz, a, b, c.xyz, &e);
    float t = 0.0f, pdf = 0.0f, pdf_eval = 0.0f;
    if (ok) {
        t = equiangular_sample(&e, u, &pdf);
        pdf_eval = equiangular_pdf(&e, t);
    }
    out[2 * i] = (float4)(t, pdf, pdf_eval, ok ? 1.0f : 0.0f);
    out[2 * i + 1] = (float4)(e.delta, e.D, e.theta_d, 0.0f);
}

// equiangular_pdf at given distances: out[i] = pdf(ts[i]) (0 when the setup fails).
KETTLE_KERNEL void test_equiangular_pdf(float4 o, float4 d, float a, float b, float4 c, __global const float* ts,
                                        __global float* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    EquiAngular e;
    bool ok = equiangular_setup(o.xyz, d.xyz, a, b, c.xyz, &e);
    out[i] = ok ? equiangular_pdf(&e, ts[i]) : 0.0f;
}

// Henyey-Greenstein directions for (wo, g): out[2i] = (wi, pdf returned by phase_sample),
// out[2i+1] = (phase_eval(wo, wi, g), 0, 0, 0).
KETTLE_KERNEL void test_phase_sample(float4 wo, float g, uint seed, __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    Rng rng = rng_make(i, 0u, seed);
    float2 u = rng_next2(&rng);
    float3 wi;
    float pdf = phase_sample(wo.xyz, g, u, &wi);
    out[2 * i] = (float4)(wi, pdf);
    out[2 * i + 1] = (float4)(phase_eval(wo.xyz, wi, g), 0.0f, 0.0f, 0.0f);
}

// Delta tracking along [0, tmax] of o + t d: out[2i] = (scattered ? 1 : 0, t, 0, 0),
// out[2i+1] = (weight, 0).
KETTLE_KERNEL void test_medium_distance(__global const Medium* medium, __global const float* density, float4 o,
                                        float4 d, float tmax, uint seed, __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    const Medium m = *medium;
    Rng rng = rng_make(i, 0u, seed);
    MediumEvent ev = medium_sample_distance(density, &m, o.xyz, d.xyz, tmax, &rng);
    out[2 * i] = (float4)(ev.scattered ? 1.0f : 0.0f, ev.t, 0.0f, 0.0f);
    out[2 * i + 1] = (float4)(ev.weight, 0.0f);
}

// medium_distance_pdf at given distances: out[i] = pdf(ts[i]).
KETTLE_KERNEL void test_medium_distance_pdf(__global const Medium* medium, __global const float* density, float4 o,
                                            float4 d, __global const float* ts, __global float* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    const Medium m = *medium;
    out[i] = medium_distance_pdf(density, &m, o.xyz, d.xyz, ts[i]);
}

// Transmittance over [ta, tb] of o + t d by `estimator` (TRANSMITTANCE_RATIO: ratio tracking,
// TRANSMITTANCE_SERIES: the unbiased ray march): out[i] = (transmittance estimate, 0).
KETTLE_KERNEL void test_medium_transmittance(__global const Medium* medium, __global const float* density, float4 o,
                                             float4 d, float ta, float tb, uint seed, uint estimator,
                                             __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    const Medium m = *medium;
    Rng rng = rng_make(i, 0u, seed);
    float3 T = estimator == TRANSMITTANCE_SERIES ? medium_transmittance_series(density, &m, o.xyz, d.xyz, ta, tb, &rng)
                                                 : medium_transmittance(density, &m, o.xyz, d.xyz, ta, tb, &rng);
    out[i] = (float4)(T, 0.0f);
}

// The grid's trilinear density at grid coordinates p[i].xyz: out[i].
KETTLE_KERNEL void test_medium_density(__global const Medium* medium, __global const float* density,
                                       __global const float4* p, __global float* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    const Medium m = *medium;
    out[i] = medium_grid_density(density, &m, p[i].xyz);
}

// medium_majorant_depth_end for each (ta, tb, limit) = q[i].xyz: out[i].
KETTLE_KERNEL void test_majorant_depth_end(__global const Medium* medium, __global const float* density, float4 o,
                                           float4 d, __global const float4* q, __global float* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    const Medium m = *medium;
    out[i] = medium_majorant_depth_end(density, &m, o.xyz, d.xyz, q[i].x, q[i].y, q[i].z);
}

// Directions from x in `medium` aimed at lights[0, light_count) (media/aim.cl, aiming on):
// out[2i] = (wi, pdf returned by the sampler), out[2i+1] = (weight, 0, 0, 0).
KETTLE_KERNEL void test_media_aim_sample(__global const Medium* medium, __global const Light* lights, uint light_count,
                                         float4 x, float4 wo, uint seed, __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    const Medium m = *medium;
    LightSet ls;  // media/aim.cl reads only the lights and their count
    ls.lights = lights;
    ls.count = light_count;
    Rng rng = rng_make(i, 0u, seed);
    float u_choice = rng_next(&rng);
    float2 u = rng_next2(&rng);
    float3 wi;
    float weight;
    float pdf = media_aim_sample(&ls, true, &m, x.xyz, wo.xyz, u_choice, u, &wi, &weight);
    out[2 * i] = (float4)(wi, pdf);
    out[2 * i + 1] = (float4)(weight, 0.0f, 0.0f, 0.0f);
}
