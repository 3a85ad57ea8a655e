// The Gaussian pixel footprint a glint query integrates over, in texel space, from a hit's
// texture-space differentials (geometry/surface.cl: exact at a camera ray's hit, the ray cone
// past it). Rules:
// - GLINT_FOOTPRINT_FULL: Sigma_p = scale (d_x d_x^T + d_y d_y^T), d = du/dx, du/dy in texels per
//   pixel; scale = 1 / (12 spp): a box sub-pixel of 1/spp of the pixel's area has variance 1/12
//   of its side squared (the paper's sub-pixel footprints; the pixel filter's jitter moves them).
// - GLINT_FOOTPRINT_AXES: the seed project's rule: major axis along the longer differential,
//   minor the shorter one's part perpendicular to it, each reaching two standard deviations
//   (sigma = |d| / 2, so 3x the variance of the full rule at the same scale).
// - GLINT_FOOTPRINT_PIXEL: FULL, but at a camera ray's hit the point and distant lights see a
//   footprint of the whole pixel filter: Sigma_p = var_x d_x d_x^T + var_y d_y d_y^T with var the
//   filter's variance per axis, centred where the pixel centre's ray meets the surface (to first
//   order: uv - (du/dx) ox - (du/dy) oy, o the sample's film offset). Every sample of a pixel
//   then sees the same glints from those lights: integrated over the pixel in closed form rather
//   than by the jittered samples (Yan et al.'s one footprint per pixel). Environment and area
//   lights keep FULL's footprint, the same in their light samples as in the glint's own
//   sampling that MIS pairs them with: their noise is the lighting's, which a wider footprint
//   does not remove, at 2x a query's cost (bench/glints-peer). The point and distant lights'
//   share converges to the glints under a Gaussian of the filter's variance, the other lights'
//   to the filter convolved with the per-sample footprint (close for pbrt's Gaussian filter, a
//   slight blur against a box). Other hits (past the first scattering, or after an
//   interface or a medium collision: no pixel of their own) keep FULL's rule for every light.
//   The centre is extrapolated in the hit's tangent plane (up to the filter's radius, 1.5
//   pixels for pbrt's Gaussian): off where the pixel centre's ray would meet another triangle,
//   uv chart or a strongly curved part. With depth of field the pixel's rays meet the surface in
//   a region the differentials do not describe; the lens jitter still covers it.
// - A hit without differentials (zero, NaN) gets the smallest footprint.
// - The largest standard deviation is capped at GLINT_FOOTPRINT_MAX_SIGMA (shape kept) so a
//   query's cost stays bounded: Sigma -> f Sigma. FULL and AXES lose nothing, as the jittered
//   sample positions still cover the pixel. PIXEL keeps the part sqrt(1 - f) of each sample's
//   offset from the pixel centre, so the centres spread with covariance (1 - f) Sigma and centre
//   plus footprint still have the pixel's Sigma (f -> 0: FULL's jittered rule). Then
//   GLINT_FOOTPRINT_MIN_SIGMA^2 I is added (the lattice ripple).
#ifndef KETTLE_GLINTS_FOOTPRINT_CL
#define KETTLE_GLINTS_FOOTPRINT_CL

#include "shared/types.h"
#include "common/math.cl"
#include "glints/glint_ndf.cl"

// The factor f <= 1 that brings the covariance (s00, s01, s11)'s largest standard deviation down
// to GLINT_FOOTPRINT_MAX_SIGMA (1 when it is within, or not finite).
static inline float glint_footprint_cap(float s00, float s01, float s11) {
    // Largest eigenvalue, without cancellation in the discriminant.
    float half_tr = 0.5f * (s00 + s11), half_diff = 0.5f * (s00 - s11);
    float eig_max = half_tr + sqrt(half_diff * half_diff + s01 * s01);
    const float cap = GLINT_FOOTPRINT_MAX_SIGMA * GLINT_FOOTPRINT_MAX_SIGMA;
    return eig_max > cap ? cap / eig_max : 1.0f;
}

