// What shading needs at a ray/triangle hit: position, normals, uv, dp/du, dp/dv, and the pixel
// footprint (dp/dx, dp/dy, duv/dx, duv/dy): from the ray differentials at a camera ray's hit,
// from the ray cone past the first bounce (see Ray in camera/camera.cl).
#ifndef KETTLE_GEOMETRY_SURFACE_CL
#define KETTLE_GEOMETRY_SURFACE_CL

#include "shared/types.h"
#include "common/math.cl"
#include "accel/bvh.cl"
#include "camera/camera.cl"

typedef struct {
    float3 p;
    float3 ng;     // geometric normal (faces the same side as ns)
    float3 ns;     // interpolated shading normal
    float2 uv;
    float3 dpdu, dpdv;
    float3 dpdx, dpdy;  // zero when the ray has no differentials
    float2 duvdx, duvdy;
    uint material;
} SurfaceHit;

// The unit geometric and shading normals at hit `h`: the winding's normal, turned to the side of
// the interpolated vertex normals when the mesh has them (then it points to the outside of a
// MediumInterface or a dielectric, as in pbrt-v4).
static inline float3 surface_normals(__global const Triangle* tris, __global const TriangleInfo* infos,
                                     __global const Vertex* verts, Hit h, float3* ns_out) {
    Triangle tri = tris[h.prim];
    TriangleInfo info = infos[h.prim];
    Vertex v0 = verts[info.i0], v1 = verts[info.i1], v2 = verts[info.i2];
    float3 ng = normalize(cross(tri.v0.xyz - tri.v2.xyz, tri.v1.xyz - tri.v2.xyz));
    float3 ns = ng;
    if (v0.normal.w > 0.0f) {
        float3 n = (1.0f - h.b1 - h.b2) * v0.normal.xyz + h.b1 * v1.normal.xyz + h.b2 * v2.normal.xyz;
        float len2 = dot(n, n);
        if (len2 > 0.0f) ns = n * rsqrt(len2);
        if (dot(ng, ns) < 0.0f) ng = -ng;
    }
    *ns_out = ns;
    return ng;
}

// The triangle's vertex uv; pbrt's default when a mesh has none: (0,0), (1,0), (1,1) on every
// triangle.
static inline void surface_vertex_uvs(Vertex v0, Vertex v1, Vertex v2, float2* uv0, float2* uv1, float2* uv2) {
    *uv0 = v0.uv.z > 0.0f ? v0.uv.xy : (float2)(0.0f, 0.0f);
    *uv1 = v1.uv.z > 0.0f ? v1.uv.xy : (float2)(1.0f, 0.0f);
    *uv2 = v2.uv.z > 0.0f ? v2.uv.xy : (float2)(1.0f, 1.0f);
}

// d/du and d/dv of a quantity interpolated linearly over the triangle from its vertex values a0,
// a1, a2, by its vertex uv; false (outputs untouched) where the uv are degenerate.
static inline bool surface_uv_derivatives(float3 a0, float3 a1, float3 a2, float2 uv0, float2 uv1, float2 uv2,
                                          float3* ddu, float3* ddv) {
    float2 duv02 = uv0 - uv2, duv12 = uv1 - uv2;
    float3 d02 = a0 - a2, d12 = a1 - a2;
    float det = duv02.x * duv12.y - duv02.y * duv12.x;
    if (!(fabs(det) > 1e-12f)) return false;
    float inv = 1.0f / det;
    *ddu = (duv12.y * d02 - duv02.y * d12) * inv;
    *ddv = (duv02.x * d12 - duv12.x * d02) * inv;
    return true;
}

// How the interpolated shading normal turns along u and v at hit `h` (pbrt-v4's dn/du, dn/dv of
// a triangle): the interpolated normal's derivatives over its length, whose tangential part is
// the unit normal's; zero for a mesh without vertex normals (flat) or with degenerate uv.
static inline void surface_normal_derivatives(__global const TriangleInfo* infos, __global const Vertex* verts, Hit h,
                                              float3* dndu, float3* dndv) {
    TriangleInfo info = infos[h.prim];
    Vertex v0 = verts[info.i0], v1 = verts[info.i1], v2 = verts[info.i2];
    *dndu = *dndv = (float3)(0.0f);
    if (!(v0.normal.w > 0.0f)) return;
    float3 n = (1.0f - h.b1 - h.b2) * v0.normal.xyz + h.b1 * v1.normal.xyz + h.b2 * v2.normal.xyz;
    float len2 = dot(n, n);
    if (!(len2 > 0.0f)) return;
    float2 uv0, uv1, uv2;
    surface_vertex_uvs(v0, v1, v2, &uv0, &uv1, &uv2);
    float3 du, dv;
    if (!surface_uv_derivatives(v0.normal.xyz, v1.normal.xyz, v2.normal.xyz, uv0, uv1, uv2, &du, &dv)) return;
    float r = rsqrt(len2);
    *dndu = du * r;
    *dndv = dv * r;
}

