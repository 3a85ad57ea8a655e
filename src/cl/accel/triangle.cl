// Watertight ray/triangle intersection (Woop, Benthin, Wald 2013, JCGT 2(1)): the ray is sheared
// so it runs along +z, and the 2D edge functions are evaluated on exactly the same transformed
// vertex values for both triangles sharing an edge, so no ray slips between them.
#ifndef KETTLE_ACCEL_TRIANGLE_CL
#define KETTLE_ACCEL_TRIANGLE_CL

#include "shared/types.h"


// Per-ray shear, computed once per ray: the axis kz where |d| is largest becomes z, and
// permute() moves a vector's (kx, ky, kz) components into (x, y, z) with two vector selects.
// Woop et al. also swap kx and ky when d[kz] < 0 to keep the winding; with two-sided tests
// (hit when U, V, W share a sign, either sign) that swap only flips every sign, so it is left out.
typedef struct {
    float3 origin;
    float3 shear;  // (Sx, Sy, Sz)
    int kz;
} RayShear;

static inline float3 ray_shear_permute(int kz, float3 v) {
    return kz == 0 ? v.yzx : (kz == 1 ? v.zxy : v);
}

static inline RayShear ray_shear_make(float3 o, float3 d) {
    float3 ad = fabs(d);
    RayShear s;
    s.kz = (ad.x > ad.y) ? ((ad.x > ad.z) ? 0 : 2) : ((ad.y > ad.z) ? 1 : 2);
    float3 pd = ray_shear_permute(s.kz, d);
    s.shear = (float3)(pd.x / pd.z, pd.y / pd.z, 1.0f / pd.z);
    s.origin = o;
    return s;
}

// Intersects [tmin, *tmax). On a hit, shrinks *tmax and returns barycentrics of v1, v2.
static inline bool triangle_intersect(const RayShear* s, float tmin, float* tmax, float3 p0, float3 p1,
                               float3 p2, float* out_b1, float* out_b2) {
    // At the start of the body it covers this function only (C99 7.12.2); at file scope it would
    // stay in force for every file included after this one and change their rounding.
#pragma OPENCL FP_CONTRACT OFF
    // No fused multiply-add here: the edge functions must be exact negatives of each other for
    // the two triangles that share an edge, and the sheared vertices the same for both. Every
    // product is its own statement: C99 (and so OpenCL C) contracts a * b - c into an fma only
    // within one expression, so this holds whether or not a compiler honours FP_CONTRACT.
    float3 a = ray_shear_permute(s->kz, p0 - s->origin);
    float3 b = ray_shear_permute(s->kz, p1 - s->origin);
    float3 c = ray_shear_permute(s->kz, p2 - s->origin);
    float sxa = s->shear.x * a.z, sya = s->shear.y * a.z;
    float sxb = s->shear.x * b.z, syb = s->shear.y * b.z;
    float sxc = s->shear.x * c.z, syc = s->shear.y * c.z;
    float ax = a.x - sxa, ay = a.y - sya;
    float bx = b.x - sxb, by = b.y - syb;
    float cx = c.x - sxc, cy = c.y - syc;
    float u0 = cx * by, u1 = cy * bx;
    float v0 = ax * cy, v1 = ay * cx;
    float w0 = bx * ay, w1 = by * ax;
    float u = u0 - u1, v = v0 - v1, w = w0 - w1;
#ifdef KETTLE_HAS_FP64
    if (u == 0.0f || v == 0.0f || w == 0.0f) {
        // The edge passes (nearly) through the ray: decide in double, as the paper prescribes.
        u = (float)((double)cx * (double)by - (double)cy * (double)bx);
        v = (float)((double)ax * (double)cy - (double)ay * (double)cx);
        w = (float)((double)bx * (double)ay - (double)by * (double)ax);
    }
#endif
    if ((u < 0.0f || v < 0.0f || w < 0.0f) && (u > 0.0f || v > 0.0f || w > 0.0f)) return false;
    float det = u + v + w;
    if (det == 0.0f) return false;
    float az = s->shear.z * a.z, bz = s->shear.z * b.z, cz = s->shear.z * c.z;
    float t_scaled = u * az + v * bz + w * cz;
    // Compare t against the interval without dividing (sign of det decides the direction).
    if (det > 0.0f) {
        if (t_scaled <= tmin * det || t_scaled >= *tmax * det) return false;
    } else {
        if (t_scaled >= tmin * det || t_scaled <= *tmax * det) return false;
    }
    float inv_det = 1.0f / det;
    float t = t_scaled * inv_det;
    if (!(t > tmin && t < *tmax)) return false;  // rounding of the division
    *tmax = t;
    *out_b1 = v * inv_det;
    *out_b2 = w * inv_det;
    return true;
}

#endif
