// Unidirectional volumetric path tracer: next-event estimation at every non-delta vertex (one
// light, by its select_pdf), BSDF or phase sampling to continue (in MIS, medium directions are
// also aimed at point lights: media/aim.cl), MIS (power heuristic) between the two wherever both
// can reach a light (infinite and area lights), Russian roulette. In media
// (integrator/media.cl) delta tracking finds the collisions and equi-angular sampling adds its
// own estimate of the light along each segment. maxdepth counts scattering events, surface and
// medium, as in pbrt-v4. params->mis_mode can switch either technique off (tests, charts).
#ifndef KETTLE_INTEGRATOR_PATH_CL
#define KETTLE_INTEGRATOR_PATH_CL

#include "shared/types.h"
#include "common/math.cl"
#include "common/rng.cl"
#include "accel/bvh.cl"
#include "camera/camera.cl"
#include "geometry/surface.cl"
#include "bsdf/bsdf.cl"
#include "light/lights.cl"
#include "texture/texture.cl"
#include "glints/footprint.cl"
#include "integrator/scene_view.cl"
#include "integrator/media.cl"

// MIS weight of a light reached by BSDF sampling (pdfs in solid angle, light's with selection).
static inline float path_bsdf_hit_weight(uint mis_mode, bool prev_delta, float bsdf_pdf, float light_pdf) {
    if (prev_delta || mis_mode == MIS_BSDF_ONLY) return 1.0f;
    if (mis_mode == MIS_LIGHT_ONLY) return 0.0f;
    return power_heuristic(bsdf_pdf, light_pdf);
}

// Russian roulette (pbrt-v4's rule, from the rr_depth-th scattering event on: pbrt-v4 2, kettle 5):
// survive with max(beta) (times eta_scale). false: the path ends (also when beta is zero).
static inline bool path_russian_roulette(Rng* rng, float3* beta, float eta_scale, uint depth, uint rr_depth) {
    float rr_beta = max_component(*beta) * eta_scale;
    if (!(max_component(*beta) > 0.0f)) return false;
    if (rr_beta < 1.0f && depth >= rr_depth) {
        float q = fmax(0.0f, 1.0f - rr_beta);
        if (rng_next(rng) < q) return false;
        *beta /= 1.0f - q;
    }
    return true;
}

