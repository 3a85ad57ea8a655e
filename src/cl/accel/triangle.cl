// Watertight ray/triangle intersection (Woop, Benthin, Wald 2013, JCGT 2(1)): the ray is sheared
// so it runs along +z, and the 2D edge functions are evaluated on exactly the same transformed
// vertex values for both triangles sharing an edge, so no ray slips between them.
#ifndef KETTLE_ACCEL_TRIANGLE_CL
#define KETTLE_ACCEL_TRIANGLE_CL

#include "shared/types.h"

// Per-ray shear: rows that map (v - origin) to the sheared frame. Computed once per ray.
typedef struct {
    float3 origin;
    float3 row_x, row_y, row_z;  // Ax = dot(row_x, A) = A[kx] - Sx A[kz], ..., Az = Sz A[kz]
} RayShear;

inline RayShear ray_shear_make(float3 o, float3 d) {
    float3 ad = fabs(d);
    int kz = (ad.x > ad.y) ? ((ad.x > ad.z) ? 0 : 2) : ((ad.y > ad.z) ? 1 : 2);
    int kx = kz == 2 ? 0 : kz + 1;
    int ky = kx == 2 ? 0 : kx + 1;
    float dz = kz == 0 ? d.x : (kz == 1 ? d.y : d.z);
    if (dz < 0.0f) { int tmp = kx; kx = ky; ky = tmp; }  // keep the winding of the edge tests
    float dx = kx == 0 ? d.x : (kx == 1 ? d.y : d.z);
    float dy = ky == 0 ? d.x : (ky == 1 ? d.y : d.z);
    float sx = dx / dz, sy = dy / dz, sz = 1.0f / dz;
    float3 ex = (float3)(kx == 0, kx == 1, kx == 2);
    float3 ey = (float3)(ky == 0, ky == 1, ky == 2);
    float3 ez = (float3)(kz == 0, kz == 1, kz == 2);
    RayShear s;
    s.origin = o;
    s.row_x = ex - sx * ez;
    s.row_y = ey - sy * ez;
    s.row_z = sz * ez;
    return s;
}

// Intersects [tmin, *tmax). On a hit, shrinks *tmax and returns barycentrics of v1, v2.
inline bool triangle_intersect(const RayShear* s, float tmin, float* tmax, float3 p0, float3 p1,
                               float3 p2, float* out_b1, float* out_b2) {
#pragma OPENCL FP_CONTRACT OFF
    // No fused multiply-add here: the edge functions must be exact negatives of each other for
    // the two triangles that share an edge.
    float3 a = p0 - s->origin, b = p1 - s->origin, c = p2 - s->origin;
    // Exact shear: each row has one 1 and one -S entry (or a single S), zeros add exactly.
    float ax = dot(s->row_x, a), ay = dot(s->row_y, a);
    float bx = dot(s->row_x, b), by = dot(s->row_y, b);
    float cx = dot(s->row_x, c), cy = dot(s->row_y, c);
    float u = cx * by - cy * bx;
    float v = ax * cy - ay * cx;
    float w = bx * ay - by * ax;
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
    float az = dot(s->row_z, a), bz = dot(s->row_z, b), cz = dot(s->row_z, c);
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
