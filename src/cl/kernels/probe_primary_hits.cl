// For tests: the surface record of each pixel's centre camera ray (no filter or lens jitter), so
// the hit position and the ray-differential footprint the glint query will use can be checked.
#ifdef KETTLE_HAS_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif
#include "shared/types.h"
#include "common/kernel.h"
#include "integrator/path.cl"

// The record both probes write: (p, hit ? 1 : 0), (dpdx, 0), (dpdy, 0), (duvdx, duvdy).
static inline void probe_write(__global float4* o, const Hit* h, const SurfaceHit* s) {
    if (h->prim == ~0u) {
        o[0] = o[1] = o[2] = o[3] = (float4)(0.0f);
        return;
    }
    o[0] = (float4)(s->p, 1.0f);
    o[1] = (float4)(s->dpdx, 0.0f);
    o[2] = (float4)(s->dpdy, 0.0f);
    o[3] = (float4)(s->duvdx, s->duvdy);
}

// out[pixel * 4 ...]: the record of the pixel's centre camera ray.
KETTLE_KERNEL void probe_primary_hits(__global const RenderParams* params, __global const BvhNode* nodes,
                                 __global const Triangle* tris, __global const TriangleInfo* infos,
                                 __global const Vertex* verts, __global float4* out) {
    uint pixel = get_global_id(0);
    if (pixel >= params->width * params->height) return;
    uint px = pixel % params->width, py = pixel / params->width;
    Ray ray = camera_generate_ray(params, (float2)((float)px + 0.5f, (float)py + 0.5f), (float2)(0.0f), (float2)(0.5f, 0.5f));
    Hit h = bvh_traverse(nodes, tris, ray.o, ray.d, 0.0f, INFINITY, false);
    SurfaceHit s;
    if (h.prim != ~0u) s = surface_from_hit(tris, infos, verts, h, &ray);
    probe_write(out + 4 * pixel, &h, &s);
}

// One ray without differentials, with a ray cone (width at o, spread): the footprint its hit gets
// past the first bounce. out = (p, hit), (dp/dx, 0), (dp/dy, 0), (duv/dx, duv/dy).
KETTLE_KERNEL void probe_cone_hit(__global const BvhNode* nodes, __global const Triangle* tris,
                             __global const TriangleInfo* infos, __global const Vertex* verts,
                             float4 origin, float4 direction, float width, float spread, __global float4* out) {
    if (get_global_id(0) != 0) return;
    Ray ray;
    ray.o = origin.xyz;
    ray.d = normalize(direction.xyz);
    ray.ox = ray.dx = ray.oy = ray.dy = (float3)(0.0f);
    ray.has_differentials = false;
    ray.cone_width = width;
    ray.cone_spread = spread;
    Hit h = bvh_traverse(nodes, tris, ray.o, ray.d, 0.0f, INFINITY, false);
    SurfaceHit s;
    if (h.prim != ~0u) s = surface_from_hit(tris, infos, verts, h, &ray);
    probe_write(out, &h, &s);
}
