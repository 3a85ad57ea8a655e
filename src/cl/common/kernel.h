// How every kettle kernel is declared.
//
// KETTLE_KERNEL adds vec_type_hint(float4): the standard OpenCL C hint that the kernel already
// computes on float4 vectors (the BVH tests four child boxes in float4 lanes). A runtime that packs
// work items into SIMD lanes ("implicit vectorisation") takes it as "do not" -- Intel's CPU runtime
// prints "Kernel can't be vectorized due to unsupported vec type hint". That is the workaround for
// a miscompilation in Intel's vectoriser (2026.22, see kernels/repro_intel_vectorizer.cl and
// tests/portability_test.cpp): with it off, kettle renders the same images there as on PoCL. PoCL
// and GPU runtimes ignore the hint, so their output is unchanged bit for bit. Divergent
// megakernels gain nothing from lane packing on a CPU anyway (src/cl/README.md, "Portability").
#ifndef KETTLE_COMMON_KERNEL_H
#define KETTLE_COMMON_KERNEL_H

#define KETTLE_KERNEL __kernel __attribute__((vec_type_hint(float4)))

#endif
