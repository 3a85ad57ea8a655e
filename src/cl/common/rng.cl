// Random numbers of a sample: every value is a function of (pixel, sample, dimension, seed), where
// the dimension counter restarts at a fixed offset at each bounce. A seed reproduces an image on a
// device exactly, and two kernel organisations draw the same numbers for the same path vertex.
//
// Two samplers (RenderParams.sampler):
// - SAMPLER_INDEPENDENT: each value an independent hash of the four: pcg4d of (pixel, sample,
//   seed) once per Rng makes a 64-bit stream key, and dimension d is SplitMix64's output mix
//   (Steele, Lea & Flood 2014; Stafford's "Mix13" constants) of key + (d + 1) golden-ratio steps.
//   A pcg4d per value (before) was a tenth of a diffuse room's render time: its chain of ten
//   dependent 32-bit vector multiplies, where the mix is two 64-bit ones.
// - SAMPLER_SOBOL: "padded" Sobol. Dimensions pair up, (0, 1), (2, 3), ...; each pair is the
//   first two Sobol dimensions, a (0, 2)-sequence in base 2, at a sample index shuffled per pixel
//   and pair, each component Owen-scrambled per pixel and dimension. Every aligned power-of-two
//   run of a pixel's samples, [k 2^m, (k + 1) 2^m), is then stratified in every pair and every
//   single dimension (each of the 2^m cells of any 2^a x 2^(m-a) grid holds one of its 2^m
//   samples), and every sample is still uniform over all dimensions jointly, so estimates stay
//   unbiased. Pairs are decorrelated by their shuffles, not stratified jointly (the padding of
//   pbrt-v4's PaddedSobolSampler and of Cycles' Sobol-Burley; Burley 2020, "Practical Hash-based
//   Owen Scrambling", JCGT 9(4)). 2D draws (rng_next2) start on an even dimension: one pair.
#ifndef KETTLE_COMMON_RNG_CL
#define KETTLE_COMMON_RNG_CL

#include "shared/types.h"

// Dimensions before bounce 0 (pixel filter, lens), then RNG_DIMS_PER_BOUNCE per bounce: bounce b
// draws dimensions [RNG_CAMERA_DIMS + b * RNG_DIMS_PER_BOUNCE, ...). Both even: pairs align.
#define RNG_CAMERA_DIMS 4u
#define RNG_DIMS_PER_BOUNCE 16u

typedef struct {
    uint pixel, sample, seed, dim;
    uint sampler;     // SAMPLER_*
    uint sobol_dims;  // SAMPLER_SOBOL: dimensions from here on are drawn independently
    uint cached_pair; // the pair last computed (~0u: none) and its two values, so that two 1D
    uint2 cached;     // draws of one pair compute it once
    ulong stream;     // SAMPLER_INDEPENDENT's key (rng_stream_key), also beyond sobol_dims
} Rng;

// pcg4d, Jarzynski & Olano 2020, "Hash Functions for GPU Rendering" (JCGT 9(3)).
static inline uint4 rng_pcg4d(uint4 v) {
    v = v * 1664525u + 1013904223u;
    v.x += v.y * v.w; v.y += v.z * v.x; v.z += v.x * v.y; v.w += v.y * v.z;
    v ^= v >> 16u;
    v.x += v.y * v.w; v.y += v.z * v.x; v.z += v.x * v.y; v.w += v.y * v.z;
    return v;
}

// The independent values' 64-bit stream key of (pixel, sample, seed): set wherever those change.
static inline ulong rng_stream_key(uint pixel, uint sample, uint seed) {
    uint4 h = rng_pcg4d((uint4)(pixel, sample, seed, 0x2545f491u));
    return ((ulong)h.x << 32) | (ulong)h.y;
}

// Independent numbers: rng_make. A render's camera samples: rng_make_sampler with its sampler.
static inline Rng rng_make_sampler(uint pixel, uint sample, uint seed, uint sampler) {
    Rng r;
    r.pixel = pixel; r.sample = sample; r.seed = seed; r.dim = 0u;
    r.sampler = sampler;
    r.sobol_dims = ~0u;
    r.cached_pair = ~0u;
    r.cached = (uint2)(0u);
    r.stream = rng_stream_key(pixel, sample, seed);
    return r;
}

static inline Rng rng_make(uint pixel, uint sample, uint seed) {
    return rng_make_sampler(pixel, sample, seed, SAMPLER_INDEPENDENT);
}

static inline void rng_start_bounce(Rng* r, uint bounce) { r->dim = RNG_CAMERA_DIMS + bounce * RNG_DIMS_PER_BOUNCE; }

