// How a path in a medium reaches the lights. Three techniques estimate the light scattered along
// a ray segment toward the camera, combined by the power heuristic in (t, direction) space:
//   A  equi-angular: a light and a point y on it first, then t in proportion to 1 / |x(t) - y|^2
//      (point and triangle lights; Kulla & Fajardo 2012), at the segment itself;
//   B  distance + light: t by delta tracking, then next-event estimation at the collision;
//   C  distance + phase: t by delta tracking, then the phase function's direction hits a light.
// Their pdfs at a sample (t, w toward light point y) are
//   A: p_eq(t | y) p_light(w),  B: p_dist(t) p_light(w),  C: p_dist(t) p_phase(w),
// with p_light in solid angle at x(t) (selection included) and p_dist medium_distance_pdf. Which
// techniques share a (t, w) depends on A's role for the segment and light point (media_eq_role):
// where A takes part, A and C (B stands aside); elsewhere B and C; by the power heuristic. Each
// technique weighs its own samples by the same rule, so the weights sum to one at every (t, w)
// and the sum is unbiased, though A and B/C sample t independently. The path continues from
// B/C's collision (Cycles does the same); params->media_sampling picks the set:
//   DELTA: B, C (pbrt-v4, Mitsuba 3);  EQUIANGULAR: A, C for point and triangle lights, B, C for
//   the others (infinite and distant lights cannot be equi-angular sampled);  MIS: A, B, C;
//   MARCH: as EQUIANGULAR, with ray-marched transmittances (biased; for charts of that bias).
// Transmittances come from params->transmittance: by default (TRANSMITTANCE_MIXED, MIS and
// EQUIANGULAR) the unbiased ray march of media/medium.cl on A's camera segment and shadow ray
// (ratio tracking on the camera segment where A takes part by the thin rule, below) and ratio
// tracking on every other shadow ray; ratio tracking everywhere for DELTA.
// params->mis_mode removes C (light only) or the light-sampling techniques for non-delta lights
// (BSDF only), as on surfaces. In MIS, A takes part (media_eq_role) on segments that are not
// optically thick, where they subtend at least MEDIA_EQ_MIN_ANGLE at the light point, on the
// camera's own segments in single scattering, and on optically thin segments where A's estimated
// variance x cost is below B's. The rule depends only on the segment and the light point (and
// the render's maxdepth), which every technique knows, so the weights still sum to one.
// Why A goes alone where it takes part: its samples are stratified by the sampler and its
// transmittances marched, so where A is good it is better than its pdf says, and B (delta
// tracking, ratio-tracked shadow rays) mixed in by the power heuristic only added noise and a
// shadow ray: on the plume with a light inside, mis had 1.25x equi-angular's relMSE x time with B
// sharing everywhere (MEDIA_EQ_WEIGHT 4), 1.07x with B aside (bench/media). Where A is poor
// (thick segments; a far light over segments that are neither thin nor the whole estimate) B
// alone did better than the two mixed.
#ifndef KETTLE_INTEGRATOR_MEDIA_CL
#define KETTLE_INTEGRATOR_MEDIA_CL

#include "integrator/scene_view.cl"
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
    float tau_major;  // the majorant's optical depth over [a, b], or -1 until a decision needs it
    float cv2_major;  // the majorant's squared coefficient of variation over [a, b] (with tau_major)
    uint depth;       // scattering events before this segment (0: the camera's ray)
} MediumSegment;

#define MEDIA_EQ_MIN_ANGLE 0.5f  // radians
#define MEDIA_EQ_THIN_DEPTH 1.0f   // at most MEDIA_EQ_THICK_DEPTH: the thin rule needs the whole walk
#define MEDIA_EQ_THICK_DEPTH 4.0f  // where media_segment_moments stops walking
// A's pdf counts this many times in its weights against C, as if A took that many samples (the
// power heuristic with sample counts; the weights still sum to one): A's variance is below what
// its pdf alone suggests (above). Measured when B still shared A's samples: on the plume with a
// light inside, mis had 3.6x equi-angular's error at 64 spp with weight 1, 0.99x with 4.
#define MEDIA_EQ_WEIGHT 4.0f

