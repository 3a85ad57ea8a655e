// Participating media along one ray segment: coefficients (homogeneous, or a trilinear density
// grid), distance sampling by delta tracking, transmittance by ratio tracking or by an unbiased
// ray march, and the deterministic distance pdf the MIS weights use. shared/types.h (Medium) has the conventions.
//
// Chromatic media: a homogeneous medium samples one channel's exponential (medium_sample_
// homogeneous). Grid tracking decides with the mean of the rgb coefficients and carries the ratio
// of the rgb ones in its weight (spectral tracking with the average as the hero, Kutz et al.
// 2017): a real collision at t then has the density mean(sigma_t)(t) exp(-int mean(sigma_t)), that
// of analogue tracking in the grey medium of mean coefficients (medium_distance_pdf). Its null
// weights exceed 1 in weakly extinguishing channels, so strongly coloured grids are noisy (grey
// steam is not); pbrt-v4's hero wavelength with spectral MIS would bound them.
#ifndef KETTLE_MEDIA_MEDIUM_CL
#define KETTLE_MEDIA_MEDIUM_CL

#include "shared/types.h"
#include "common/math.cl"
#include "common/rng.cl"

// Tentative collisions one tracking call takes at most: bounded time for optical depths up to
// ~1e5 over the majorant; a walk that reaches it ends (delta: absorbed; ratio: transmittance 0).
// Also the density lookups one unbiased march estimate takes before it stops its series.
#define MEDIUM_MAX_STEPS (1u << 17)
// Ratio tracking plays Russian roulette once its estimate falls below this.
#define MEDIUM_RATIO_RR_THRESHOLD 0.1f
// Midpoint steps of the MIS weights' deterministic optical depth, in voxels.
#define MEDIUM_PDF_STEP_VOXELS 0.5f

static inline float mean3(float3 v) { return (v.x + v.y + v.z) * (1.0f / 3.0f); }

// Random-number streams of the media, apart from the bounce dimensions of common/rng.cl: each
// path vertex has MEDIUM_STREAMS unbounded streams, each under a seed hashed from (seed, vertex,
// stream), drawn by the path's sampler (Sobol: a stream's first MEDIUM_STREAM_SOBOL_DIMS draws
// stratified across a pixel's samples, independent after). Not dimension offsets of the path's own stream: streams at dimensions 2^31 + k 2^18
// came out correlated (a cloud's shadow rays biased by 0.4-1%, 7-11 standard errors, in
// Media.PaddedAndCroppedGridsRenderTheSame; gone with hashed seeds).
#define MEDIUM_STREAMS 4u
// Under Sobol a stream's first draws are stratified (delta tracking's first step and its
// decision, a march's pivot offset, its first correction's keep draw and offset), the rest
// independent: beyond them the draws mean different things from sample to sample and
// stratification buys little for its cost.
#define MEDIUM_STREAM_SOBOL_DIMS 4u
#define MEDIUM_STREAM_TRACK 0u      // distance sampling along the path's ray
#define MEDIUM_STREAM_CAMERA_T 1u   // transmittance to an equi-angular point on that ray
#define MEDIUM_STREAM_EQ_SHADOW 2u  // the shadow ray from the equi-angular point
#define MEDIUM_STREAM_SHADOW 3u     // the shadow ray of the vertex (medium or surface)
static inline Rng rng_medium_stream(const Rng* r, uint vertex, uint stream) {
    Rng s = *r;
    s.seed = rng_pcg4d((uint4)(r->seed, vertex, stream, 0x9e3779b9u)).x;
    s.stream = rng_stream_key(s.pixel, s.sample, s.seed);
    s.dim = 0u;
    s.sobol_dims = MEDIUM_STREAM_SOBOL_DIMS;
    s.cached_pair = ~0u;
    return s;
}

// The medium on the side of a surface that `dir` points into: tri_medium's packed pair, ng the
// geometric normal (pointing outside). A pair with equal sides is no boundary: `current` stays.
static inline uint medium_toward(uint packed, uint current, float3 dir, float3 ng) {
    uint inside = packed & 0xffffu, outside = packed >> 16;
    if (inside == outside) return current;
    return dot(dir, ng) > 0.0f ? outside : inside;
}

