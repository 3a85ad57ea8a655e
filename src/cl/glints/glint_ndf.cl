// The glint P-NDF (Yan et al. 2016, glints.md): D(s) = sum_i a_i w_i N(s; m_i, C_i) over the
// Gaussian position-normal elements of a normal map seen through a Gaussian pixel footprint
// N(u; u_p, Sigma_p), in the float-robust per-element form (every term of det C_i and of the
// quadratic form is a sum of non-negative parts: no cancellation at tiny sigma_r). The query
// touches only the elements of a window around u_p whose normal bounds (the host's min/max
// pyramid over texel blocks) can reach s.
//
// Positions are texel-space (U, V) = (u * width, v * height), elements at half-integers, y up
// (shared/types.h). u_p is kept as an integer texel plus a fraction so offsets to elements stay
// exact far from the origin (tiling: u ~ 1e6 texels).
#ifndef KETTLE_GLINTS_GLINT_NDF_CL
#define KETTLE_GLINTS_GLINT_NDF_CL

#include "shared/types.h"
#include "common/math.cl"

typedef struct {
    __global const GlintMap* maps;
    __global const float2* normals;
    __global const float4* jacobians;  // (dnx/dU, dnx/dV, dny/dU, dny/dV)
    __global const float4* bounds;
} GlintBuffers;

// The four buffers as kernel parameters (tools and tests; the renderer's come from
// shared/scene_buffers.h), and the GlintBuffers made of them.
#define GLINT_BUFFER_PARAMS                                                                                    \
    __global const GlintMap *maps, __global const float2 *normals, __global const float4 *jacobians,          \
        __global const float4 *bounds
static inline GlintBuffers glint_buffers_make(GLINT_BUFFER_PARAMS) {
    GlintBuffers g;
    g.maps = maps;
    g.normals = normals;
    g.jacobians = jacobians;
    g.bounds = bounds;
    return g;
}

// Everything a query shares between its elements (glint_query_make).
typedef struct {
    uint map;             // index into GlintBuffers.maps
    uint valid;           // 0: NaN position or footprint: D = 0 everywhere
    uint prune;           // 0: evaluate every element of the window (tests)
    int2 base;            // u_p = base + frac
    float2 frac;
    float sigma_r;
    float4 sigma_p;       // footprint covariance (s00, s01, s11), texel^2
    float4 s_w;           // S^-1 = W^T W, W = (w00, w01; 0, w11): (w00, w01, w11)
    float4 s_inv;         // S^-1 = (sigma_h^2 I + Sigma_p)^-1: (00, 01, 11)
    float norm;           // 1 / ((2 pi)^2 sqrt(det S)): both Gaussians' constants
    float4 k;             // K = sigma_h^2 S^-1: (00, 01, 11)
    float4 l;             // Cholesky factor of Sigma_u = sigma_h^2 S^-1 Sigma_p: (L00, L10, L11, det L)
    int2 lo, hi;          // window of element indices (unwrapped), inclusive
    float mass;           // E = sum_i w_i (the P-NDF's integral over all of R^2)
    uint curved;          // 1: curv, s_shift and curv_tol apply (glint_query_set_curvature)
    float4 curv;          // K = (dsx/dU, dsx/dV, dsy/dU, dsy/dV) per texel: the macro normal's turn
                          // against the half vector's
    float2 s_shift;       // K (u_hit - u_p): a half vector from the hit's frame to the centre's
    float2 curv_tol;      // per axis: what K adds to a pyramid box over the window
} GlintQuery;

// Lower Cholesky factor of a symmetric PSD (a, b; b, c) with determinant `det` (given, so it is
// not recomputed with cancellation): (L00, L10, L11, det L). a = 0 (then b = 0): (0, 0, sqrt c).
static inline float4 glint_cholesky(float a, float b, float c, float det) {
    float l00 = sqrt(fmax(a, 0.0f));
    float dl = sqrt(fmax(det, 0.0f));
    if (!(l00 > 0.0f)) return (float4)(0.0f, 0.0f, sqrt(fmax(c, 0.0f)), 0.0f);
    return (float4)(l00, b / l00, dl / l00, dl);
}