// A's role for a segment and light point (see the header): which techniques share the (t, w).
#define MEDIA_A_NONE 0u   // A stands aside: B and C
#define MEDIA_A_ALONE 1u  // B stands aside: A and C
#define MEDIA_A_THIN 2u   // as MEDIA_A_ALONE, taken by the thin rule (A's camera segment ratio tracked)

// The segment's majorant depth and the squared coefficient of variation of the majorant along it
// (both complete only below MEDIA_EQ_THICK_DEPTH, where the walk stops: a thick medium costs a
// few majorant cells, not the whole segment), walked the first time a decision needs them and
// kept in `seg` (an environment-lit medium never needs them).
static inline void media_segment_moments(const SceneView* sc, MediumSegment* seg) {
    if (seg->tau_major >= 0.0f) return;
    Medium m = sc->media[seg->medium];
    float tau2;
    float tau = medium_majorant_depth(sc->medium_density, &m, seg->o, seg->d, seg->a, seg->b, MEDIA_EQ_THICK_DEPTH,
                                      &tau2);
    seg->tau_major = tau;
    seg->cv2_major = tau > 0.0f ? fmax((seg->b - seg->a) * tau2 / (tau * tau) - 1.0f, 0.0f) : INFINITY;
}

// A's role given e's setup. Outside MIS, A is the only technique for point and triangle lights
// (B is off) and must always take part. In MIS, in this order:
//  - A stands aside on optically thick segments (majorant depth MEDIA_EQ_THICK_DEPTH or more):
//    its pdf ignores the transmittance, which falls steeply across them, while B's collisions
//    follow it (on the plume at 4x density, light inside, single scattering, mis had 2.4-2.8x
//    delta tracking's relMSE x time with A and B sharing those segments by the power heuristic,
//    1.0-1.5x with A aside; testing instead whether the light's nearest point lies beyond that
//    depth left A on too many of them: 2.0-3.0x);
//  - alone on the camera's own segments (no scattering before) in single scattering (maxdepth 1),
//    where that segment is the whole estimate: with its stratified t and marched transmittances
//    A is nearly noise-free along the segment even for a far light, where its pdf is close to
//    uniform (plume with a far light: 7-10x B's efficiency). With multiple scattering the
//    higher orders hold most of the noise and A's marches do not pay for a far light (mis took
//    1.6x delta tracking's time to its error on the plume with a far light, maxdepth 8);
//  - alone where the segment subtends at least MEDIA_EQ_MIN_ANGLE at the light;
//  - on a thin segment (depth below MEDIA_EQ_THIN_DEPTH), by estimated variance x cost of the
//    segment's single scattering, with T ~ 1: B collides with probability ~tau (its shadow ray
//    costs that much) with relative variance peak / tau - 1 (equiangular_peak: how far 1 / r^2
//    is from flat), so cost x variance is peak - tau; A casts a shadow ray wherever the density
//    is not 0, with relative variance the squared coefficient of variation of the density along
//    the segment, estimated by the majorant's, and divided by MEDIA_EQ_WEIGHT (its stratified
//    samples and marched shadow ray do better than independent ones, as in the weights; without
//    the division mis took 1.27x as long to its error on the plume with a light inside, and 0.96x
//    with a far light). So a far light (peak ~ 1) over very uneven thin steam stays with B,
//    whose collisions follow the density, and a near light or a smooth thin medium takes A;
//  - else (a far light's nearly uniform pdf over a segment neither thin nor thick) B.
static inline uint media_eq_role(const SceneView* sc, MediumSegment* seg, const EquiAngular* e) {
    if (sc->params->media_sampling != MEDIA_SAMPLING_MIS) return MEDIA_A_ALONE;
    media_segment_moments(sc, seg);
    if (!(seg->tau_major < MEDIA_EQ_THICK_DEPTH)) return MEDIA_A_NONE;
    if (seg->depth == 0u && sc->params->max_depth == 1u) return MEDIA_A_ALONE;
    if (e->theta_d >= MEDIA_EQ_MIN_ANGLE) return MEDIA_A_ALONE;
    if (!(seg->tau_major < MEDIA_EQ_THIN_DEPTH)) return MEDIA_A_NONE;
    float gain = equiangular_peak(e) - seg->tau_major;
    return seg->cv2_major < MEDIA_EQ_WEIGHT * gain ? MEDIA_A_THIN : MEDIA_A_NONE;
}

