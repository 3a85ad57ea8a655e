// How a path in a medium reaches the lights. Three techniques estimate the light scattered along
// a ray segment toward the camera, combined by the power heuristic in (t, direction) space:
//   A  equi-angular: a light and a point y on it first, then t in proportion to 1 / |x(t) - y|^2
//      (point and triangle lights; Kulla & Fajardo 2012), at the segment itself;
//   B  distance + light: t by delta tracking, then next-event estimation at the collision;
//   C  distance + phase: t by delta tracking, then a direction from the collision hits a light:
//      the phase function's, or in MIS aimed at the point lights (media_aims, media/aim.cl).
// Their pdfs at a sample (t, w toward light point y) are
//   A: p_eq(t | y) p_light(w),  B: p_dist(t) p_light(w),  C: p_dist(t) p_dir(w),
// with p_light in solid angle at x(t) (selection included) and p_dist medium_distance_pdf. Which
// techniques share a (t, w) depends on whether A takes part for the segment and light point
// (media_eq_takes_part), and on its part of the segment: A and C (B stands aside) on A's part,
// B and C elsewhere; by the power heuristic. Each technique weighs its own samples by the same
// rule, so the weights sum to one at every (t, w) and the sum is unbiased, though A and B/C
// sample t independently. The path continues from B/C's collision (Cycles does the same);
// params->media_sampling picks the set:
//   DELTA: B, C (pbrt-v4, Mitsuba 3);  EQUIANGULAR: A, C for point and triangle lights, B, C for
//   the others (infinite and distant lights cannot be equi-angular sampled);  MIS: A, B, C;
//   MARCH: as EQUIANGULAR, with ray-marched transmittances (biased; for charts of that bias).
// Transmittances come from params->transmittance: by default (TRANSMITTANCE_MIXED, MIS and
// EQUIANGULAR) the unbiased ray march of media/medium.cl on A's camera segment and shadow ray in
// single scattering; in MIS under multiple scattering in a grey grid, the path's own collision
// on A's segment (media_eq_camera_transmittance); ratio tracking everywhere else, and everywhere
// for DELTA.
// params->mis_mode removes C (light only) or the light-sampling techniques for non-delta lights
// (BSDF only), as on surfaces. In MIS, A takes part on the camera's own segments in single
// scattering short of majorant depth MEDIA_EQ_DEPTH, and on other segments that subtend at least
// MEDIA_EQ_MIN_ANGLE at the light point, up to that depth (media_eq_takes_part has the
// measurements).
// Why A goes alone where it takes part: its samples are stratified by the sampler, so where A is
// good it is better than its pdf says, and B (delta tracking, ratio-tracked shadow rays) mixed in
// by the power heuristic only added noise and a shadow ray: on the plume with a light inside, mis
// had 1.25x equi-angular's relMSE x time with B sharing everywhere (MEDIA_EQ_WEIGHT 4), 1.07x
// with B aside (bench/media). Where A is poor (beyond a thick stretch; a far light) B alone did
// better than the two mixed.
#ifndef KETTLE_INTEGRATOR_MEDIA_CL
#define KETTLE_INTEGRATOR_MEDIA_CL

#include "integrator/scene_view.cl"
#include "media/aim.cl"
#include "media/equiangular.cl"
#include "media/medium.cl"
#include "media/phase.cl"

typedef struct {
    bool eq, dist, phase;  // A, B, C
} MediaTechniques;

static inline MediaTechniques media_techniques(__global const RenderParams* p, uint light_type) {
    bool delta = light_type == LIGHT_POINT || light_type == LIGHT_DISTANT;
    bool positional = light_type == LIGHT_POINT || light_type == LIGHT_TRIANGLE;
    bool sample_lights = delta || p->mis_mode != MIS_BSDF_ONLY;
    MediaTechniques t;
    t.eq = sample_lights && positional && p->media_sampling != MEDIA_SAMPLING_DELTA;
    bool eq_only = p->media_sampling == MEDIA_SAMPLING_EQUIANGULAR || p->media_sampling == MEDIA_SAMPLING_MARCH;
    t.dist = sample_lights && (!positional || !eq_only);
    t.phase = !delta && p->mis_mode != MIS_LIGHT_ONLY;
    return t;
}