// (s00, s01, s11, 0) in texel^2. dx, dy: texels per pixel.
static inline float4 glint_footprint(float2 dx, float2 dy, float scale, uint mode) {
    if (!(isfinite(dx.x) && isfinite(dx.y) && isfinite(dy.x) && isfinite(dy.y))) dx = dy = (float2)(0.0f);
    float s00, s01, s11;
    if (mode == GLINT_FOOTPRINT_AXES) {
        float2 major = dot(dx, dx) >= dot(dy, dy) ? dx : dy, minor = dot(dx, dx) >= dot(dy, dy) ? dy : dx;
        float len2 = dot(major, major);
        float2 perp = len2 > 0.0f ? minor - major * (dot(minor, major) / len2) : (float2)(0.0f);
        // (|d| / 2)^2 along each axis = d d^T / 4.
        float k = 0.25f * 12.0f * scale;
        s00 = k * (major.x * major.x + perp.x * perp.x);
        s01 = k * (major.x * major.y + perp.x * perp.y);
        s11 = k * (major.y * major.y + perp.y * perp.y);
    } else {
        s00 = scale * (dx.x * dx.x + dy.x * dy.x);
        s01 = scale * (dx.x * dx.y + dy.x * dy.y);
        s11 = scale * (dx.y * dx.y + dy.y * dy.y);
    }
    float f = glint_footprint_cap(s00, s01, s11);
    s00 *= f; s01 *= f; s11 *= f;
    const float floor2 = GLINT_FOOTPRINT_MIN_SIGMA * GLINT_FOOTPRINT_MIN_SIGMA;
    return (float4)(s00 + floor2, s01, s11 + floor2, 0.0f);
}

// The query of a hit at `uv` with texture-space differentials duv/dx, duv/dy (per pixel).
static inline GlintQuery glint_query_for_hit(__global const GlintMap* maps, uint map, float2 uv, float2 duvdx,
                                             float2 duvdy, float scale, uint mode, float sigma_r) {
    float2 size = (float2)((float)maps[map].width, (float)maps[map].height);
    float2 p = uv * size;
    // Beyond 2^30 texels the integer part does not fit (and float has no fraction left).
    bool ok = isfinite(p.x) && isfinite(p.y) && fabs(p.x) < 1073741824.0f && fabs(p.y) < 1073741824.0f;
    float2 fl = ok ? floor(p) : (float2)(0.0f);
    float2 frac = ok ? p - fl : (float2)(NAN);
    float4 sigma_p = glint_footprint(duvdx * size, duvdy * size, scale, mode);
    return glint_query_make(map, (int2)((int)fl.x, (int)fl.y), frac, sigma_p, sigma_r);
}

// The query of a path's hit under the render's rule (PIXEL: FULL's).
static inline GlintQuery glint_query_for_path_hit(__global const RenderParams* prm, __global const GlintMap* maps,
                                                  uint map, float2 uv, float2 duvdx, float2 duvdy, float sigma_r) {
    return glint_query_for_hit(maps, map, uv, duvdx, duvdy, prm->glint_footprint_scale, prm->glint_footprint_mode,
                               sigma_r);
}

// How the half vector h = (wo + wi) / |wo + wi| turns as the hit moves by dp, with wo toward a
// point (the camera's pinhole) at distance 1 / inv_dist_o and wi toward one (a point light) at
// 1 / inv_dist_i (0: a distant light, fixed wi). A unit direction w toward a fixed point at
// distance r turns by (w (w . dp) - dp) / r.
static inline float3 glint_half_vector_turn(float3 wo, float3 wi, float inv_dist_o, float inv_dist_i, float3 dp) {
    float3 sum = wo + wi;
    float len = length(sum);
    float3 h = sum / len;
    float3 ds = (wo * dot(wo, dp) - dp) * inv_dist_o + (wi * dot(wi, dp) - dp) * inv_dist_i;
    return (ds - h * dot(h, ds)) / len;
}