// A ray o + t d in the medium's grid coordinates (affine maps keep t).
typedef struct {
    float3 o, d;
} GridRay;

static inline GridRay medium_grid_ray(const Medium* m, float3 o, float3 d) {
    GridRay g;
    g.o = (float3)(dot(m->grid_from_world[0].xyz, o) + m->grid_from_world[0].w,
                   dot(m->grid_from_world[1].xyz, o) + m->grid_from_world[1].w,
                   dot(m->grid_from_world[2].xyz, o) + m->grid_from_world[2].w);
    g.d = (float3)(dot(m->grid_from_world[0].xyz, d), dot(m->grid_from_world[1].xyz, d),
                   dot(m->grid_from_world[2].xyz, d));
    return g;
}

// [t0, t1] of the ray inside the box lo..hi (t0 > t1: it misses). Axes the ray runs parallel to
// are tested by position, never as 0 * inf.
static inline bool clip_ray_to_box(float3 o, float3 d, float3 lo, float3 hi, float* t0, float* t1) {
    float a = *t0, b = *t1;
    float oo[3] = {o.x, o.y, o.z}, dd[3] = {d.x, d.y, d.z}, l[3] = {lo.x, lo.y, lo.z}, h[3] = {hi.x, hi.y, hi.z};
    for (int i = 0; i < 3; ++i) {
        if (dd[i] == 0.0f) {
            if (oo[i] < l[i] || oo[i] > h[i]) return false;
            continue;
        }
        float inv = 1.0f / dd[i];
        float ta = (l[i] - oo[i]) * inv, tb = (h[i] - oo[i]) * inv;
        a = fmax(a, fmin(ta, tb));
        b = fmin(b, fmax(ta, tb));
    }
    *t0 = a;
    *t1 = b;
    return a < b;
}

// The part [t0, t1] of [0, tmax] where the medium can be nonzero: all of it for a homogeneous
// medium, the grid's box for a grid.
static inline bool medium_clip(const Medium* m, float3 o, float3 d, float tmax, float* t0, float* t1) {
    *t0 = 0.0f;
    *t1 = tmax;
    if (m->type != MEDIUM_GRID) return tmax > 0.0f;
    GridRay g = medium_grid_ray(m, o, d);
    return clip_ray_to_box(g.o, g.d, m->grid_lo.xyz, m->grid_hi.xyz, t0, t1);
}

// Whether p lies where the medium can be nonzero: anywhere for a homogeneous medium, in the box
// for a grid.
static inline bool medium_box_contains(const Medium* m, float3 p) {
    if (m->type != MEDIUM_GRID) return true;
    float3 q = medium_grid_ray(m, p, (float3)(0.0f)).o;
    return all(q >= m->grid_lo.xyz) && all(q <= m->grid_hi.xyz);
}

// Trilinear density at grid coordinate p: samples at integer coordinates, 0 beyond them.
static inline float medium_grid_density(__global const float* density, const Medium* m, float3 p) {
    if (!all_finite3(p)) return 0.0f;
    float3 f = floor(p);
    // The floor of a point outside the padded box reads only zeros: return before converting.
    if (f.x < -1.0f || f.y < -1.0f || f.z < -1.0f || f.x >= (float)m->nx || f.y >= (float)m->ny || f.z >= (float)m->nz)
        return 0.0f;
    int x0 = (int)f.x, y0 = (int)f.y, z0 = (int)f.z;
    float3 w = p - f;
    float sum = 0.0f;
    for (int k = 0; k < 2; ++k) {
        int z = z0 + k;
        if (z < 0 || z >= (int)m->nz) continue;
        float wz = k ? w.z : 1.0f - w.z;
        for (int j = 0; j < 2; ++j) {
            int y = y0 + j;
            if (y < 0 || y >= (int)m->ny) continue;
            float wy = j ? w.y : 1.0f - w.y;
            __global const float* row = density + m->density_offset + ((size_t)z * m->ny + (size_t)y) * m->nx;
            if (x0 >= 0) sum += wz * wy * (1.0f - w.x) * row[x0];
            if (x0 + 1 < (int)m->nx) sum += wz * wy * w.x * row[x0 + 1];
        }
    }
    return sum;
}