// The path's ray through one medium: o + t d, with [a, b] the part where the medium can be
// nonzero (medium_clip). Kept for the next vertex, whose emission weights need p_eq.
typedef struct {
    float3 o, d;
    float a, b;
    uint medium;
    float b_eq;  // the end of A's part: where the majorant depth from a reaches MEDIA_EQ_DEPTH (b
                 // if it does not), or -1 until a decision needs it (media_segment_eq_end)
    uint depth;  // scattering events before this segment (0: the camera's ray)
} MediumSegment;

#define MEDIA_EQ_MIN_ANGLE 0.5f  // radians
#define MEDIA_EQ_DEPTH 4.0f      // majorant optical depth: the longest stretch A takes of a segment
// A's pdf counts this many times in its weights against C, as if A took that many samples (the
// power heuristic with sample counts; the weights still sum to one): A's variance is below what
// its pdf alone suggests (above). Measured when B still shared A's samples: on the plume with a
// light inside, mis had 3.6x equi-angular's error at 64 spp with weight 1, 0.99x with 4.
#define MEDIA_EQ_WEIGHT 4.0f

// seg->b_eq, walked through the majorant cells the first time a decision needs it (an
// environment-lit medium or a far light never does); the walk stops at MEDIA_EQ_DEPTH, so a
// thick medium costs a few cells, not the whole segment.
static inline float media_segment_eq_end(const SceneView* sc, MediumSegment* seg) {
    if (seg->b_eq < 0.0f) {
        Medium m = sc->media[seg->medium];
        seg->b_eq = medium_majorant_depth_end(sc->medium_density, &m, seg->o, seg->d, seg->a, seg->b, MEDIA_EQ_DEPTH);
    }
    return seg->b_eq;
}

// Whether A takes part for light point y on `seg` (true: B stands aside on [a, e->b], where A
// and C share; false: B and C share the whole segment), with A's setup over its part in *e. Every
// technique decides it from the same segment and light point, so the weights sum to one.
// Outside MIS, A is the only technique for point and triangle lights and takes the whole segment.
// In MIS, A takes part:
//  - on the camera's own segments in single scattering (maxdepth 1), where that segment is the
//    whole estimate, unless it is optically thick (majorant depth MEDIA_EQ_DEPTH or more): with
//    its stratified t and marched transmittances A is nearly noise-free there even for a far
//    light, whose pdf is close to uniform (plume with a far light: 7-10x B's efficiency), but its
//    pdf ignores the transmittance, which falls steeply across a thick segment, while B's
//    collisions follow it (plume at 4x density, light inside: A taking those segments had
//    1.0-1.5x delta tracking's relMSE x time aside, 2.4-2.8x sharing by the power heuristic and
//    2.1x alone on their first MEDIA_EQ_DEPTH, bench/media/failure_map.py);
//  - on every other segment that subtends at least MEDIA_EQ_MIN_ANGLE at the light (where 1 / r^2
//    varies along it), up to majorant depth MEDIA_EQ_DEPTH, where its part ends (and which part
//    must still subtend the angle); collisions beyond it are B's.
// Measured on the second rule (bench/media/compare_variants.py, relMSE x time against delta
// tracking at 64 spp, maxdepth 8):
//  - A standing aside on thick segments altogether, in place of the cut, left B the collisions
//    near a light inside dense steam, whose 1 / r^2 has infinite variance: on the plume with a
//    light inside, the cut halved mis's relMSE at equal time (2.65 to 1.25). A on the camera's
//    segments alone (no secondary ones) had delta tracking's relMSE there and in the fog box,
//    8x mis's in the fog box: the gain is in the higher orders near the light;
//  - on thin segments with small angles, A by a variance x cost rule (the 1 / r^2 peak against
//    the majorant's variation) cost a majorant walk per segment and marches that the higher
//    orders of multiple scattering do not repay: with a far light, 1.31-1.40x delta tracking;
//    1.06-1.08x without it (the walk is now only taken where A may take part), with the same
//    relMSE as delta tracking; on the fog box, 1.08-1.10x the rule without it;
//  - a further rule by the peak alone (A where peak >= 2, catching segments that leave a light
//    straight away) changed nothing measurable, nor did angles of 1 or 1.5 rad for the
//    segments after the camera's (within 5%, the runs' noise).
static inline bool media_eq_takes_part(const SceneView* sc, MediumSegment* seg, float3 y, EquiAngular* e) {
    if (!equiangular_setup(seg->o, seg->d, seg->a, seg->b, y, e)) return false;
    if (sc->params->media_sampling != MEDIA_SAMPLING_MIS) return true;
    if (seg->depth == 0u && sc->params->max_depth == 1u) return media_segment_eq_end(sc, seg) >= seg->b;
    if (!(e->theta_d >= MEDIA_EQ_MIN_ANGLE)) return false;  // its part subtends less still
    float b_eq = media_segment_eq_end(sc, seg);
    if (b_eq < seg->b && !equiangular_setup(seg->o, seg->d, seg->a, b_eq, y, e)) return false;
    return e->theta_d >= MEDIA_EQ_MIN_ANGLE;
}

