// Minimal reproducer of a miscompilation in Intel's CPU OpenCL runtime (2026.22.10, from PyPI's
// intel-opencl-rt), kept as a test (tests/portability_test.cpp). Two closest-hit traversals of
// the same ray through kettle's BVH (accel/bvh.cl); every ray hits the scene, so both kernels must
// write 0. Packed into SIMD lanes by Intel's implicit vectoriser, `repro_packed` reports misses in
// lanes other than the first: 29 of 64 rays at 4- or 8-wide packing (CL_CONFIG_CPU_VECTORIZER_MODE
// =4 or 8; 8 is what AVX2 machines get by default), none at 16 (AVX-512's default), where the full
// render kernel still failed; `repro_hinted`, the same code declared KETTLE_KERNEL (vec_type_hint, which turns the packing
// off), is right. The fault comes and goes with code that never runs (a never-taken branch, the
// double-precision edge fallback in accel/triangle.cl, the stack size), with no undefined
// behaviour found: clang -Wall, Oclgrind and PoCL report nothing, and the vectoriser switched off
// (CL_CONFIG_USE_VECTORIZER=false) gives PoCL's results.
#ifdef KETTLE_HAS_FP64
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif
#include "shared/types.h"
#include "common/kernel.h"
#include "accel/bvh.cl"

static inline float repro_two_traversals(__global const BvhNode* nodes, __global const Triangle* tris,
                                         __global const RayRecord* rays) {
    RayRecord r = rays[get_global_id(0)];
    float misses = 0.0f;
    Hit h = bvh_traverse(nodes, tris, r.origin.xyz, r.direction.xyz, 0.0f, INFINITY, false);
    misses += h.prim == ~0u ? 1.0f : 0.0f;
    h = bvh_traverse(nodes, tris, r.origin.xyz, r.direction.xyz, 0.0f, INFINITY, false);
    misses += h.prim == ~0u ? 10.0f : 0.0f;
    return misses;
}

__kernel void repro_packed(__global const BvhNode* nodes, __global const Triangle* tris,
                           __global const RayRecord* rays, __global float* out, uint count) {
    if (get_global_id(0) < count) out[get_global_id(0)] = repro_two_traversals(nodes, tris, rays);
}

KETTLE_KERNEL void repro_hinted(__global const BvhNode* nodes, __global const Triangle* tris,
                                __global const RayRecord* rays, __global float* out, uint count) {
    if (get_global_id(0) < count) out[get_global_id(0)] = repro_two_traversals(nodes, tris, rays);
}
