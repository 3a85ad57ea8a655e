// BVH traversal over BvhNode (four children, their boxes tested together in float4 lanes).
// Closest hit and any hit. Leaves are intersected as soon as their parent's box test passes;
// inner children are visited nearest first, the others go on a private stack with their entry
// distance, so a popped node farther than the closest hit so far is skipped unread.
#ifndef KETTLE_ACCEL_BVH_CL
#define KETTLE_ACCEL_BVH_CL

#include "shared/types.h"
#include "accel/triangle.cl"


typedef struct {
    float t;
    uint prim;  // ~0u: no hit
    float b1, b2;
} Hit;

// Slab tests against [tmin, tmax] for the four children; lanes with entry <= exit are hit. The
// exit distance is widened by 1 + 2 gamma(3) (pbrt's bound) so rounding never culls a box the ray
// grazes. (lo - org) * inv_dir, not lo * inv_dir - org * inv_dir: the latter saves a subtraction
// but rounds the two planes of a flat box differently and culled rays crossing it (measured in
// Bvh.ClosestAndAnyHitMatchBruteForce). min/max by comparison (one minps/maxps each) rather than
// fmin/fmax, whose NaN rule costs a compare and a blend per call on CPUs: no NaN arises here, as
// inv_dir is finite (bvh_safe_inverse) and so are the boxes and a finite ray's origin. (A NaN
// ray enters every box, as with fmin/fmax: one walk of the whole tree, no hit.)
static inline float4 bvh_min(float4 a, float4 b) { return select(b, a, a < b); }
static inline float4 bvh_max(float4 a, float4 b) { return select(b, a, a > b); }

static inline int4 bvh_node_entry(__global const BvhNode* n, float3 org, float3 inv_dir, float tmin,
                           float tmax, float4* entry) {
    float4 t0x = (n->lo_x - org.x) * inv_dir.x, t1x = (n->hi_x - org.x) * inv_dir.x;
    float4 t0y = (n->lo_y - org.y) * inv_dir.y, t1y = (n->hi_y - org.y) * inv_dir.y;
    float4 t0z = (n->lo_z - org.z) * inv_dir.z, t1z = (n->hi_z - org.z) * inv_dir.z;
    float4 enter = bvh_max(bvh_max(bvh_min(t0x, t1x), bvh_min(t0y, t1y)),
                           bvh_max(bvh_min(t0z, t1z), (float4)(tmin)));
    float4 exit = bvh_min(bvh_min(bvh_max(t0x, t1x), bvh_max(t0y, t1y)), bvh_max(t0z, t1z)) * 1.00000036f;
    exit = bvh_min(exit, (float4)(tmax));
    *entry = enter;
    return (enter <= exit) & (n->child >= 0);
}

// 1/d with components below 1e-30 in magnitude (zero, and subnormals, whose inverse is inf too)
// replaced by 1e-30 of the same sign, so inv_dir is finite: a ray lying exactly in a box face
// (o == lo, d == 0) then gets slab distances 0 and +huge instead of 0 * inf = NaN, which would
// cull the box (found by the vertex-aimed rays of Bvh.ClosestAndAnyHitMatchBruteForce).
static inline float3 bvh_safe_inverse(float3 d) {
    float3 tiny = copysign((float3)(1e-30f), d);
    float3 safe = select(d, tiny, isless(fabs(d), (float3)(1e-30f)));
    return (float3)(1.0f) / safe;
}

static inline bool bvh_leaf_intersect(__global const Triangle* tris, const RayShear* shear, int first,
                               int count, float tmin, Hit* hit) {
    bool found = false;
    for (int i = first; i < first + count; ++i) {
        Triangle tri = tris[i];
        if (triangle_intersect(shear, tmin, &hit->t, tri.v0.xyz, tri.v1.xyz, tri.v2.xyz, &hit->b1, &hit->b2)) {
            hit->prim = (uint)i;
            found = true;
        }
    }
    return found;
}