// *rays counts every ray traced (closest hit and shadow), for the rays/s figure.
static inline float3 path_trace(const SceneView* sc, Ray ray, Rng* rng, uint* rays) {
    __global const RenderParams* prm = sc->params;
    float3 L = (float3)(0.0f);
    float3 beta = (float3)(1.0f);
    float eta_scale = 1.0f;  // product of eta^2 over transmissions: Russian roulette ignores the
                             // 1/eta^2 radiance scaling (pbrt-v4's rule)
    bool prev_delta = true;  // the camera ray counts as a delta "bounce": no MIS for what it sees
    float prev_pdf = 0.0f;
    float3 prev_p = ray.o;
    const LightSet* lset = &sc->lights;
    uint depth = 0;  // scattering events so far
    uint medium = prm->medium_count > 0u ? prm->camera_medium : MEDIUM_NONE;  // the ray's medium
    // The previous vertex as a medium collision (else a surface): its segment and t, for the MIS
    // weight of a light the phase-sampled ray hits.
    bool prev_medium = false;
    MediumSegment prev_seg;
    float prev_t = 0.0f;

    // `vertex` keys the random numbers; it advances at every hit, scattering or not.
    for (uint vertex = 0; vertex < prm->max_depth + PATH_MAX_PASS_THROUGH + 1u; ++vertex) {
        rng_start_bounce(rng, vertex);
        Hit h = bvh_traverse(sc->nodes, sc->tris, ray.o, ray.d, 0.0f, INFINITY, false);
        *rays += 1u;
        float t_hit = h.prim == ~0u ? INFINITY : h.t;

        if (medium != MEDIUM_NONE) {
            // The segment to the hit (or to infinity) lies in `medium`: delta tracking for a
            // collision to continue from, and the light scattered along it by equi-angular
            // sampling (which may use that collision for its transmittance).
            Medium med = sc->media[medium];
            MediumSegment seg;
            seg.o = ray.o;
            seg.d = ray.d;
            seg.medium = medium;
            seg.depth = depth;
            rng->dim = RNG_CAMERA_DIMS + vertex * RNG_DIMS_PER_BOUNCE + 11u;  // past the vertex's own
            if (medium_clip(&med, ray.o, ray.d, t_hit, &seg.a, &seg.b)) {
                seg.b_eq = -1.0f;  // walked when a decision needs it (media_segment_eq_end)
                Rng track_rng = rng_medium_stream(rng, vertex, MEDIUM_STREAM_TRACK);
                MediumEvent ev = medium_sample_distance(sc->medium_density, &med, ray.o, ray.d, t_hit, &track_rng);
                if (depth < prm->max_depth && prm->media_sampling != MEDIA_SAMPLING_DELTA) {
                    // The path's real collision (none: INFINITY; 0 where tracking gave up, as
                    // ratio tracking does) for A's transmittance.
                    float t_free = ev.scattered ? ev.t : (all_zero3(ev.weight) ? 0.0f : INFINITY);
                    L += beta * media_equiangular_nee(sc, &med, &seg, rng, vertex, t_free, rays);
                }
                beta *= ev.weight;
                if (!(max_component(beta) > 0.0f)) break;
                rng_start_bounce(rng, vertex);
                if (ev.scattered) {
                    if (depth == prm->max_depth) break;
                    ++depth;
                    float u_select = rng_next(rng);
                    float2 u_light_a = rng_next2(rng);
                    float2 u_light_b = rng_next2(rng);
                    Rng shadow_rng = rng_medium_stream(rng, vertex, MEDIUM_STREAM_SHADOW);
                    L += beta * media_collision_nee(sc, &med, &seg, ev.t, u_select,
                                                    (float4)(u_light_a, u_light_b), &shadow_rng, rays);
                    float3 x = ray.o + ev.t * ray.d;
                    float3 wi;
                    float u_choice = rng_next(rng);  // the surface's lobe dimension
                    float dir_weight;
                    float dir_pdf = media_aim_sample(&sc->lights, media_aims(sc, depth), &med, x, -ray.d, u_choice,
                                                      rng_next2(rng), &wi, &dir_weight);
                    beta *= dir_weight;
                    prev_delta = false;
                    prev_pdf = dir_pdf;
                    prev_p = x;
                    prev_medium = true;
                    prev_seg = seg;
                    prev_t = ev.t;
                    if (!path_russian_roulette(rng, &beta, eta_scale, depth, prm->rr_depth)) break;
                    ray.o = x;
                    ray.d = wi;
                    ray.has_differentials = false;
                    ray.cone_width += ray.cone_spread * ev.t;
                    continue;
                }
            }
            rng_start_bounce(rng, vertex);
        }

        if (h.prim == ~0u) {
            if (lset->env_index != ~0u) {
                __global const Light* env = &lset->lights[lset->env_index];
                float env_pdf;
                float3 env_radiance = light_env_radiance(lset, ray.d, &env_pdf);
                float light_pdf = env->select_pdf * env_pdf;
                float w = prev_medium ? media_phase_hit_weight(sc, env, &prev_seg, prev_t, prev_pdf, light_pdf,
                                                               ray.o + ray.d)
                                      : path_bsdf_hit_weight(prm->mis_mode, prev_delta, prev_pdf, light_pdf);
                if (w > 0.0f) L += beta * env_radiance * w;
            }
            break;
        }

        SurfaceHit sh = surface_from_hit(sc->tris, sc->infos, sc->verts, h, &ray);
        int li_hit = sc->tri_light[h.prim];
        if (li_hit >= 0) {  // emission counts even at the last vertex (pbrt-v4's order)
            __global const Light* l = &lset->lights[li_hit];
            float3 Le = light_triangle_emitted(l, ray.d);
            if (max_component(Le) > 0.0f) {
                float light_pdf = l->select_pdf * light_triangle_pdf(l, prev_p, sh.p);
                float w = prev_medium ? media_phase_hit_weight(sc, l, &prev_seg, prev_t, prev_pdf, light_pdf, sh.p)
                                      : path_bsdf_hit_weight(prm->mis_mode, prev_delta, prev_pdf, light_pdf);
                L += beta * Le * w;
            }
        }
        // The geometric normal as the mesh has it (outside), before it is turned toward wo.
        float3 ng_outside = sh.ng;

        Material mat = sc->materials[sh.material];
        const Material* m = &mat;
        if (m->type == MATERIAL_INTERFACE) {
            // No scattering: continue the same ray beyond the surface (pbrt-v4 skips it too).
            ray.o = surface_offset_origin(sh.p, sh.ng, ray.d);
            ray.has_differentials = false;
            ray.cone_width += ray.cone_spread * h.t;
            if (prm->medium_count > 0u) medium = medium_toward(sc->tri_medium[h.prim], medium, ray.d, ng_outside);
            continue;
        }
        if (depth == prm->max_depth) break;
        ++depth;

        float3 wo_world = -ray.d;
        // The outside is where the (winding or shading-normal aligned) geometric normal points.
        bool entering = dot(wo_world, sh.ng) > 0.0f;
        if (mat.normal_map >= 0) {
            // pbrt-v4's normal map: the tangent-space normal in the frame of dp/du and the front
            // side's ns (before the flip below, or a back face would see the map mirrored in x).
            float3 nt = texture_lookup(sc->texels, &sc->textures[mat.normal_map], sh.uv);
            float len2 = dot(nt, nt);
            if (len2 > 0.0f) sh.ns = frame_to_world(frame_from_normal_tangent(sh.ns, sh.dpdu), nt * rsqrt(len2));
        }
        // Face the frame toward wo: every BSDF responds from both sides.
        if (!entering) { sh.ng = -sh.ng; sh.ns = -sh.ns; }
        bool ns_turned_away = dot(wo_world, sh.ns) <= 0.0f;
        if (ns_turned_away) sh.ns = sh.ng;  // shading normal turned away: use ng
        Frame frame = frame_from_normal_tangent(sh.ns, sh.dpdu);
        float3 wo = frame_to_local(frame, wo_world);
        if (mat.reflectance_texture >= 0)  // clamped to [0, 1] like pbrt-v4's diffuse reflectance
            mat.reflectance.xyz = clamp(texture_lookup(sc->texels, &sc->textures[mat.reflectance_texture], sh.uv), 0.0f, 1.0f);
        BsdfContext bctx = bsdf_context_none();
        bctx.pdf_used = prm->emitter_count > 0u;  // only MIS at an emitter reads it
        if (mat.type == MATERIAL_GLINT) {
            bctx.glints = sc->glints;
            bctx.glint = glint_query_for_path_hit(prm, sc->glint_maps, (uint)mat.glint_map, sh.uv, sh.duvdx, sh.duvdy,
                                                  mat.sigma_r);
        }
        // --glint-footprint pixel: a camera ray's glints see its point and distant lights over
        // the whole pixel (glints/footprint.cl).
        bool pixel_glints = mat.type == MATERIAL_GLINT && prm->glint_footprint_mode == GLINT_FOOTPRINT_PIXEL &&
                            ray.has_differentials;

        // Next-event estimation: one light, chosen by select_pdf (render/scene_arrays.cpp).
        float u_select = rng_next(rng);
        float2 u_light_a = rng_next2(rng);  // separate draws: the order of calls inside a vector
        float2 u_light_b = rng_next2(rng);  // literal is unspecified
        float4 u_light = (float4)(u_light_a, u_light_b);
        // The BSDF sample's numbers, drawn before the next-event estimate so that it may take the
        // sample with its own evaluation (bsdf_eval_and_sample: a glint material's one P-NDF walk).
        float u_lobe = rng_next(rng);
        float2 u_bsdf = rng_next2(rng);
        BsdfSample bs;
        bool sampled = false, sample_taken = false;
        if (lset->count > 0 && !bsdf_is_delta(m)) {
            uint li = light_select(lset, u_select);
            __global const Light* light = &lset->lights[li];
            bool delta_light = light->type == LIGHT_POINT || light->type == LIGHT_DISTANT;
            LightSample ls;
            if ((delta_light || prm->mis_mode != MIS_BSDF_ONLY) && light->select_pdf > 0.0f &&
                light_sample(lset, light, sh.p, u_light, &ls) && max_component(ls.radiance) > 0.0f) {
                float3 wi = frame_to_local(frame, ls.wi);
                float bsdf_pdf;
                float3 f;
                if (pixel_glints && delta_light) {  // the light's query is not the sample's
                    BsdfContext nee_ctx = bctx;
                    // The turn of the macro normal against the half vector across the pixel: the
                    // surface's curvature, the pinhole at h.t, a point light at ls.distance.
                    float3 dndu, dndv;
                    surface_normal_derivatives(sc->infos, sc->verts, h, &dndu, &dndv);
                    if (ns_turned_away) dndu = dndv = (float3)(0.0f);  // the frame is ng's: flat
                    float inv_o = 1.0f / h.t, inv_i = light->type == LIGHT_POINT ? 1.0f / ls.distance : 0.0f;
                    float3 dhdu = glint_half_vector_turn(wo_world, ls.wi, inv_o, inv_i, sh.dpdu);
                    float3 dhdv = glint_half_vector_turn(wo_world, ls.wi, inv_o, inv_i, sh.dpdv);
                    float3 hl = normalize(wo + wi);
                    float4 curv = glint_curvature_uv(frame, dndu, dndv, dhdu, dhdv, fmax(hl.z, 0.0f), entering);
                    nee_ctx.glint = glint_pixel_query(prm, sc->glint_maps, (uint)mat.glint_map, sh.uv, sh.duvdx,
                                                      sh.duvdy, ray.film_offset, mat.sigma_r, curv);
                    f = bsdf_eval(&nee_ctx, m, wo, wi, entering, &bsdf_pdf);
                } else {
                    f = bsdf_eval_and_sample(&bctx, m, wo, entering, wi, &bsdf_pdf, u_lobe, u_bsdf, &bs, &sampled);
                    sample_taken = true;
                }
                // The shading and geometric normals must agree on which side the light is.
                if (max_component(f) > 0.0f && (dot(ls.wi, sh.ng) > 0.0f) == (wi.z > 0.0f)) {
                    // Aim the shadow ray from the offset origin at the light point itself: aimed
                    // along ls.wi from the offset origin it crossed the light's own plane before
                    // its end and counted the light as its occluder (lights closer than ~1).
                    float3 o = surface_offset_origin(sh.p, sh.ng, ls.wi);
                    float3 shadow_dir = ls.wi;
                    float shadow_dist = ls.distance;
                    if (isfinite(ls.distance)) {
                        float3 to = sh.p + ls.wi * ls.distance - o;
                        shadow_dist = length(to);
                        shadow_dir = to / shadow_dist;
                    }
                    uint shadow_medium = prm->medium_count > 0u
                                             ? medium_toward(sc->tri_medium[h.prim], medium, ls.wi, ng_outside)
                                             : MEDIUM_NONE;
                    Rng shadow_rng = rng_medium_stream(rng, vertex, MEDIUM_STREAM_SHADOW);
                    float3 T = scene_transmittance(sc, o, shadow_dir, shadow_dist, shadow_medium, false, &shadow_rng, rays);
                    if (!all_zero3(T)) {  // signed estimates (TRANSMITTANCE_SERIES) count too
                        float pdf = light->select_pdf * ls.pdf;
                        float w = (ls.is_delta || prm->mis_mode == MIS_LIGHT_ONLY) ? 1.0f : power_heuristic(pdf, bsdf_pdf);
                        L += beta * T * f * fabs(wi.z) * ls.radiance * (w / pdf);
                    }
                }
            }
        }

        // Continue by sampling the BSDF.
        if (!sample_taken) sampled = bsdf_sample(&bctx, m, wo, entering, u_lobe, u_bsdf, &bs);
        if (!sampled) break;
        float3 wi_world = frame_to_world(frame, bs.wi);
        // The shading normal may send a direction to the wrong side of the geometry: end it.
        if ((dot(wi_world, sh.ng) > 0.0f) != (bs.wi.z > 0.0f)) break;
        beta *= bs.weight;
        if (bs.is_transmission) eta_scale *= bs.eta * bs.eta;
        prev_delta = bs.is_delta;
        prev_pdf = bs.pdf;
        prev_p = sh.p;
        prev_medium = false;
        if (!path_russian_roulette(rng, &beta, eta_scale, depth, prm->rr_depth)) break;
        if (prm->medium_count > 0u) medium = medium_toward(sc->tri_medium[h.prim], medium, wi_world, ng_outside);

        ray.o = surface_offset_origin(sh.p, sh.ng, wi_world);
        ray.d = wi_world;
        ray.has_differentials = false;  // from here the footprint follows the ray cone
        ray.cone_width += ray.cone_spread * h.t;
    }
    return L;
}

#endif