// Position, normals and uv of hit `h` (triangle in BVH order).
static inline SurfaceHit surface_from_hit(__global const Triangle* tris, __global const TriangleInfo* infos,
                                   __global const Vertex* verts, Hit h, const Ray* ray) {
    Triangle tri = tris[h.prim];
    TriangleInfo info = infos[h.prim];
    Vertex v0 = verts[info.i0], v1 = verts[info.i1], v2 = verts[info.i2];
    float b0 = 1.0f - h.b1 - h.b2;
    SurfaceHit s;
    float3 p0 = tri.v0.xyz, p1 = tri.v1.xyz, p2 = tri.v2.xyz;
    s.p = b0 * p0 + h.b1 * p1 + h.b2 * p2;
    s.material = info.material;

    s.ng = surface_normals(tris, infos, verts, h, &s.ns);

    float2 uv0, uv1, uv2;
    surface_vertex_uvs(v0, v1, v2, &uv0, &uv1, &uv2);
    s.uv = b0 * uv0 + h.b1 * uv1 + h.b2 * uv2;
    if (!surface_uv_derivatives(p0, p1, p2, uv0, uv1, uv2, &s.dpdu, &s.dpdv)) {
        Frame f = frame_from_normal(s.ng);
        s.dpdu = f.t;
        s.dpdv = f.b;
    }

    // Footprint: intersect the offset rays with the tangent plane, then express the offsets
    // in (u, v) by least squares on dp/du, dp/dv.
    s.dpdx = s.dpdy = (float3)(0.0f);
    s.duvdx = s.duvdy = (float2)(0.0f);
    if (!ray->has_differentials && ray->cone_spread > 0.0f) {
        // Ray-cone rule (see Ray): width w across the ray, w / |cos| along its projection.
        float w = ray->cone_width + ray->cone_spread * h.t;
        float cos_i = fabs(dot(ray->d, s.ng));
        float3 along = ray->d - s.ng * dot(ray->d, s.ng);
        float len = length(along);
        Frame f = frame_from_normal(s.ng);
        along = len > 1e-6f ? along / len : f.t;
        float3 across = cross(s.ng, along);
        s.dpdx = along * (w / fmax(cos_i, 1e-3f));
        s.dpdy = across * w;
    }
    if (ray->has_differentials) {
        float d = dot(s.ng, s.p);
        float tx = (d - dot(s.ng, ray->ox)) / dot(s.ng, ray->dx);
        float ty = (d - dot(s.ng, ray->oy)) / dot(s.ng, ray->dy);
        if (isfinite(tx) && isfinite(ty)) {
            s.dpdx = ray->ox + tx * ray->dx - s.p;
            s.dpdy = ray->oy + ty * ray->dy - s.p;
        }
    }
    // The footprint in (u, v): least squares of dp/dx, dp/dy on dp/du, dp/dv.
    float a00 = dot(s.dpdu, s.dpdu), a01 = dot(s.dpdu, s.dpdv), a11 = dot(s.dpdv, s.dpdv);
    float inv_det = 1.0f / (a00 * a11 - a01 * a01);
    if (isfinite(inv_det)) {
        float bx0 = dot(s.dpdu, s.dpdx), bx1 = dot(s.dpdv, s.dpdx);
        float by0 = dot(s.dpdu, s.dpdy), by1 = dot(s.dpdv, s.dpdy);
        s.duvdx = (float2)(a11 * bx0 - a01 * bx1, a00 * bx1 - a01 * bx0) * inv_det;
        s.duvdy = (float2)(a11 * by0 - a01 * by1, a00 * by1 - a01 * by0) * inv_det;
    }
    return s;
}

// Ray origin just off the surface on the side of `dir`: an offset along the geometric normal
// scaled with the magnitude of the position, so it stays above float rounding far from the origin.
static inline float3 surface_offset_origin(float3 p, float3 ng, float3 dir) {
    float3 ap = fabs(p);
    float scale = 1e-4f * fmax(1.0f, fmax(ap.x, fmax(ap.y, ap.z)));
    float3 offset = ng * scale;
    return dot(dir, ng) >= 0.0f ? p + offset : p - offset;
}

#endif