// Whether A's part (media_eq_takes_part) holds t: there B stands aside.
static inline bool media_eq_owns(const SceneView* sc, MediumSegment* seg, float3 y, float t, EquiAngular* e) {
    return media_eq_takes_part(sc, seg, y, e) && t <= e->b;
}

// Whether the direction from a collision that makes `depth` scattering events (media/aim.cl)
// is aimed at point lights: in MIS, where the next segment still estimates light (a point light
// cannot be hit); otherwise it is the phase function's, so DELTA stays pbrt-v4's and Mitsuba 3's
// estimator.
static inline bool media_aims(const SceneView* sc, uint depth) {
    return sc->params->media_sampling == MEDIA_SAMPLING_MIS && depth < sc->params->max_depth;
}

// Technique C's direction pdf at a collision on `seg` (the depth it makes: seg->depth + 1).
static inline float media_direction_pdf(const SceneView* sc, const Medium* m, const MediumSegment* seg, float3 x,
                                        float3 wi) {
    return media_aim_direction_pdf(&sc->lights, media_aims(sc, seg->depth + 1u), m, x, -seg->d, wi);
}

// A's transmittance from the segment's start a to its sample t. Under multiple scattering in a
// grey grid (by default, TRANSMITTANCE_MIXED): whether the path's own delta-tracking collision
// on the segment (t_free; INFINITY: none) lies beyond t, which happens with probability
// T(a, t) exactly (real collisions have density sigma_t T): free, where ratio tracking walks
// the majorant cells again. On the plume lit from inside at maxdepth 8 it had ratio tracking's
// relMSE (median 2.84e-2 against 2.90e-2: A's part ends at majorant depth MEDIA_EQ_DEPTH, so T
// stays large) in 0.86x the time (bench/media/compare_variants.py, 128 spp, 6 rounds). Chromatic
// media (the collisions follow the channels' mean), homogeneous ones (T exact) and single
// scattering (the march) keep scene_medium_transmittance.
static inline float3 media_eq_camera_transmittance(const SceneView* sc, const Medium* m, const MediumSegment* seg,
                                                   float t, float t_free, Rng* r) {
    __global const RenderParams* p = sc->params;
    float3 st = m->sigma_a.xyz + m->sigma_s.xyz;
    bool grey = st.x == st.y && st.y == st.z;
    if (m->type == MEDIUM_GRID && grey && p->max_depth > 1u && p->transmittance == TRANSMITTANCE_MIXED &&
        p->media_sampling == MEDIA_SAMPLING_MIS)
        return (float3)(t < t_free ? 1.0f : 0.0f);
    return scene_medium_transmittance(sc, m, seg->o, seg->d, seg->a, t, true, r);
}