// A's role with light point y on `seg` (its setup in *e): none where A cannot sample.
static inline uint media_eq_role_for(const SceneView* sc, MediumSegment* seg, float3 y, EquiAngular* e) {
    if (!equiangular_setup(seg->o, seg->d, seg->a, seg->b, y, e)) return MEDIA_A_NONE;
    return media_eq_role(sc, seg, e);
}

// Technique A on the segment at path vertex `vertex`: the light scattered toward -d, to be
// multiplied by the path throughput at o. Its bounce dimensions start at rng->dim (light
// selection, light point, t); it draws only those it uses and starts its transmittance streams
// only once it has a sample: where A stands aside (in MIS) it costs a light selection,
// a setup (and a light-point draw for a triangle light) and at most one walk of the segment's
// majorant cells (shared with B's decisions).
static inline float3 media_equiangular_nee(const SceneView* sc, const Medium* m, MediumSegment* seg, Rng* rng,
                                           uint vertex, uint* rays) {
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
    uint role = media_eq_role_for(sc, seg, y, &e);
    if (role == MEDIA_A_NONE) return (float3)(0.0f);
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
    float w = power_heuristic(MEDIA_EQ_WEIGHT * pdf_t * light_pdf, p_dist * f);
    if (!(w > 0.0f)) return (float3)(0.0f);
    // Where A takes part by the thin rule, its camera segment is cheaper by ratio tracking (less
    // than one tentative collision on average there) than by a march over it; its shadow ray,
    // whose depth is not known, keeps the march (with ratio tracking there mis had 1.25x
    // equi-angular's relMSE x time on the plume with a light inside, at 256 spp; 1.01x with it).
    bool march_camera = role != MEDIA_A_THIN;
    Rng camera_rng = rng_medium_stream(rng, vertex, MEDIUM_STREAM_CAMERA_T);
    Rng shadow_rng = rng_medium_stream(rng, vertex, MEDIUM_STREAM_EQ_SHADOW);
    float3 T_camera = scene_medium_transmittance(sc, m, seg->o, seg->d, seg->a, t, march_camera, &camera_rng);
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
    // The light point as A computes it (not x + wi r, rounded), so B decides A's role as A did. C
    // sees a triangle light's point as its ray's hit, rounded otherwise, which matters only where
    // that moves a decision across a threshold.
    float3 y = l->type == LIGHT_POINT ? l->position.xyz : light_triangle_point(l, u_light.xy);
    EquiAngular e;
    uint role = tech.eq ? media_eq_role_for(sc, seg, y, &e) : MEDIA_A_NONE;
    if (role != MEDIA_A_NONE) return (float3)(0.0f);  // A's part
    float f = phase_eval(-seg->d, ls.wi, m->g);
    float light_pdf = l->select_pdf * ls.pdf;
    bool with_phase = tech.phase && !ls.is_delta;
    float w = power_heuristic(light_pdf, with_phase ? f : 0.0f);  // against C: p_dist cancels
    if (!(w > 0.0f)) return (float3)(0.0f);
    float3 T = scene_transmittance(sc, x, ls.wi, ls.distance, seg->medium, false, shadow_rng, rays);
    return T * ls.radiance * (f * w / light_pdf);
}

// Technique C's weight for light `l` hit at y (light_pdf: its solid-angle pdf from the collision,
// selection included) by the phase-sampled direction (pdf phase_pdf) from collision t on seg.
static inline float media_phase_hit_weight(const SceneView* sc, __global const Light* l, MediumSegment* seg,
                                           float t, float phase_pdf, float light_pdf, float3 y) {
    MediaTechniques tech = media_techniques(sc->params, l->type);
    if (!tech.phase) return 0.0f;
    EquiAngular e;
    uint role = tech.eq ? media_eq_role_for(sc, seg, y, &e) : MEDIA_A_NONE;
    if (role == MEDIA_A_NONE) return power_heuristic(phase_pdf, tech.dist ? light_pdf : 0.0f);  // p_dist cancels
    Medium m = sc->media[seg->medium];  // against A alone
    float p_dist = medium_distance_pdf(sc->medium_density, &m, seg->o, seg->d, t);
    return power_heuristic(p_dist * phase_pdf, MEDIA_EQ_WEIGHT * equiangular_pdf(&e, t) * light_pdf);
}

#endif