// What a pixel's footprint must carry beyond the map (glint_query_set_curvature), per unit of uv
// in the map's half-vector coordinates, (dsx/du, dsx/dv, dsy/du, dsy/dv): the turn of the
// hit's macro normal (dn/du, dn/dv: geometry/surface.cl) less the turn of the half vector
// (dh/du, dh/dv: glint_half_vector_turn), both across the footprint. A micro-normal at u
// reflects the light into the camera where n(u) = h(u); with the macro normal's turn K_n and the
// half vector's K_h that is n_map(u) + (K_n - K_h)(u - u_p) = h(u_p) in the frame of the
// footprint's centre u_p, to first order (the seed's P-NDF takes both as constant over the
// footprint). `f` is the hit's frame faced toward wo (its normal negated when !entering, and dn
// with it); the map's coordinates are that frame's through glint_map_s, so both sides see the
// same field.
static inline float4 glint_curvature_uv(Frame f, float3 dndu, float3 dndv, float3 dhdu, float3 dhdv, float m_z,
                                        bool entering) {
    if (!entering) { dndu = -dndu; dndv = -dndv; }
    float3 du = m_z * dndu - dhdu, dv = m_z * dndv - dhdv;
    float4 k = (float4)(dot(f.t, du), dot(f.t, dv), dot(f.b, du), dot(f.b, dv));
    return entering ? k : (float4)(-k.x, -k.y, k.z, k.w);
}

// PIXEL's query of a camera ray's hit, for its point and distant lights: `film_offset` is that
// ray's offset from its pixel's centre, `curv_uv` how the macro normal turns against the half
// vector across the footprint (glint_curvature_uv). A per-sample footprint's jitter covers that
// turn; one query per pixel must carry it itself (glint_query_set_curvature). Without it each
// sample would see the whole pixel's P-NDF shifted by its own normal's and half vector's turn:
// noise, and the glints blurred by the turn across the pixel a second time.
static inline GlintQuery glint_pixel_query(__global const RenderParams* prm, __global const GlintMap* maps, uint map,
                                           float2 uv, float2 duvdx, float2 duvdy, float2 film_offset, float sigma_r,
                                           float4 curv_uv) {
    float2 dx = duvdx * sqrt(prm->glint_pixel_var_x), dy = duvdy * sqrt(prm->glint_pixel_var_y);
    float2 size = (float2)((float)maps[map].width, (float)maps[map].height);
    float2 tx = dx * size, ty = dy * size;
    float f = glint_footprint_cap(tx.x * tx.x + ty.x * ty.x, tx.x * tx.y + ty.x * ty.y, tx.y * tx.y + ty.y * ty.y);
    float2 to_centre = (1.0f - sqrt(1.0f - f)) * (duvdx * film_offset.x + duvdy * film_offset.y);
    if (!(isfinite(to_centre.x) && isfinite(to_centre.y))) to_centre = (float2)(0.0f);  // as FULL
    GlintQuery q = glint_query_for_hit(maps, map, uv - to_centre, dx, dy, 1.0f, GLINT_FOOTPRINT_FULL, sigma_r);
    // Per texel; the hit is to_centre (uv) from the query's centre.
    float4 k = (float4)(curv_uv.x / size.x, curv_uv.y / size.y, curv_uv.z / size.x, curv_uv.w / size.y);
    // The footprint's floor (glint_footprint) blurs the map round each sample's point rather
    // than spreading the samples: the turn follows the pixel's share of an offset u - u_p, whose
    // best linear predictor is A (u - u_p), A = Sigma_pix (Sigma_pix + floor)^-1 = I - floor
    // Sigma^-1. K A in place of K (applied over the floor too it blurred the glints by K floor,
    // the scale of sigma_r on a sphere of a few hundred texels' radius).
    const float f2 = GLINT_FOOTPRINT_MIN_SIGMA * GLINT_FOOTPRINT_MIN_SIGMA;
    float4 sp = q.sigma_p;
    float det = sp.x * sp.z - sp.y * sp.y;  // >= f2^2 > 0: the floor is in it
    if (det > 0.0f) {
        float a00 = 1.0f - f2 * sp.z / det, a01 = f2 * sp.y / det, a11 = 1.0f - f2 * sp.x / det;
        k = (float4)(k.x * a00 + k.y * a01, k.x * a01 + k.y * a11, k.z * a00 + k.w * a01, k.z * a01 + k.w * a11);
    }
    float2 shift = (float2)(curv_uv.x * to_centre.x + curv_uv.y * to_centre.y,
                            curv_uv.z * to_centre.x + curv_uv.w * to_centre.y);
    glint_query_set_curvature(&q, k, shift);
    return q;
}

#endif