// E = sum over the lattice of N(u_p - u_i; 0, S) by Poisson summation:
// 1 + 2 sum_k exp(-2 pi^2 k^T S k) cos(2 pi k . (u_p - 1/2)) over half the frequencies with
// |k| <= 2 (the next are below exp(-2 pi^2 9 sigma_h^2) = 1e-14). A term below 2^-25 in size
// cannot move a sum near 1 in float, so it is skipped unevaluated: the result is the full sum's
// bit for bit, and under the renderer's footprint floor (S >= 0.74 I) only the two |k| = 1 axis
// terms of the 12 are left (the other 10 exp and cospi pairs cost 10% of a glint render).
static inline float glint_lattice_mass(float4 s, float2 frac) {
    const float negligible = 18.1f;  // 2 exp(-18.1) < 2^-25
    float e = 1.0f;
    float2 x = frac - 0.5f;
    for (int kx = 0; kx <= 2; ++kx)
        for (int ky = -2; ky <= 2; ++ky) {
            if (kx == 0 && ky <= 0) continue;
            float a = 2.0f * PI_F * PI_F * (s.x * kx * kx + 2.0f * s.y * kx * ky + s.z * ky * ky);
            if (a > negligible) continue;
            e += 2.0f * exp(-a) * cospi(2.0f * ((float)kx * x.x + (float)ky * x.y));
        }
    return e;
}

// `center` = (U, V) split as base + frac by the caller; sigma_p = footprint covariance
// (s00, s01, s11) in texel^2, any symmetric PSD (zero and rank-1 included).
static inline GlintQuery glint_query_make(uint map, int2 base, float2 frac, float4 sigma_p, float sigma_r) {
    GlintQuery q;
    q.map = map;
    q.prune = 1u;
    q.base = base;
    q.frac = frac;
    q.sigma_r = sigma_r;
    q.valid = isfinite(frac.x) && isfinite(frac.y) && isfinite(sigma_p.x) && isfinite(sigma_p.y) &&
              isfinite(sigma_p.z) && sigma_r > 0.0f;
    if (!q.valid) { frac = (float2)(0.5f); sigma_p = (float4)(0.0f); }
    const float h2 = GLINT_SIGMA_H * GLINT_SIGMA_H;
    float p00 = fmax(sigma_p.x, 0.0f), p01 = sigma_p.y, p11 = fmax(sigma_p.z, 0.0f);
    // p00 p11 - p01^2 to about an ulp (Kahan's difference of products: each fma keeps the other
    // product's rounding error), not cancelled: for elongated footprints it is far smaller than
    // p00 p11 (1e-5 at 89.9 degrees), and its error feeds S, K and L.
    float w01 = p01 * p01;
    float det_p = fmax(fma(p00, p11, -w01) + fma(-p01, p01, w01), 0.0f);
    q.sigma_p = (float4)(p00, p01, p11, 0.0f);
    // S = sigma_h^2 I + Sigma_p: det S = h^4 + h^2 tr + det_p, all terms >= 0.
    float det_s = h2 * h2 + h2 * (p00 + p11) + det_p;
    float inv_det_s = 1.0f / det_s;
    q.s_inv = (float4)((h2 + p11) * inv_det_s, -p01 * inv_det_s, (h2 + p00) * inv_det_s, 0.0f);
    q.norm = 1.0f / (4.0f * PI_F * PI_F * sqrt(det_s));
    // d^T S^-1 d = |W d|^2, a sum of squares: the expanded a dx^2 + 2 b dx dy + c dy^2 cancels
    // for elongated S. w11^2 = det(S^-1) / (S^-1)_00 = 1 / (det S (S^-1)_00): no cancellation.
    float w00 = sqrt(q.s_inv.x);
    q.s_w = (float4)(w00, q.s_inv.y / w00, sqrt(1.0f / (det_s * q.s_inv.x)), 0.0f);
    q.k = q.s_inv * h2;
    // Sigma_u = h^2 S^-1 Sigma_p = h^2 (h^2 Sigma_p + det_p I) / det S, det Sigma_u = h^4 det_p / det S.
    float u00 = h2 * (h2 * p00 + det_p) * inv_det_s, u01 = h2 * h2 * p01 * inv_det_s;
    float u11 = h2 * (h2 * p11 + det_p) * inv_det_s;
    q.l = glint_cholesky(u00, u01, u11, h2 * h2 * det_p * inv_det_s);
    // Window: the ellipse of N(.; 0, S) at GLINT_WINDOW_SIGMAS projects to that many sqrt(S_aa).
    // Clamped so the conversions below stay in int range for any footprint (the renderer's are
    // capped at GLINT_FOOTPRINT_MAX_SIGMA anyway; tests query raw ones).
    float rx = fmin(GLINT_WINDOW_SIGMAS * sqrt(h2 + p00), 1048576.0f);
    float ry = fmin(GLINT_WINDOW_SIGMAS * sqrt(h2 + p11), 1048576.0f);
    q.lo = base + (int2)((int)ceil(frac.x - 0.5f - rx), (int)ceil(frac.y - 0.5f - ry));
    q.hi = base + (int2)((int)floor(frac.x - 0.5f + rx), (int)floor(frac.y - 0.5f + ry));
    q.mass = glint_lattice_mass((float4)(h2 + p00, p01, h2 + p11, 0.0f), frac);
    q.curved = 0u;
    q.curv = (float4)(0.0f);
    q.s_shift = q.curv_tol = (float2)(0.0f);
    return q;
}