// sigma_a and sigma_s at distance t along the ray (g: the ray in grid coordinates).
static inline void medium_coefficients(__global const float* density, const Medium* m, const GridRay* g, float t,
                                       float3* sigma_a, float3* sigma_s) {
    float scale = m->type == MEDIUM_GRID ? medium_grid_density(density, m, g->o + t * g->d) : 1.0f;
    *sigma_a = m->sigma_a.xyz * scale;
    *sigma_s = m->sigma_s.xyz * scale;
}

// The majorant cells a ray crosses, in order (a 3D DDA in grid coordinates): each step gives the
// ray's interval [ta, tb] in the cell and the cell's majorant. Tracking restarts its exponential
// at every cell boundary, which the exponential's memorylessness allows. A grid without cells
// (mx = 0) is one cell with the medium's majorant.
typedef struct {
    float t, t_end;
    float3 t_next, t_delta;
    int3 cell, step;
    bool done;
} MajorantWalk;

static inline MajorantWalk majorant_walk_start(const Medium* m, const GridRay* g, float t0, float t1) {
    MajorantWalk w;
    w.t = t0;
    w.t_end = t1;
    w.done = !(t1 > t0);
    w.cell = (int3)(0);
    w.step = (int3)(0);
    w.t_next = (float3)(INFINITY);
    w.t_delta = (float3)(INFINITY);
    if (m->mx == 0u || w.done) return w;
    float3 p = g->o + t0 * g->d;
    float size = m->cell_size;
    float3 c = floor((p - m->grid_lo.xyz) / size);
    if (!all_finite3(c)) {
        w.done = true;
        return w;
    }
    // Rounding at the box's faces can put the entry point a hair outside: clamp into the grid.
    c = fmin(fmax(c, (float3)(0.0f)), (float3)((float)m->mx - 1.0f, (float)m->my - 1.0f, (float)m->mz - 1.0f));
    w.cell = convert_int3(c);
    float pp[3] = {p.x, p.y, p.z}, dd[3] = {g->d.x, g->d.y, g->d.z}, cc[3] = {c.x, c.y, c.z};
    float lo[3] = {m->grid_lo.x, m->grid_lo.y, m->grid_lo.z};
    float tn[3], td[3];
    int st[3];
    for (int a = 0; a < 3; ++a) {
        if (dd[a] > 0.0f) {
            tn[a] = t0 + (lo[a] + (cc[a] + 1.0f) * size - pp[a]) / dd[a];
            td[a] = size / dd[a];
            st[a] = 1;
        } else if (dd[a] < 0.0f) {
            tn[a] = t0 + (lo[a] + cc[a] * size - pp[a]) / dd[a];
            td[a] = -size / dd[a];
            st[a] = -1;
        } else {
            tn[a] = INFINITY;
            td[a] = INFINITY;
            st[a] = 0;
        }
    }
    w.t_next = (float3)(tn[0], tn[1], tn[2]);
    w.t_delta = (float3)(td[0], td[1], td[2]);
    w.step = (int3)(st[0], st[1], st[2]);
    return w;
}

// The next cell: false once the walk has passed t_end.
static inline bool majorant_walk_next(__global const float* density, const Medium* m, MajorantWalk* w, float* ta,
                                      float* tb, float* mu) {
    if (w->done) return false;
    *ta = w->t;
    if (m->mx == 0u) {
        *tb = w->t_end;
        *mu = m->majorant;
        w->done = true;
        return true;
    }
    *mu = density[m->majorant_offset + ((size_t)w->cell.z * m->my + (size_t)w->cell.y) * m->mx + (size_t)w->cell.x];
    float next = fmin(w->t_next.x, fmin(w->t_next.y, w->t_next.z));
    *tb = fmax(*ta, fmin(next, w->t_end));
    w->t = *tb;
    if (!(next < w->t_end)) {
        w->done = true;
        return true;
    }
    // Step across the nearest face (one axis; ties take the next call, an empty interval).
    if (w->t_next.x == next) {
        w->cell.x += w->step.x;
        w->t_next.x += w->t_delta.x;
    } else if (w->t_next.y == next) {
        w->cell.y += w->step.y;
        w->t_next.y += w->t_delta.y;
    } else {
        w->cell.z += w->step.z;
        w->t_next.z += w->t_delta.z;
    }
    if (w->cell.x < 0 || w->cell.y < 0 || w->cell.z < 0 || w->cell.x >= (int)m->mx || w->cell.y >= (int)m->my ||
        w->cell.z >= (int)m->mz)
        w->done = true;
    return true;
}

