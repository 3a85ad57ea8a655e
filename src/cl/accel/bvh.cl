// BVH traversal over BvhNode (two children, both boxes in the parent). Closest hit and any hit.
// A private stack; leaves are intersected as soon as their parent box test passes, and the nearer
// inner child is visited first.
#ifndef KETTLE_ACCEL_BVH_CL
#define KETTLE_ACCEL_BVH_CL

#include "shared/types.h"
#include "accel/triangle.cl"

#define BVH_STACK_SIZE 64

typedef struct {
    float t;
    uint prim;  // ~0u: no hit
    float b1, b2;
} Hit;

// Slab test against [tmin, tmax]; returns the entry distance or INFINITY. The exit distance is
// widened by 1 + 2 gamma(3) (pbrt's bound) so rounding never culls a box the ray grazes.
// (lo - org) * inv_dir, not lo * inv_dir - org * inv_dir: the latter saves a subtraction but
// rounds differently for the two planes of a flat (zero-thickness) box and culls rays that cross
// it (measured: 0.02% of the vertex-aimed rays in Bvh.ClosestAndAnyHitMatchBruteForce).
inline float bvh_box_entry(float3 lo, float3 hi, float3 org, float3 inv_dir, float tmin, float tmax) {
    float3 t0 = (lo - org) * inv_dir;
    float3 t1 = (hi - org) * inv_dir;
    float3 tn = fmin(t0, t1), tf = fmax(t0, t1);  // fmin/fmax drop the NaN of 0 * inf
    float enter = fmax(fmax(tn.x, tn.y), fmax(tn.z, tmin));
    float exit = fmin(fmin(tf.x, tf.y), tf.z) * 1.00000036f;
    exit = fmin(exit, tmax);
    return enter <= exit ? enter : INFINITY;
}

// 1/d with zero components replaced by a huge finite value of the same sign: a ray lying exactly
// in a box face (o == lo, d == 0) then gets slab distances 0 and +huge instead of 0 * inf = NaN,
// which would cull the box (found by the vertex-aimed rays of Bvh.ClosestAndAnyHitMatchBruteForce).
inline float3 bvh_safe_inverse(float3 d) {
    float3 tiny = copysign((float3)(1e-30f), d);
    float3 safe = select(d, tiny, isequal(d, (float3)(0.0f)));
    return (float3)(1.0f) / safe;
}

// any_hit: stop at the first hit in [tmin, tmax) (shadow rays).
inline Hit bvh_traverse(__global const BvhNode* nodes, __global const Triangle* tris, float3 org,
                        float3 dir, float tmin, float tmax, bool any_hit) {
    Hit hit;
    hit.t = tmax;
    hit.prim = ~0u;
    hit.b1 = hit.b2 = 0.0f;
    RayShear shear = ray_shear_make(org, dir);
    float3 inv_dir = bvh_safe_inverse(dir);

    int stack[BVH_STACK_SIZE];
    int sp = 0;
    int node = 0;
    for (;;) {
        BvhNode n = nodes[node];
        float tl = bvh_box_entry(n.lmin.xyz, n.lmax.xyz, org, inv_dir, tmin, hit.t);
        float tr = bvh_box_entry(n.rmin.xyz, n.rmax.xyz, org, inv_dir, tmin, hit.t);
        int child_l = as_int(n.lmin.w), count_l = as_int(n.lmax.w);
        int child_r = as_int(n.rmin.w), count_r = as_int(n.rmax.w);

        // Leaves first: intersect them now, they are then done.
        if (count_l > 0 && tl != INFINITY) {
            for (int i = child_l; i < child_l + count_l; ++i) {
                Triangle tri = tris[i];
                if (triangle_intersect(&shear, tmin, &hit.t, tri.v0.xyz, tri.v1.xyz, tri.v2.xyz,
                                       &hit.b1, &hit.b2)) {
                    hit.prim = (uint)i;
                    if (any_hit) return hit;
                }
            }
            tl = INFINITY;
        }
        if (count_r > 0 && tr != INFINITY) {
            for (int i = child_r; i < child_r + count_r; ++i) {
                Triangle tri = tris[i];
                if (triangle_intersect(&shear, tmin, &hit.t, tri.v0.xyz, tri.v1.xyz, tri.v2.xyz,
                                       &hit.b1, &hit.b2)) {
                    hit.prim = (uint)i;
                    if (any_hit) return hit;
                }
            }
            tr = INFINITY;
        }
        // A closer hit found above may rule out the remaining box.
        if (tl > hit.t) tl = INFINITY;
        if (tr > hit.t) tr = INFINITY;

        if (tl != INFINITY && tr != INFINITY) {
            int near_child = tl <= tr ? child_l : child_r;
            int far_child = tl <= tr ? child_r : child_l;
            if (sp < BVH_STACK_SIZE) stack[sp++] = far_child;  // host caps depth below the size
            node = near_child;
        } else if (tl != INFINITY) {
            node = child_l;
        } else if (tr != INFINITY) {
            node = child_r;
        } else {
            if (sp == 0) break;
            node = stack[--sp];
        }
    }
    return hit;
}

#endif