// A footprint across which the macro normal turns against the half vector (the renderer's pixel
// footprints on a curved surface, or with the camera or a point light near: glint_curvature_uv in
// glints/footprint.cl): in the frame of the footprint's centre u_p, and with the half vector
// held at its value there, the map's normal at u is n(u) + K (u - u_p), K per texel in the map's
// s coordinates. Each element's normal then is n_i - K d_i (d_i = u_p - u_i) and its Jacobian
// J_i + K (exact for a linear map), and a half
// vector s of the hit's own frame is s + shift in the centre's, shift = K (u_hit - u_p) (first
// order). The pyramid's boxes hold n_i +- reach |J_i|, so its test widens per axis by what K can
// add inside the window: |K d| + reach |K|. A flat K (or a non-finite one) leaves q as it was.
static inline void glint_query_set_curvature(GlintQuery* q, float4 k, float2 shift) {
    if (!(isfinite(k.x) && isfinite(k.y) && isfinite(k.z) && isfinite(k.w) && isfinite(shift.x) &&
          isfinite(shift.y)))
        return;
    if (k.x == 0.0f && k.y == 0.0f && k.z == 0.0f && k.w == 0.0f) return;
    q->curved = 1u;
    q->curv = k;
    q->s_shift = shift;
    // The largest |d| over the window's elements (at lo + 1/2 .. hi + 1/2), per axis.
    float dx = fmax((float)(q->base.x - q->lo.x) + q->frac.x - 0.5f, (float)(q->hi.x - q->base.x) + 0.5f - q->frac.x);
    float dy = fmax((float)(q->base.y - q->lo.y) + q->frac.y - 0.5f, (float)(q->hi.y - q->base.y) + 0.5f - q->frac.y);
    const float reach = GLINT_PRUNE_SIGMAS * GLINT_SIGMA_H;
    q->curv_tol = (float2)(fabs(k.x) * (dx + reach) + fabs(k.y) * (dy + reach),
                           fabs(k.z) * (dx + reach) + fabs(k.w) * (dy + reach));
}

// A query from the records host tools pass (src/host/glints/glint_device.h, NdfQuery):
// base = (base.x, base.y, map, prune), r0 = (frac.x, frac.y, sigma_r, shift.x),
// r1 = (s00, s01, s11, shift.y), r2 = curvature K (glint_query_set_curvature).
static inline GlintQuery glint_query_from_record(int4 base, float4 r0, float4 r1, float4 r2) {
    GlintQuery q = glint_query_make((uint)base.z, base.xy, r0.xy, (float4)(r1.xyz, 0.0f), r0.z);
    q.prune = (uint)base.w;
    glint_query_set_curvature(&q, r2, (float2)(r0.w, r1.w));
    return q;
}