// One inner child of a node in the traversal's nearest-first order: it becomes `next` if nearer
// than the nearest so far (which is pushed), else it is pushed. The stack holds BVH_STACK_SIZE =
// (BVH_WIDTH - 1) * BVH_MAX_DEPTH entries and the host builds no deeper tree (shared/types.h):
// the bounds checks are a guard that cannot trigger.
static inline void bvh_order_child(float t, int child, int* next, float* next_t, int* stack_node,
                                   float* stack_t, int* sp) {
    if (t < *next_t) {
        if (*next >= 0 && *sp < BVH_STACK_SIZE) {
            stack_node[*sp] = *next;
            stack_t[*sp] = *next_t;
            ++*sp;
        }
        *next = child;
        *next_t = t;
    } else if (*sp < BVH_STACK_SIZE) {
        stack_node[*sp] = child;
        stack_t[*sp] = t;
        ++*sp;
    }
}

// any_hit: stop at the first hit in [tmin, tmax) (shadow rays).
static inline Hit bvh_traverse(__global const BvhNode* nodes, __global const Triangle* tris, float3 org,
                        float3 dir, float tmin, float tmax, bool any_hit) {
    Hit hit;
    hit.t = tmax;
    hit.prim = ~0u;
    hit.b1 = hit.b2 = 0.0f;
    RayShear shear = ray_shear_make(org, dir);
    float3 inv_dir = bvh_safe_inverse(dir);

    int stack_node[BVH_STACK_SIZE];
    float stack_t[BVH_STACK_SIZE];
    int sp = 0;
    int node = 0;
    for (;;) {
        __global const BvhNode* n = &nodes[node];
        float4 entry;
        int4 hitmask = bvh_node_entry(n, org, inv_dir, tmin, hit.t, &entry);
        int4 child = n->child, count = n->count;

        // Leaves first: intersect them now, they are then done.
        int4 leaves = hitmask & (count > 0);
        if (any(leaves)) {
            if (leaves.x && bvh_leaf_intersect(tris, &shear, child.x, count.x, tmin, &hit) && any_hit) return hit;
            if (leaves.y && bvh_leaf_intersect(tris, &shear, child.y, count.y, tmin, &hit) && any_hit) return hit;
            if (leaves.z && bvh_leaf_intersect(tris, &shear, child.z, count.z, tmin, &hit) && any_hit) return hit;
            if (leaves.w && bvh_leaf_intersect(tris, &shear, child.w, count.w, tmin, &hit) && any_hit) return hit;
        }
        // Inner children still nearer than the closest hit, nearest first: each lane in turn
        // either becomes the nearest so far (pushing the previous one) or is pushed, farther ones
        // popping later. Lane by lane as straight-line code: a loop over k picking each lane's
        // value from the vector mispredicted its branches and was a tenth of a render (perf).
        int4 inner = hitmask & (count == 0) & (entry <= (float4)(hit.t)) & (entry < (float4)(INFINITY));
        int next = -1;
        float next_t = INFINITY;
        if (any(inner)) {
            if (inner.x) bvh_order_child(entry.x, child.x, &next, &next_t, stack_node, stack_t, &sp);
            if (inner.y) bvh_order_child(entry.y, child.y, &next, &next_t, stack_node, stack_t, &sp);
            if (inner.z) bvh_order_child(entry.z, child.z, &next, &next_t, stack_node, stack_t, &sp);
            if (inner.w) bvh_order_child(entry.w, child.w, &next, &next_t, stack_node, stack_t, &sp);
        }
        if (next >= 0) {
            node = next;
            continue;
        }
        // Pop, skipping nodes that start beyond the closest hit found since they were pushed.
        while (sp > 0 && stack_t[sp - 1] > hit.t) --sp;
        if (sp == 0) break;
        --sp;
        node = stack_node[sp];
    }
    return hit;
}

#endif
