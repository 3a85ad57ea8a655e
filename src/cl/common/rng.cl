// Counter-based random numbers: every value is a hash of (pixel, sample, dimension, seed), where
// the dimension counter restarts at a fixed offset at each bounce. A seed reproduces an image on a
// device exactly, and two kernel organisations draw the same numbers for the same path vertex.
#ifndef KETTLE_COMMON_RNG_CL
#define KETTLE_COMMON_RNG_CL

// Dimensions before bounce 0 (pixel filter, lens), then RNG_DIMS_PER_BOUNCE per bounce: bounce b
// draws dimensions [RNG_CAMERA_DIMS + b * RNG_DIMS_PER_BOUNCE, ...).
#define RNG_CAMERA_DIMS 4u
#define RNG_DIMS_PER_BOUNCE 16u

typedef struct {
    uint pixel, sample, seed, dim;
} Rng;

// pcg4d, Jarzynski & Olano 2020, "Hash Functions for GPU Rendering" (JCGT 9(3)).
static inline uint4 rng_pcg4d(uint4 v) {
    v = v * 1664525u + 1013904223u;
    v.x += v.y * v.w; v.y += v.z * v.x; v.z += v.x * v.y; v.w += v.y * v.z;
    v ^= v >> 16u;
    v.x += v.y * v.w; v.y += v.z * v.x; v.z += v.x * v.y; v.w += v.y * v.z;
    return v;
}

static inline Rng rng_make(uint pixel, uint sample, uint seed) {
    Rng r;
    r.pixel = pixel; r.sample = sample; r.seed = seed; r.dim = 0u;
    return r;
}

static inline void rng_start_bounce(Rng* r, uint bounce) { r->dim = RNG_CAMERA_DIMS + bounce * RNG_DIMS_PER_BOUNCE; }

// Uniform in [0, 1): the top 24 bits, so the value is exact in float and never 1.
static inline float rng_next(Rng* r) {
    uint4 h = rng_pcg4d((uint4)(r->pixel, r->sample, r->dim, r->seed));
    r->dim += 1u;
    return (float)(h.x >> 8) * 0x1.0p-24f;
}

static inline float2 rng_next2(Rng* r) {
    float a = rng_next(r);
    float b = rng_next(r);
    return (float2)(a, b);
}

#endif