// Technique A on the segment at path vertex `vertex`: the light scattered toward -d, to be
// multiplied by the path throughput at o. Its bounce dimensions start at rng->dim (light
// selection, light point, t); it draws only those it uses and starts its transmittance streams
// only once it has a sample: where A stands aside (in MIS) it costs a light selection,
// a setup (and a light-point draw for a triangle light) and at most one walk of the segment's
// majorant cells (shared with B's decisions). t_free: the path's real collision on the segment
// (INFINITY: none), for media_eq_camera_transmittance.
static inline float3 media_equiangular_nee(const SceneView* sc, const Medium* m, MediumSegment* seg, Rng* rng,
                                           uint vertex, float t_free, uint* rays) {
    const LightSet* lset = &sc->lights;
    uint dim0 = rng->dim, pair = (dim0 + 2u) & ~1u;  // selection at dim0, the point's pair, then t
    if (lset->count == 0u) return (float3)(0.0f);
    // One light needs no selection draw (A runs on every segment, mostly to stand aside).
    __global const Light* l = &lset->lights[lset->count == 1u ? 0u : light_select(lset, rng_next(rng))];
    MediaTechniques tech = media_techniques(sc->params, l->type);
    if (!tech.eq || !(l->select_pdf > 0.0f)) return (float3)(0.0f);
    bool point = l->type == LIGHT_POINT;
    float3 y = l->position.xyz;
    if (!point) {
        rng->dim = pair;
        y = light_triangle_point(l, rng_next2(rng));
    }
    EquiAngular e;
    if (!media_eq_takes_part(sc, seg, y, &e)) return (float3)(0.0f);
    rng->dim = pair + 2u;
    float pdf_t;
    float t = equiangular_sample(&e, rng_next(rng), &pdf_t);
    if (!(pdf_t > 0.0f) || !isfinite(pdf_t)) return (float3)(0.0f);
    float3 x = seg->o + t * seg->d;
    GridRay g = medium_grid_ray(m, seg->o, seg->d);
    float3 sigma_a, sigma_s;
    medium_coefficients(sc->medium_density, m, &g, t, &sigma_a, &sigma_s);
    if (!(max_component(sigma_s) > 0.0f)) return (float3)(0.0f);  // zero density: no interaction

    float3 to = y - x;
    float r2 = dot(to, to);
    if (!(r2 > 0.0f)) return (float3)(0.0f);
    float r = sqrt(r2);
    float3 wi = to / r;
    float light_pdf;       // solid angle at x, selection included (point: the selection alone)
    float3 radiance_over;  // arriving radiance / light_pdf
    if (point) {
        light_pdf = l->select_pdf;
        radiance_over = l->emission.xyz / (r2 * light_pdf);
    } else {
        light_pdf = l->select_pdf * light_triangle_pdf(l, x, y);
        if (!(light_pdf > 0.0f) || !isfinite(light_pdf)) return (float3)(0.0f);
        radiance_over = light_triangle_emitted(l, wi) / light_pdf;
    }
    if (!(max_component(radiance_over) > 0.0f)) return (float3)(0.0f);
    float f = phase_eval(-seg->d, wi, m->g);
    // Against C only (B stands aside); a point light has no C: weight 1, no distance pdf.
    bool with_phase = tech.phase && !point;
    float p_dist = with_phase ? medium_distance_pdf(sc->medium_density, m, seg->o, seg->d, t) : 0.0f;
    float p_dir = with_phase ? media_direction_pdf(sc, m, seg, x, wi) : 0.0f;
    float w = power_heuristic(MEDIA_EQ_WEIGHT * pdf_t * light_pdf, p_dist * p_dir);
    if (!(w > 0.0f)) return (float3)(0.0f);
    Rng camera_rng = rng_medium_stream(rng, vertex, MEDIUM_STREAM_CAMERA_T);
    Rng shadow_rng = rng_medium_stream(rng, vertex, MEDIUM_STREAM_EQ_SHADOW);
    float3 T_camera = media_eq_camera_transmittance(sc, m, seg, t, t_free, &camera_rng);
    float3 T_light = scene_transmittance(sc, x, wi, r, seg->medium, true, &shadow_rng, rays);
    return T_camera * T_light * sigma_s * radiance_over * (f * w / pdf_t);
}