// Where the majorant's optical depth along the ray from ta reaches `limit` (an upper bound of
// the true depth, so the true one reaches it no sooner; no density lookups): tb if it stays below
// it. Deterministic, a property of the segment.
static inline float medium_majorant_depth_end(__global const float* density, const Medium* m, float3 o, float3 d,
                                              float ta, float tb, float limit) {
    if (m->type != MEDIUM_GRID) {
        float mu = max_component(m->sigma_a.xyz + m->sigma_s.xyz);
        return mu * (tb - ta) > limit ? ta + limit / mu : tb;
    }
    GridRay g = medium_grid_ray(m, o, d);
    MajorantWalk walk = majorant_walk_start(m, &g, ta, tb);
    float ca, cb, mu, tau = 0.0f;
    while (majorant_walk_next(density, m, &walk, &ca, &cb, &mu)) {
        float step = mu * (cb - ca);
        if (tau + step >= limit) return fmin(ca + (limit - tau) / mu, tb);
        tau += step;
    }
    return tb;
}

typedef struct {
    bool scattered;  // a real collision at t (else the ray passed to tmax)
    float t;
    float3 weight;   // multiplies the path throughput (zero: absorbed)
} MediumEvent;

// exp(-sigma_t len) per channel, 1 (not NaN) where sigma_t is 0 and len infinite.
static inline float3 medium_exp_depth(float3 st, float len) {
    return (float3)(st.x > 0.0f ? exp(-st.x * len) : 1.0f, st.y > 0.0f ? exp(-st.y * len) : 1.0f,
                    st.z > 0.0f ? exp(-st.z * len) : 1.0f);
}

// A homogeneous medium's distance, analytically: t from one channel's exponential, the channel
// chosen uniformly, so the density is the mean of the channels' sigma_t e^(-sigma_t t) (one-sample
// MIS over the channels, balance heuristic). The weights sigma_s T / mean(sigma_t T) and
// T / mean(T) stay below 3: a strongly coloured medium (tea) costs no more than a grey one, where
// deciding by the mean coefficient (as grids do) multiplies null-collision weights above 1.
static inline MediumEvent medium_sample_homogeneous(const Medium* m, float tmax, Rng* r) {
    MediumEvent ev;
    float3 st = m->sigma_a.xyz + m->sigma_s.xyz;
    float u = rng_next(r), uc = rng_next(r);
    float sc = uc < (1.0f / 3.0f) ? st.x : uc < (2.0f / 3.0f) ? st.y : st.z;
    float t = sc > 0.0f ? -log_fast(1.0f - u) / sc : INFINITY;
    ev.scattered = t < tmax;
    ev.t = ev.scattered ? t : tmax;
    float3 T = medium_exp_depth(st, ev.t);
    float p = ev.scattered ? mean3(st * T) : mean3(T);
    float3 w = ev.scattered ? m->sigma_s.xyz * T : T;
    ev.weight = p > 0.0f ? w / p : (float3)(0.0f);
    return ev;
}

