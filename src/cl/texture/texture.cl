// Image textures: bilinear lookup with repeat wrap at pbrt-v4's (u', 1 - v'), where
// uv' = uv * scale + delta and texel centres sit at half-integer coordinates.
#ifndef KETTLE_TEXTURE_CL
#define KETTLE_TEXTURE_CL

#include "shared/types.h"

static inline int texture_wrap(int i, int n) {
    int m = i % n;
    return m < 0 ? m + n : m;
}

static inline float3 texture_texel(__global const float4* texels, __global const TextureInfo* t, int x, int y) {
    x = texture_wrap(x, (int)t->width);
    y = texture_wrap(y, (int)t->height);
    return texels[t->offset + (uint)y * t->width + (uint)x].xyz;
}

static inline float3 texture_lookup(__global const float4* texels, __global const TextureInfo* t, float2 uv) {
    float u = uv.x * t->uscale + t->udelta;
    float v = 1.0f - (uv.y * t->vscale + t->vdelta);  // image rows run down, v runs up
    // Wrap before scaling to texels so large uv stay precise.
    u -= floor(u);
    v -= floor(v);
    float x = u * (float)t->width - 0.5f, y = v * (float)t->height - 0.5f;
    // Clamped before the conversion: float -> int of NaN (a NaN uv) is undefined in OpenCL C.
    float fx = fmin(fmax(floor(x), -1.0f), (float)t->width), fy = fmin(fmax(floor(y), -1.0f), (float)t->height);
    int x0 = (int)fx, y0 = (int)fy;
    float ax = x - fx, ay = y - fy;
    return (1.0f - ax) * (1.0f - ay) * texture_texel(texels, t, x0, y0) +
           ax * (1.0f - ay) * texture_texel(texels, t, x0 + 1, y0) +
           (1.0f - ax) * ay * texture_texel(texels, t, x0, y0 + 1) +
           ax * ay * texture_texel(texels, t, x0 + 1, y0 + 1);
}

#endif
