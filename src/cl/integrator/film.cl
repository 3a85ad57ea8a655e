// Pixel filter importance sampling: each sample lands at an offset drawn from the filter and
// carries weight f/pdf (1 for the box; near 1 for the tabulated gaussian), and the pixel value
// is sum(w L) / sum(w), as in pbrt-v4's RGB film.
#ifndef KETTLE_INTEGRATOR_FILM_CL
#define KETTLE_INTEGRATOR_FILM_CL

#include "shared/types.h"
#include "common/math.cl"

static inline float filter_gaussian_1d(float x, float radius, float sigma) {
    float inv = 1.0f / (2.0f * sigma * sigma);
    return fmax(0.0f, exp(-x * x * inv) - exp(-radius * radius * inv));
}

// Piecewise-constant inverse cdf over [-radius, radius]; returns the offset and its weight f/pdf.
static inline float filter_sample_tabulated(__global const float* cdf, float integral, float radius,
                                     float sigma, float u, float* weight) {
    int lo = 0, hi = FILTER_TABLE_SIZE;  // find the bin with cdf[lo] <= u < cdf[lo + 1]
    while (hi - lo > 1) {
        int mid = (lo + hi) / 2;
        if (cdf[mid] <= u) lo = mid; else hi = mid;
    }
    float p_bin = cdf[lo + 1] - cdf[lo];
    float bin_width = 2.0f * radius / (float)FILTER_TABLE_SIZE;
    float frac = p_bin > 0.0f ? (u - cdf[lo]) / p_bin : 0.5f;
    float x = -radius + ((float)lo + clamp(frac, 0.0f, 1.0f)) * bin_width;
    float pdf = p_bin / bin_width;
    *weight = pdf > 0.0f ? filter_gaussian_1d(x, radius, sigma) / (pdf * integral) : 0.0f;
    return x;
}

// Offset from the pixel centre and the sample's filter weight.
static inline float2 film_sample_filter(__global const RenderParams* p, float2 u, float* weight) {
    if (p->filter_type == FILTER_BOX) {
        *weight = 1.0f;
        return (float2)((2.0f * u.x - 1.0f) * p->filter_radius_x, (2.0f * u.y - 1.0f) * p->filter_radius_y);
    }
    float wx, wy;
    float x = filter_sample_tabulated(p->filter_cdf_x, p->filter_integral_x, p->filter_radius_x,
                                      p->filter_sigma, u.x, &wx);
    float y = filter_sample_tabulated(p->filter_cdf_y, p->filter_integral_y, p->filter_radius_y,
                                      p->filter_sigma, u.y, &wy);
    *weight = wx * wy;
    return (float2)(x, y);
}

#endif