// Delta tracking along [0, tmax] (grids): with probability mean(sigma_t) / majorant a tentative collision
// is real and scatters with weight sigma_s / mean(sigma_t) (the albedo; absorption lives in the
// weight, not in a terminated path), else it is null with weight sigma_n / mean(sigma_n).
static inline MediumEvent medium_sample_distance(__global const float* density, const Medium* m, float3 o, float3 d,
                                                 float tmax, Rng* r) {
    MediumEvent ev;
    ev.scattered = false;
    ev.t = tmax;
    ev.weight = (float3)(1.0f);
    if (m->type != MEDIUM_GRID) return medium_sample_homogeneous(m, tmax, r);
    float t0, t1;
    if (!(m->majorant > 0.0f) || !medium_clip(m, o, d, tmax, &t0, &t1)) return ev;
    GridRay g = medium_grid_ray(m, o, d);
    MajorantWalk walk = majorant_walk_start(m, &g, t0, t1);
    float ta, tb, mu;
    uint steps = 0;
    while (majorant_walk_next(density, m, &walk, &ta, &tb, &mu)) {
        if (!(mu > 0.0f)) continue;  // empty cell
        float t = ta;
        while (true) {
            t -= log_fast(1.0f - rng_next(r)) / mu;
            if (!(t < tb)) break;
            if (++steps > MEDIUM_MAX_STEPS) {
                ev.weight = (float3)(0.0f);  // out of steps: bounded time over an unbiased answer
                return ev;
            }
            float3 sa, ss;
            medium_coefficients(density, m, &g, t, &sa, &ss);
            float3 st = sa + ss;
            float real = mean3(st);
            if (rng_next(r) * mu < real) {
                ev.scattered = true;
                ev.t = t;
                ev.weight *= ss / real;
                return ev;
            }
            ev.weight *= ((float3)(mu) - st) / (mu - real);
        }
    }
    return ev;
}

// The part [*t0, *t1] of [ta, tb] of the ray where grid m can be nonzero: false where there is
// none (an empty interval, a grid of zeros, a ray past its box), whose transmittance is 1.
static inline bool medium_grid_span(const Medium* m, float3 o, float3 d, float ta, float tb, float* t0, float* t1) {
    if (!(tb > ta) || !(m->majorant > 0.0f) || !medium_clip(m, o, d, tb, t0, t1)) return false;
    *t0 = fmax(*t0, ta);
    return *t1 > *t0;
}

// Transmittance over [ta, tb] of the ray: exact for a homogeneous medium, ratio tracking
// (unbiased, with Russian roulette below MEDIUM_RATIO_RR_THRESHOLD) for a grid.
static inline float3 medium_transmittance(__global const float* density, const Medium* m, float3 o, float3 d,
                                          float ta, float tb, Rng* r) {
    if (!(tb > ta)) return (float3)(1.0f);
    if (m->type != MEDIUM_GRID) return medium_exp_depth(m->sigma_a.xyz + m->sigma_s.xyz, tb - ta);
    float t0, t1;
    if (!medium_grid_span(m, o, d, ta, tb, &t0, &t1)) return (float3)(1.0f);
    GridRay g = medium_grid_ray(m, o, d);
    MajorantWalk walk = majorant_walk_start(m, &g, t0, t1);
    float3 T = (float3)(1.0f);
    float ca, cb, mu;
    uint steps = 0;
    while (majorant_walk_next(density, m, &walk, &ca, &cb, &mu)) {
        if (!(mu > 0.0f)) continue;  // empty cell
        float t = ca;
        while (true) {
            t -= log_fast(1.0f - rng_next(r)) / mu;
            if (!(t < cb)) break;
            if (++steps > MEDIUM_MAX_STEPS) return (float3)(0.0f);
            float3 sa, ss;
            medium_coefficients(density, m, &g, t, &sa, &ss);
            T *= (float3)(1.0f) - (sa + ss) / mu;
            float q = max_component(T);
            if (q < MEDIUM_RATIO_RR_THRESHOLD) {
                if (!(rng_next(r) < q)) return (float3)(0.0f);
                T /= q;
            }
        }
    }
    return T;
}

// The integral of the density over [t0, t1] of grid ray g by a fixed-step sum: steps of about
// step_voxels grid units (at most max_steps), each sampled at `offset` (0..1) into its step: the
// biased ray marcher's (MEDIA_SAMPLING_MARCH), which jitters the offset once per ray.
static inline float medium_grid_depth_sum(__global const float* density, const Medium* m, const GridRay* g, float t0,
                                          float t1, float step_voxels, uint max_steps, float offset) {
    float span = (t1 - t0) * length(g->d);
    // fmin(fmax()) and not clamp: a NaN span (0 * inf) must not reach the conversion.
    uint n = (uint)fmin(fmax(ceil(span / step_voxels), 1.0f), (float)max_steps);
    float h = (t1 - t0) / (float)n;
    float sum = 0.0f;
    for (uint i = 0; i < n; ++i) sum += medium_grid_density(density, m, g->o + (t0 + (i + offset) * h) * g->d);
    return sum * h;
}