// Technique B at a real collision t on `seg`: the light scattered toward -d, per unit of the
// collision's throughput.
static inline float3 media_collision_nee(const SceneView* sc, const Medium* m, MediumSegment* seg, float t,
                                         float u_select, float4 u_light, Rng* shadow_rng, uint* rays) {
    const LightSet* lset = &sc->lights;
    if (lset->count == 0u) return (float3)(0.0f);
    __global const Light* l = &lset->lights[light_select(lset, u_select)];
    MediaTechniques tech = media_techniques(sc->params, l->type);
    if (!tech.dist || !(l->select_pdf > 0.0f)) return (float3)(0.0f);
    float3 x = seg->o + t * seg->d;
    LightSample ls;
    if (!light_sample(lset, l, x, u_light, &ls) || !(max_component(ls.radiance) > 0.0f)) return (float3)(0.0f);
    // The light point as A computes it (not x + wi r, rounded), so B decides A's part as A did. C
    // sees a triangle light's point as its ray's hit, rounded otherwise, which matters only where
    // that moves a decision across a threshold.
    float3 y = l->type == LIGHT_POINT ? l->position.xyz : light_triangle_point(l, u_light.xy);
    EquiAngular e;
    if (tech.eq && media_eq_owns(sc, seg, y, t, &e)) return (float3)(0.0f);  // A's part
    float f = phase_eval(-seg->d, ls.wi, m->g);
    float light_pdf = l->select_pdf * ls.pdf;
    bool with_phase = tech.phase && !ls.is_delta;
    float p_dir = with_phase ? media_direction_pdf(sc, m, seg, x, ls.wi) : 0.0f;
    float w = power_heuristic(light_pdf, p_dir);  // against C: p_dist cancels
    if (!(w > 0.0f)) return (float3)(0.0f);
    float3 T = scene_transmittance(sc, x, ls.wi, ls.distance, seg->medium, false, shadow_rng, rays);
    return T * ls.radiance * (f * w / light_pdf);
}

// Technique C's weight for light `l` hit at y (light_pdf: its solid-angle pdf from the collision,
// selection included) by the direction (pdf dir_pdf, media_direction_pdf) from collision t on seg.
static inline float media_phase_hit_weight(const SceneView* sc, __global const Light* l, MediumSegment* seg,
                                           float t, float dir_pdf, float light_pdf, float3 y) {
    MediaTechniques tech = media_techniques(sc->params, l->type);
    if (!tech.phase) return 0.0f;
    EquiAngular e;
    if (!tech.eq || !media_eq_owns(sc, seg, y, t, &e))
        return power_heuristic(dir_pdf, tech.dist ? light_pdf : 0.0f);  // p_dist cancels
    Medium m = sc->media[seg->medium];  // against A alone
    float p_dist = medium_distance_pdf(sc->medium_density, &m, seg->o, seg->d, t);
    return power_heuristic(p_dist * dir_pdf, MEDIA_EQ_WEIGHT * equiangular_pdf(&e, t) * light_pdf);
}

#endif