// The s-dependent half of glint_row_terms_pair: the lanes' terms at s, summed.
static inline float glint_lane_sum(const GlintQuery* q, float2 s, float4 mx, float4 my, float4 p00, float4 p01,
                                   float4 p10, float4 p11, float4 det_c, float4 norm_c, float4 qs, int4 lane) {
    float sr2 = q->sigma_r * q->sigma_r;
    float4 vx = s.x - mx, vy = s.y - my;  // s - m
    // v^T C^-1 v = r^T C r / det C with r = v turned by 90 degrees; r^T C r = sr2 |r|^2 + |P^T r|^2.
    float4 rx = -vy, ry = vx;
    float4 ptx = p00 * rx + p10 * ry, pty = p01 * rx + p11 * ry;
    float4 qn = (sr2 * (vx * vx + vy * vy) + ptx * ptx + pty * pty) / det_c;
    float4 t = select((float4)(0.0f), exp(-0.5f * (qs + qn)) * norm_c, lane);
    return (t.x + t.y) + (t.z + t.w);
}

// a_i w_i N(s; m_i, C_i) of the four elements of one leaf row, x = x0 .. x0 + 3 at height y,
// without the shared constant q.norm, for two half vectors at once: s_a where pass.x, s_b where
// pass.y (0: that one's sum is 0). The element's mean, covariance and spatial weight do not
// depend on s, so the second costs about half the first. Lanes outside [ex0, ex1], and with
// `prune` those whose normal bounds miss s, count zero. Explicit float4 arithmetic is what PoCL
// turns into SIMD (a scalar loop over elements runs 2-3x slower there; architecture.md); a GPU
// runs it as scalars.
static inline float2 glint_row_terms_pair(const GlintQuery* q, __global const float2* normals,
                                          __global const float4* jacobians, int w, int y, int x0, int ex0, int ex1,
                                          int2 shift, float2 s_a, float2 s_b, int2 pass, float tol) {
    int4 xs = (int4)(x0) + (int4)(0, 1, 2, 3);
    int4 lane = xs >= (int4)(ex0) && xs <= (int4)(ex1);
    int4 xc = clamp(xs, (int4)(ex0), (int4)(ex1));  // masked lanes read a valid element
    uint row = (uint)y * (uint)w;
    float2 n0 = normals[row + (uint)xc.x], n1 = normals[row + (uint)xc.y];
    float2 n2 = normals[row + (uint)xc.z], n3 = normals[row + (uint)xc.w];
    float4 j0 = jacobians[row + (uint)xc.x], j1 = jacobians[row + (uint)xc.y];
    float4 j2 = jacobians[row + (uint)xc.z], j3 = jacobians[row + (uint)xc.w];
    float4 nx = (float4)(n0.x, n1.x, n2.x, n3.x), ny = (float4)(n0.y, n1.y, n2.y, n3.y);
    float4 ja = (float4)(j0.x, j1.x, j2.x, j3.x), jb = (float4)(j0.y, j1.y, j2.y, j3.y);  // dnx/dU, dnx/dV
    float4 jc = (float4)(j0.z, j1.z, j2.z, j3.z), jd = (float4)(j0.w, j1.w, j2.w, j3.w);  // dny/dU, dny/dV
    // d = u_p - u_i, exact: integer texel offsets plus the fraction.
    float4 dx = convert_float4((int4)(shift.x) - xs) + (q->frac.x - 0.5f);
    float dy = (float)(shift.y - y) + (q->frac.y - 0.5f);
    if (q->curved) {  // in the centre's frame (glint_query_set_curvature)
        nx -= q->curv.x * dx + q->curv.y * dy;
        ny -= q->curv.z * dx + q->curv.w * dy;
        ja += q->curv.x;
        jb += q->curv.y;
        jc += q->curv.z;
        jd += q->curv.w;
    }
    int4 lane_a = pass.x ? lane : (int4)(0), lane_b = pass.y ? lane : (int4)(0);
    if (q->prune) {
        // Element box test: the normals each element reaches within GLINT_PRUNE_SIGMAS spatial
        // deviations, widened by tol (the host's pyramid holds the same boxes).
        const float reach = GLINT_PRUNE_SIGMAS * GLINT_SIGMA_H;
        float4 ex = reach * (fabs(ja) + fabs(jb)) + tol, ey = reach * (fabs(jc) + fabs(jd)) + tol;
        lane_a = lane_a && fabs(s_a.x - nx) <= ex && fabs(s_a.y - ny) <= ey;
        lane_b = lane_b && fabs(s_b.x - nx) <= ex && fabs(s_b.y - ny) <= ey;
    }
    bool any_a = any(lane_a), any_b = any(lane_b);
    if (!any_a && !any_b) return (float2)(0.0f);
    float4 wx = q->s_w.x * dx + q->s_w.y * dy, wy = q->s_w.z * dy;
    float4 qs = wx * wx + wy * wy;
    float4 kdx = q->k.x * dx + q->k.y * dy, kdy = q->k.y * dx + q->k.z * dy;
    float4 mx = nx + ja * kdx + jb * kdy, my = ny + jc * kdx + jd * kdy;  // the element's mean normal m
    // P = J L (L lower triangular); C = sigma_r^2 I + P P^T.
    float4 p00 = ja * q->l.x + jb * q->l.y, p01 = jb * q->l.z;
    float4 p10 = jc * q->l.x + jd * q->l.y, p11 = jd * q->l.z;
    float sr2 = q->sigma_r * q->sigma_r;
    float4 tr = p00 * p00 + p01 * p01 + p10 * p10 + p11 * p11;
    float4 dj = (ja * jd - jb * jc) * q->l.w;
    float4 det_c = sr2 * sr2 + sr2 * tr + dj * dj;  // every term >= 0: no cancellation
    float4 norm_c = rsqrt(det_c);
    float2 sums = (float2)(0.0f);
    if (any_a) sums.x = glint_lane_sum(q, s_a, mx, my, p00, p01, p10, p11, det_c, norm_c, qs, lane_a);
    if (any_b) sums.y = glint_lane_sum(q, s_b, mx, my, p00, p01, p10, p11, det_c, norm_c, qs, lane_b);
    return sums;
}