// The ray marcher's transmittance over [ta, tb] (MEDIA_SAMPLING_MARCH): exp(-tau) of the optical
// depth summed at steps of `step_voxels` grid units, offset by one jitter. Biased high.
static inline float3 medium_transmittance_marched(__global const float* density, const Medium* m, float3 o, float3 d,
                                                  float ta, float tb, float step_voxels, Rng* r) {
    float jitter = rng_next(r);
    float t0, t1;
    if (m->type != MEDIUM_GRID) return medium_transmittance(density, m, o, d, ta, tb, r);  // exact anyway
    if (!medium_grid_span(m, o, d, ta, tb, &t0, &t1)) return (float3)(1.0f);
    GridRay g = medium_grid_ray(m, o, d);
    float depth = medium_grid_depth_sum(density, m, &g, t0, t1, fmax(step_voxels, 1e-3f), MEDIUM_MAX_STEPS, jitter);
    return exp(-(m->sigma_a.xyz + m->sigma_s.xyz) * depth);
}

// Steps of one march in one majorant cell at most (a cell whose majorant comes from one dense
// voxel would otherwise take thousands); the march is unbiased for any step count.
#define MEDIUM_MARCH_MAX_CELL_STEPS 64u

// The integral of the unit density over [t0, t1] of grid ray g, marched through the majorant
// cells (empty ones skipped: their density is 0): in each cell steps of at most step_voxels and
// of at most step_depth majorant optical depth, but at most MEDIUM_MARCH_MAX_CELL_STEPS of them
// (which may override both), every step sampled at `offset` (0..1) into it. Unbiased for a uniform offset (systematic sampling), and accurate
// wherever the density is smooth at the voxel scale. *steps counts the density lookups (0: the
// ray crossed no non-empty cell, so the integral is exactly 0).
static inline float medium_grid_depth_marched(__global const float* density, const Medium* m, const GridRay* g,
                                              float t0, float t1, float step_voxels, float step_depth, float offset,
                                              uint* steps) {
    MajorantWalk walk = majorant_walk_start(m, g, t0, t1);
    float voxels_per_t = length(g->d);
    float ca, cb, mu, sum = 0.0f;
    while (majorant_walk_next(density, m, &walk, &ca, &cb, &mu)) {
        if (!(mu > 0.0f) || !(cb > ca)) continue;  // empty cell
        float len = cb - ca;
        // fmin(fmax()) and not clamp: a NaN count must not reach the conversion.
        float n_f = ceil(fmax(len * voxels_per_t / step_voxels, mu * len / step_depth));
        uint n = (uint)fmin(fmax(n_f, 1.0f), (float)MEDIUM_MARCH_MAX_CELL_STEPS);
        *steps += n;
        float h = len / (float)n, cell = 0.0f;
        for (uint i = 0; i < n; ++i) cell += medium_grid_density(density, m, g->o + (ca + ((float)i + offset) * h) * g->d);
        sum += cell * h;
    }
    return sum;
}

