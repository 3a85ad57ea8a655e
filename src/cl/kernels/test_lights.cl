// For tests: light sampling and pdfs in bulk, so the host can hold each sampler against its pdf
// (chi-square) and check the environment map's coordinate mappings.
#ifdef KETTLE_HAS_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif
#include "shared/types.h"
#include "common/kernel.h"
#include "shared/scene_buffers.h"
#include "common/rng.cl"
#include "accel/triangle.cl"
#include "integrator/path.cl"

// The scene parameters of these kernels are the render kernel's: params, then the buffers of
// shared/scene_buffers.h (the lights read only the LIGHTS group).

// Light `index` sampled from point p: out[2i] = (wi, pdf), out[2i+1] = (radiance, ok).
KETTLE_KERNEL void test_light_sample(__global const RenderParams* params KETTLE_SCENE_BUFFER_PARAMS, uint index,
                                float4 p, uint seed, __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    LightSet ls = light_set_make(params KETTLE_SCENE_LIGHT_ARGS);
    Rng rng = rng_make(i, 0u, seed);
    LightSample s;
    float2 ua = rng_next2(&rng);
    float2 ub = rng_next2(&rng);
    float4 u = (float4)(ua, ub);
    bool ok = light_sample(&ls, &lights[index], p.xyz, u, &s);
    out[2 * i] = ok ? (float4)(s.wi, s.pdf) : (float4)(0.0f);
    out[2 * i + 1] = ok ? (float4)(s.radiance, 1.0f) : (float4)(0.0f);
}

// Solid-angle pdf and radiance of light `index` from p toward each direction dirs[i]
// (triangle: found by intersecting the ray with it; 0 on a miss): out[i] = (radiance, pdf).
KETTLE_KERNEL void test_light_pdf(__global const RenderParams* params KETTLE_SCENE_BUFFER_PARAMS, uint index,
                             float4 p, __global const float4* dirs, __global float4* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    LightSet ls = light_set_make(params KETTLE_SCENE_LIGHT_ARGS);
    __global const Light* l = &lights[index];
    float3 w = dirs[i].xyz;
    if (l->type == LIGHT_INFINITE) {
        float pdf;
        float3 radiance = light_env_radiance(&ls, w, &pdf);
        out[i] = (float4)(radiance, pdf);
        return;
    }
    RayShear shear = ray_shear_make(p.xyz, w);
    float t = INFINITY, b1, b2;
    if (l->type == LIGHT_TRIANGLE &&
        triangle_intersect(&shear, 0.0f, &t, l->position.xyz, l->p1.xyz, l->p2.xyz, &b1, &b2)) {
        out[i] = (float4)(light_triangle_emitted(l, w), light_triangle_pdf(l, p.xyz, p.xyz + t * w));
        return;
    }
    out[i] = (float4)(0.0f);
}

// Light selection: out[i] = the index light_select picks for one hashed uniform number (work item
// i, sample 0, `seed`); only the cdf and count of the LightSet are read.
KETTLE_KERNEL void test_light_select(__global const float* light_cdf, uint light_count, uint seed,
                                __global uint* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    LightSet ls;
    ls.cdf = light_cdf;
    ls.count = light_count;
    Rng rng = rng_make(i, 0u, seed);
    out[i] = light_select(&ls, rng_next(&rng));
}

// Mapping round trips: out[i] = (square -> sphere -> square) - square for both mappings, and the
// equal-area image of a uniform square point (for a uniformity test): out2[i] = (sphere dir, 0).
KETTLE_KERNEL void test_env_mappings(uint seed, __global float4* out, __global float4* out2, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    Rng rng = rng_make(i, 0u, seed);
    float2 uv = rng_next2(&rng);
    float3 d_ea = env_equal_area_square_to_sphere(uv);
    float3 d_ll = env_latlong_to_sphere(uv);
    out[i] = (float4)(env_equal_area_sphere_to_square(d_ea) - uv, env_sphere_to_latlong(d_ll) - uv);
    out2[i] = (float4)(d_ea, length(d_ea));
}
