// For tests: the sample values the render kernel's samplers give (common/rng.cl), in bulk, so the
// host can check their stratification and uniformity.
#include "shared/types.h"
#include "common/kernel.h"
#include "common/rng.cl"

// Work item i is sample sample_begin + i % samples of pixel pixel_begin + i / samples:
// out[i * dims + k] = its dimension k, drawn one at a time with rng_next.
KETTLE_KERNEL void test_sampler_values(uint sampler, uint seed, uint pixel_begin, uint sample_begin, uint samples,
                                       uint dims, __global float* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    Rng r = rng_make_sampler(pixel_begin + i / samples, sample_begin + i % samples, seed, sampler);
    for (uint k = 0; k < dims; ++k) out[(size_t)i * dims + k] = rng_next(&r);
}

// As test_sampler_values, with rng_next2 for the pairs: out[i * 4 + 0..3] = rng_next, then
// rng_next2 (which skips to the next even dimension), then rng_next.
KETTLE_KERNEL void test_sampler_next2(uint sampler, uint seed, uint samples, __global float* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    Rng r = rng_make_sampler(i / samples, i % samples, seed, sampler);
    float a = rng_next(&r);
    float2 b = rng_next2(&r);
    float c = rng_next(&r);
    out[4 * (size_t)i] = a;
    out[4 * (size_t)i + 1] = b.x;
    out[4 * (size_t)i + 2] = b.y;
    out[4 * (size_t)i + 3] = c;
}

// The pair cache and the Sobol/independent boundary: out[i * 8 + k], k < 4: dimensions 3, 0, 5
// and 2 drawn out of order (r.dim set directly); k >= 4: dimensions 2..5 of an Rng whose Sobol
// dimensions end at 4 (a media stream's limit), so 2 and 3 are Sobol and 4 and 5 independent.
KETTLE_KERNEL void test_sampler_revisit(uint seed, uint samples, __global float* out, uint count) {
    uint i = get_global_id(0);
    if (i >= count) return;
    Rng r = rng_make_sampler(i / samples, i % samples, seed, SAMPLER_SOBOL);
    const uint order[4] = {3u, 0u, 5u, 2u};
    for (uint k = 0; k < 4u; ++k) {
        r.dim = order[k];
        out[8 * (size_t)i + k] = rng_next(&r);
    }
    Rng s = rng_make_sampler(i / samples, i % samples, seed, SAMPLER_SOBOL);
    s.sobol_dims = 4u;
    s.dim = 2u;
    for (uint k = 4; k < 8u; ++k) out[8 * (size_t)i + k] = rng_next(&s);
}