// The same for one half vector s (bench_glints.cl counts with it).
static inline float glint_row_terms(const GlintQuery* q, __global const float2* normals,
                                    __global const float4* jacobians, int w, int y, int x0, int ex0, int ex1,
                                    int2 shift, float2 s, float tol) {
    return glint_row_terms_pair(q, normals, jacobians, w, y, x0, ex0, ex1, shift, s, s, (int2)(1, 0), tol).x;
}

// A pyramid node's normal box (min x, min y, max x, max y), widened by tol per axis, holds s.
static inline bool glint_box_reaches(float4 b, float2 s, float2 tol) {
    return !(s.x < b.x - tol.x || s.x > b.z + tol.x || s.y < b.y - tol.y || s.y > b.w + tol.y);
}

// sum += x, compensated (Kahan): a window holds up to ~1e6 similar terms.
static inline void glint_kahan_add(float* sum, float* comp, float x) {
    float t = x - *comp;
    float next = *sum + t;
    *comp = (next - *sum) - t;
    *sum = next;
}

static inline int glint_floor_div(int a, int b) {
    int d = a / b;
    return (a % b != 0 && ((a < 0) != (b < 0))) ? d - 1 : d;
}

#define GLINT_STACK_SIZE (3 * GLINT_MAX_LEVELS + 4)