// Transmittance over [ta, tb] by an unbiased ray march: exp(-s D) for unit-density optical depth
// D = int density and rgb coefficients s, as exp(-s c) sum_k (s (c - D))^k / k! around a pivot c,
// one jittered march (medium_grid_depth_marched). Each (c - D) of a term is a further independent
// march, so every term is unbiased; the first correction is taken with probability
// MEDIUM_SERIES_FIRST_KEEP, later ones by Russian roulette on the size of the term so far, which
// makes the sum unbiased too (the power-series estimators of Georgiev et al. 2019 with a marched
// pivot, as in Kettunen et al. 2021). Marches are nearly
// exact, so the terms fall fast and the noise is that of ray marching, without its bias (exp of
// an unbiased depth is biased high). An estimate can be slightly negative. A pivot transmittance
// below MEDIUM_RATIO_RR_THRESHOLD plays Russian roulette before the corrections are marched.
#define MEDIUM_SERIES_TAIL 0.05f  // later terms smaller than this are taken with probability |term| / it
// The first correction is a small (a march is nearly exact) zero-mean-ish term that cost a whole
// march: taken half the time (twice its size), the plume lit from inside in single scattering
// rendered in 1.10 s instead of 1.29 s for 1.05x the relMSE (64 spp, 6 rounds x 2 seeds,
// interleaved, 2-core AMD EPYC).
#define MEDIUM_SERIES_FIRST_KEEP 0.5f
static inline float3 medium_transmittance_series(__global const float* density, const Medium* m, float3 o, float3 d,
                                                 float ta, float tb, Rng* r) {
    if (!(tb > ta)) return (float3)(1.0f);
    if (m->type != MEDIUM_GRID) return medium_exp_depth(m->sigma_a.xyz + m->sigma_s.xyz, tb - ta);
    float t0, t1;
    if (!medium_grid_span(m, o, d, ta, tb, &t0, &t1)) return (float3)(1.0f);
    GridRay g = medium_grid_ray(m, o, d);
    float3 s = m->sigma_a.xyz + m->sigma_s.xyz;
    uint steps = 0;
    float c = medium_grid_depth_marched(density, m, &g, t0, t1, 1.0f, 1.0f, rng_next(r), &steps);
    // Only where no non-empty cell was crossed is the depth known to be 0. A pivot of 0 elsewhere
    // may have missed density between its samples: the corrections still see it.
    if (steps == 0u) return (float3)(1.0f);
    float3 T = exp(-s * c);
    float q = max_component(T);
    if (q < MEDIUM_RATIO_RR_THRESHOLD) {
        if (!(rng_next(r) < q)) return (float3)(0.0f);
        T /= q;
    }
    float3 term = (float3)(1.0f), sum = (float3)(1.0f);
    for (uint k = 1u;; ++k) {
        float keep = k > 1u ? fmin(1.0f, max_component(fabs(term)) / MEDIUM_SERIES_TAIL) : MEDIUM_SERIES_FIRST_KEEP;
        if (!(rng_next(r) < keep)) break;
        term /= keep;
        // Bounded time over an unbiased answer: a series still growing after MEDIUM_MAX_STEPS
        // lookups (terms s (c - X) far above 1) gives the pivot's transmittance, which is bounded.
        if (steps > MEDIUM_MAX_STEPS) return T;
        float x = medium_grid_depth_marched(density, m, &g, t0, t1, 1.0f, 1.0f, rng_next(r), &steps);
        term *= s * ((c - x) / (float)k);
        if (!all_finite3(term)) return T;  // (fmin(1, NaN) would keep the loop going)
        sum += term;
    }
    return T * sum;
}

// The density with which delta tracking (medium_sample_distance) puts a real collision at t on
// [0, tmax] (sub-normalised: what passes carries the rest), in the grey medium of mean
// coefficients: mean(sigma_t)(t) exp(-int_0^t mean(sigma_t)). Exact for a homogeneous medium;
// for a grid the optical depth is a deterministic midpoint sum (steps of MEDIUM_PDF_STEP_VOXELS
// through the non-empty majorant cells), so the MIS weights that use it still sum to one at every
// point.
static inline float medium_distance_pdf(__global const float* density, const Medium* m, float3 o, float3 d, float t) {
    if (m->type != MEDIUM_GRID) {
        float3 st = m->sigma_a.xyz + m->sigma_s.xyz;
        return mean3(st * medium_exp_depth(st, t));  // medium_sample_homogeneous's density
    }
    float t0, t1;
    // t1 < t: t lies beyond the box, where tracking never collides (the trilinear density may not
    // have reached 0 there: a uniformgrid's box ends half a voxel before it does).
    if (!medium_clip(m, o, d, t, &t0, &t1) || t1 < t) return 0.0f;
    GridRay g = medium_grid_ray(m, o, d);
    float st_unit = mean3(m->sigma_a.xyz + m->sigma_s.xyz);
    uint steps = 0;
    // The voxel rule alone: the depth rule serves the random march's variance, not a midpoint sum.
    float depth = medium_grid_depth_marched(density, m, &g, t0, t1, MEDIUM_PDF_STEP_VOXELS, INFINITY, 0.5f, &steps);
    float at_t = medium_grid_density(density, m, g.o + t * g.d);
    return st_unit * at_t * exp(-st_unit * depth);
}

#endif