static inline uint rng_reverse_bits(uint x) {
    x = (x << 16) | (x >> 16);
    x = ((x & 0x00ff00ffu) << 8) | ((x >> 8) & 0x00ff00ffu);
    x = ((x & 0x0f0f0f0fu) << 4) | ((x >> 4) & 0x0f0f0f0fu);
    x = ((x & 0x33333333u) << 2) | ((x >> 2) & 0x33333333u);
    return ((x & 0x55555555u) << 1) | ((x >> 1) & 0x55555555u);
}

// A keyed bijection of 32-bit words in which bit k of the result is bit k of x flipped by a
// function of bits 0..k-1 alone (additions carry upward, multiplication by an even number
// shifts upward). On a bit-reversed binary fraction that is a nested uniform (Owen) scramble:
// each digit flips by a function of the digits before it. The key's first word makes every
// output uniform whatever x; the second varies the flips per key. My own rounds in the spirit of
// Laine and Karras's hash (Burley 2020); tests/sampler_test.cpp checks what the samplers rely on.
static inline uint rng_scramble_upward(uint x, uint2 key) {
    x += key.x;
    x ^= x * (key.y << 1);
    x ^= x * ((key.x ^ 0x2f4a7c15u) << 1);
    x += x << 3;
    x ^= x * ((key.y * 0x9e3779b9u) << 1);
    return x;
}

// The reversed-bits value of Sobol's second dimension at index i: its generator matrix is
// Pascal's triangle mod 2, so bit k is the parity of the set bits j of i with k a submask of j
// (Lucas), a superset-sum over the five bits of the position.
static inline uint rng_sobol1_reversed(uint i) {
    i ^= (i >> 1) & 0x55555555u;
    i ^= (i >> 2) & 0x33333333u;
    i ^= (i >> 4) & 0x0f0f0f0fu;
    i ^= (i >> 8) & 0x00ff00ffu;
    i ^= (i >> 16) & 0x0000ffffu;
    return i;
}

// Both components of dimension pair `pair` of sample `r->sample`, as 32-bit binary fractions.
static inline uint2 rng_sobol_pair(const Rng* r, uint pair) {
    uint4 key = rng_pcg4d((uint4)(r->pixel, pair, r->seed, 0x5bd1e995u));
    // Shuffle the index with a scramble whose bit k depends only on the bits above it: the
    // first 2^m indices go to one aligned block of 2^m, itself a (0, m, 2)-net.
    uint index = rng_reverse_bits(rng_scramble_upward(rng_reverse_bits(r->sample), key.xy));
    // In reversed bits Sobol's first dimension is the index itself (van der Corput).
    uint2 kx = (uint2)(key.z, key.w ^ key.x), ky = (uint2)(key.w, key.z ^ key.y);
    uint x = rng_scramble_upward(index, kx);
    uint y = rng_scramble_upward(rng_sobol1_reversed(index), ky);
    return (uint2)(rng_reverse_bits(x), rng_reverse_bits(y));
}

// A 32-bit fraction as a float in [0, 1): the top 24 bits, exact in float and never 1.
static inline float rng_to_float(uint bits) { return (float)(bits >> 8) * 0x1.0p-24f; }

static inline bool rng_is_sobol(const Rng* r, uint d) { return r->sampler == SAMPLER_SOBOL && d < r->sobol_dims; }

static inline float rng_next(Rng* r) {
    uint d = r->dim;
    r->dim += 1u;
    if (rng_is_sobol(r, d)) {
        if (r->cached_pair != d >> 1) {
            r->cached_pair = d >> 1;
            r->cached = rng_sobol_pair(r, d >> 1);
        }
        return rng_to_float((d & 1u) ? r->cached.y : r->cached.x);
    }
    ulong z = r->stream + (ulong)(d + 1u) * 0x9e3779b97f4a7c15UL;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9UL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebUL;
    z ^= z >> 31;
    return rng_to_float((uint)(z >> 32));
}

// Two dimensions from one pair: the counter first moves to an even dimension (skipping one).
static inline float2 rng_next2(Rng* r) {
    r->dim = (r->dim + 1u) & ~1u;
    if (rng_is_sobol(r, r->dim)) {
        uint2 v = rng_sobol_pair(r, r->dim >> 1);
        r->dim += 2u;
        return (float2)(rng_to_float(v.x), rng_to_float(v.y));
    }
    float a = rng_next(r);
    float b = rng_next(r);
    return (float2)(a, b);
}

#endif