// (D(s_a), D(s_b)) over the query's window in one walk (D(s_b) = 0 unless use_b): each period of
// the (tiling) map the window overlaps is one rectangle of the map, walked through the pyramid
// top-down. A node is entered when either half vector may reach its elements; each sum takes
// exactly the nodes and terms a walk for its half vector alone takes, in the same order, so
// D(s_a) is glint_ndf_eval(s_a)'s bit for bit, and so is D(s_b).
static inline float2 glint_ndf_eval_pair(const GlintBuffers* g, const GlintQuery* q, float2 s_a, float2 s_b,
                                         bool use_b) {
    // The disk is the hit's: a half vector there may leave it in the centre's frame.
    bool use_a = dot(s_a, s_a) < 1.0f;
    use_b = use_b && dot(s_b, s_b) < 1.0f;
    if (q->curved) {
        s_a += q->s_shift;
        s_b += q->s_shift;
    }
    if (!q->valid || !(use_a || use_b)) return (float2)(0.0f);
    __global const GlintMap* map = &g->maps[q->map];
    const int w = (int)map->width, h = (int)map->height;
    const uint top = map->level_count - 1u;
    const float tol = GLINT_PRUNE_SIGMAS * q->sigma_r;
    const float2 node_tol = (float2)(tol) + q->curv_tol;
    __global const float2* normals = g->normals + map->element_offset;
    __global const float4* jacobians = g->jacobians + map->element_offset;
    float sum_a = 0.0f, comp_a = 0.0f, sum_b = 0.0f, comp_b = 0.0f;
    int ty0 = glint_floor_div(q->lo.y, h), ty1 = glint_floor_div(q->hi.y, h);
    int tx0 = glint_floor_div(q->lo.x, w), tx1 = glint_floor_div(q->hi.x, w);
    for (int ty = ty0; ty <= ty1; ++ty)
        for (int tx = tx0; tx <= tx1; ++tx) {
            // This period's part of the window, in map coordinates; element (x, y) of it is
            // element (x + tx w, y + ty h) of the unwrapped plane.
            int x0 = max(q->lo.x - tx * w, 0), x1 = min(q->hi.x - tx * w, w - 1);
            int y0 = max(q->lo.y - ty * h, 0), y1 = min(q->hi.y - ty * h, h - 1);
            int2 shift = q->base - (int2)(tx * w, ty * h);  // d = (shift - (x, y)) + frac - 1/2
            // Start at the finest level whose nodes are as large as the rectangle: at most 2 x 2 of
            // them cover it (descending from the root would test ~4 nodes per level on the way).
            uint start = 0u;
            while (start < top && (GLINT_LEAF_SIZE << start) < max(x1 - x0 + 1, y1 - y0 + 1)) ++start;
            int size0 = GLINT_LEAF_SIZE << start;
            uint stack[GLINT_STACK_SIZE];
            int sp = 0;
            for (int by = y0 / size0; by <= y1 / size0; ++by)
                for (int bx = x0 / size0; bx <= x1 / size0; ++bx)
                    stack[sp++] = (start << 28) | ((uint)bx << 14) | (uint)by;
            while (sp > 0) {
                uint e = stack[--sp];
                uint l = e >> 28;
                int bx = (int)((e >> 14) & 0x3fffu), by = (int)(e & 0x3fffu);
                int size = GLINT_LEAF_SIZE << l;
                int nx0 = bx * size, ny0 = by * size;
                if (nx0 > x1 || ny0 > y1 || nx0 + size - 1 < x0 || ny0 + size - 1 < y0) continue;
                int2 pass = (int2)(use_a, use_b);
                if (q->prune) {
                    float4 b = g->bounds[map->level_offset[l] + (uint)by * map->level_width[l] + (uint)bx];
                    pass.x = use_a && glint_box_reaches(b, s_a, node_tol);
                    pass.y = use_b && glint_box_reaches(b, s_b, node_tol);
                    if (!pass.x && !pass.y) continue;
                }
                if (l > 0u) {
                    uint lw = map->level_width[l - 1u], lh = map->level_height[l - 1u];
                    for (int cy = 2 * by; cy <= 2 * by + 1; ++cy)
                        for (int cx = 2 * bx; cx <= 2 * bx + 1; ++cx)
                            if ((uint)cx < lw && (uint)cy < lh)
                                stack[sp++] = ((l - 1u) << 28) | ((uint)cx << 14) | (uint)cy;
                    continue;
                }
                int ex0 = max(nx0, x0), ex1 = min(nx0 + size - 1, x1);
                int ey0 = max(ny0, y0), ey1 = min(ny0 + size - 1, y1);
                // At most GLINT_LEAF_SIZE rows: plain sums, then compensated into the totals.
                float2 leaf = (float2)(0.0f);
                for (int y = ey0; y <= ey1; ++y)
                    leaf += glint_row_terms_pair(q, normals, jacobians, w, y, nx0, ex0, ex1, shift, s_a, s_b, pass,
                                                 tol);
                if (pass.x) glint_kahan_add(&sum_a, &comp_a, leaf.x);
                if (pass.y) glint_kahan_add(&sum_b, &comp_b, leaf.y);
            }
        }
    return (float2)(sum_a, sum_b) * q->norm;
}

// D(s) over the query's window.
static inline float glint_ndf_eval(const GlintBuffers* g, const GlintQuery* q, float2 s) {
    return glint_ndf_eval_pair(g, q, s, s, false).x;
}

#endif
