// Ray-query entry points for tests and benchmarks: BVH closest hit, any hit, and a brute-force
// loop over every triangle (the BVH's witness: same intersection routine, no acceleration).
#ifdef KETTLE_HAS_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif
#include "shared/types.h"
#include "common/kernel.h"
#include "accel/bvh.cl"

static inline HitRecord to_record(Hit h) {
    HitRecord r;
    r.t = h.prim == ~0u ? INFINITY : h.t;
    r.prim = h.prim;
    r.b1 = h.b1;
    r.b2 = h.b2;
    return r;
}

KETTLE_KERNEL void trace_closest(__global const BvhNode* nodes, __global const Triangle* tris,
                            __global const RayRecord* rays, __global HitRecord* hits, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    RayRecord r = rays[i];
    hits[i] = to_record(bvh_traverse(nodes, tris, r.origin.xyz, r.direction.xyz, r.origin.w, r.direction.w, false));
}

KETTLE_KERNEL void trace_any(__global const BvhNode* nodes, __global const Triangle* tris,
                        __global const RayRecord* rays, __global HitRecord* hits, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    RayRecord r = rays[i];
    hits[i] = to_record(bvh_traverse(nodes, tris, r.origin.xyz, r.direction.xyz, r.origin.w, r.direction.w, true));
}

KETTLE_KERNEL void trace_brute_force(__global const Triangle* tris, uint tri_count,
                                __global const RayRecord* rays, __global HitRecord* hits, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    RayRecord r = rays[i];
    RayShear shear = ray_shear_make(r.origin.xyz, r.direction.xyz);
    Hit h;
    h.t = r.direction.w;
    h.prim = ~0u;
    h.b1 = h.b2 = 0.0f;
    for (uint k = 0; k < tri_count; ++k) {
        Triangle tri = tris[k];
        if (triangle_intersect(&shear, r.origin.w, &h.t, tri.v0.xyz, tri.v1.xyz, tri.v2.xyz, &h.b1, &h.b2))
            h.prim = k;
    }
    hits[i] = to_record(h);
}
