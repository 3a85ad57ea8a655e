// Entry point of the megakernel path tracer: one work item per pixel, `sample_count` samples
// starting at `sample_begin`, accumulated into the film buffers.
#ifdef KETTLE_HAS_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif
#include "shared/types.h"
#include "common/kernel.h"
#include "shared/scene_buffers.h"
#include "integrator/path.cl"
#include "integrator/film.cl"

// The scene buffers are those of shared/scene_buffers.h, in its order; the film buffers follow.
// accum[pixel]    = (sum w L.rgb, sum w)
// accum_sq[pixel] = (M2 of w L.rgb, sample count): Welford's running sum of squared deviations,
//                   which keeps the variance of low-variance pixels from cancelling to noise
// counters[0]: samples whose radiance was NaN or Inf (dropped, reported by the host)
// counters[1]: rays traced
KETTLE_KERNEL void render_megakernel(__global const RenderParams* params KETTLE_SCENE_BUFFER_PARAMS,
                                __global float4* accum, __global float4* accum_sq, __global uint* counters) {
    uint pixel = params->pixel_begin + (uint)get_global_id(0);
    if (pixel >= params->pixel_end) return;  // the work-group round-up past this slice
    uint px = pixel % params->width, py = pixel / params->width;
    SceneView sc = scene_view_make(params KETTLE_SCENE_BUFFER_ARGS);

    uint rays = 0u, nonfinite = 0u;
    float4 acc = accum[pixel];
    float4 acc_sq = accum_sq[pixel];
    for (uint s = params->sample_begin; s < params->sample_begin + params->sample_count; ++s) {
        Rng rng = rng_make_sampler(pixel, s, params->seed, params->sampler);
        float2 u_filter = rng_next2(&rng);
        float2 u_lens = rng_next2(&rng);
        float w;
        float2 offset = film_sample_filter(params, u_filter, &w);
        Ray ray = camera_generate_ray(params, (float2)((float)px + 0.5f, (float)py + 0.5f), offset, u_lens);
        float3 L = path_trace(&sc, ray, &rng, &rays);
        if (!all_finite3(L)) {
            nonfinite += 1u;
            L = (float3)(0.0f);
        }
        float3 wl = w * L;
        float n0 = acc_sq.w, n1 = n0 + 1.0f;
        float3 mean0 = n0 > 0.0f ? acc.xyz / n0 : (float3)(0.0f);
        acc += (float4)(wl, w);
        float3 mean1 = acc.xyz / n1;
        acc_sq += (float4)((wl - mean0) * (wl - mean1), 1.0f);
    }
    accum[pixel] = acc;
    accum_sq[pixel] = acc_sq;
    if (nonfinite) atomic_add(&counters[0], nonfinite);
    atomic_add(&counters[1], rays);
}
