// Unidirectional path tracer: next-event estimation at every non-delta vertex (one light, by its
// select_pdf), BSDF sampling to continue, MIS (power heuristic) between the two
// wherever both can reach a light (infinite and area lights), Russian roulette. maxdepth counts
// scattering events as in pbrt-v4. params->mis_mode can switch either technique off (tests,
// charts).
#ifndef KETTLE_INTEGRATOR_PATH_CL
#define KETTLE_INTEGRATOR_PATH_CL

#include "shared/types.h"
#include "shared/scene_buffers.h"
#include "common/math.cl"
#include "common/rng.cl"
#include "accel/bvh.cl"
#include "camera/camera.cl"
#include "geometry/surface.cl"
#include "bsdf/bsdf.cl"
#include "light/lights.cl"
#include "texture/texture.cl"
#include "glints/footprint.cl"

// Vertices an interface material may add to a path beyond max_depth (they do not scatter, so
// they do not count as depth; the cap keeps a ray between stacked interfaces from looping).
#define PATH_MAX_PASS_THROUGH 64u

// The scene as the integrator sees it: the params, the buffers of shared/scene_buffers.h that
// are not lights, and the lights gathered into a LightSet.
typedef struct {
    __global const RenderParams* params;
#define KETTLE_SCENE_VIEW_FIELD(type, name, arrays, group) KETTLE_SCENE_IN_VIEW_##group(__global const type* name;)
    KETTLE_SCENE_BUFFERS(KETTLE_SCENE_VIEW_FIELD)  // nodes, tris, infos, ..., textures, texels
#undef KETTLE_SCENE_VIEW_FIELD
    LightSet lights;
    GlintBuffers glints;  // the GLINTS group again, as the BSDFs take it
} SceneView;

// The LIGHTS group of shared/scene_buffers.h, by name, and the light parameters of `p`.
static inline LightSet light_set_make(__global const RenderParams* p KETTLE_SCENE_LIGHT_PARAMS) {
    LightSet ls;
    ls.lights = lights;
    ls.cdf = light_cdf;
    ls.count = p->light_count;
    ls.env_index = p->env_light_index;
    ls.env_constant = p->env_radiance.xyz;
    ls.env.texels = env_texels;
    ls.env.dist = env_dist;
    ls.env.width = p->env_width;
    ls.env.height = p->env_height;
    ls.env.mapping = p->env_mapping;
    for (int i = 0; i < 3; ++i) {
        ls.env.light_from_world[i] = p->env_light_from_world[i];
        ls.env.world_from_light[i] = p->env_world_from_light[i];
    }
    return ls;
}

// A kernel's scene parameters (params KETTLE_SCENE_BUFFER_PARAMS) as a SceneView: each field
// from the parameter of its name.
static inline SceneView scene_view_make(__global const RenderParams* params KETTLE_SCENE_BUFFER_PARAMS) {
    SceneView sv;
    sv.params = params;
#define KETTLE_SCENE_VIEW_SET(type, name, arrays, group) KETTLE_SCENE_IN_VIEW_##group(sv.name = name;)
    KETTLE_SCENE_BUFFERS(KETTLE_SCENE_VIEW_SET)
#undef KETTLE_SCENE_VIEW_SET
    sv.lights = light_set_make(params KETTLE_SCENE_LIGHT_ARGS);
    sv.glints.maps = glint_maps;
    sv.glints.normals = glint_normals;
    sv.glints.jacobians = glint_jacobians;
    sv.glints.bounds = glint_bounds;
    return sv;
}

// MIS weight of a light reached by BSDF sampling (pdfs in solid angle, light's with selection).
static inline float path_bsdf_hit_weight(uint mis_mode, bool prev_delta, float bsdf_pdf, float light_pdf) {
    if (prev_delta || mis_mode == MIS_BSDF_ONLY) return 1.0f;
    if (mis_mode == MIS_LIGHT_ONLY) return 0.0f;
    return power_heuristic(bsdf_pdf, light_pdf);
}

// Shadow rays pass through interface surfaces (media boundaries that do not scatter). Any hit
// first; only when that hit is an interface, step through the hits nearest first (at most
// PATH_MAX_PASS_THROUGH of them) to see whether anything opaque lies before the light.
static inline bool scene_occluded(const SceneView* sc, float3 o, float3 d, float dist, uint* rays) {
    float tmax = isfinite(dist) ? dist * (1.0f - 1e-4f) : INFINITY;
    *rays += 1u;
    Hit h = bvh_traverse(sc->nodes, sc->tris, o, d, 0.0f, tmax, true);
    if (h.prim == ~0u) return false;
    if (sc->materials[sc->infos[h.prim].material].type != MATERIAL_INTERFACE) return true;
    float tmin = 0.0f;
    for (uint k = 0; k < PATH_MAX_PASS_THROUGH; ++k) {
        *rays += 1u;
        h = bvh_traverse(sc->nodes, sc->tris, o, d, tmin, tmax, false);
        if (h.prim == ~0u) return false;
        if (sc->materials[sc->infos[h.prim].material].type != MATERIAL_INTERFACE) return true;
        tmin = h.t * (1.0f + 1e-5f) + 1e-6f;  // past this interface
    }
    return true;  // a stack of interfaces too deep to follow: call it blocked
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

    // `vertex` keys the random numbers; it advances at every hit, scattering or not.
    for (uint vertex = 0; vertex < prm->max_depth + PATH_MAX_PASS_THROUGH + 1u; ++vertex) {
        rng_start_bounce(rng, vertex);
        Hit h = bvh_traverse(sc->nodes, sc->tris, ray.o, ray.d, 0.0f, INFINITY, false);
        *rays += 1u;
        if (h.prim == ~0u) {
            if (lset->env_index != ~0u) {
                float light_pdf = lset->lights[lset->env_index].select_pdf * light_env_pdf(lset, ray.d);
                float w = path_bsdf_hit_weight(prm->mis_mode, prev_delta, prev_pdf, light_pdf);
                if (w > 0.0f) L += beta * light_env_radiance(lset, ray.d) * w;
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
                float w = path_bsdf_hit_weight(prm->mis_mode, prev_delta, prev_pdf, light_pdf);
                L += beta * Le * w;
            }
        }

        Material mat = sc->materials[sh.material];
        const Material* m = &mat;
        if (m->type == MATERIAL_INTERFACE) {
            // No scattering: continue the same ray beyond the surface (pbrt-v4 skips it too).
            ray.o = surface_offset_origin(sh.p, sh.ng, ray.d);
            ray.has_differentials = false;
            ray.cone_width += ray.cone_spread * h.t;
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
        if (dot(wo_world, sh.ns) <= 0.0f) sh.ns = sh.ng;  // shading normal turned away: use ng
        Frame frame = frame_from_normal_tangent(sh.ns, sh.dpdu);
        float3 wo = frame_to_local(frame, wo_world);
        if (mat.reflectance_texture >= 0)  // clamped to [0, 1] like pbrt-v4's diffuse reflectance
            mat.reflectance.xyz = clamp(texture_lookup(sc->texels, &sc->textures[mat.reflectance_texture], sh.uv), 0.0f, 1.0f);
        BsdfContext bctx = bsdf_context_none();
        if (mat.type == MATERIAL_GLINT) {
            bctx.glints = sc->glints;
            bctx.glint = glint_query_for_hit(sc->glint_maps, (uint)mat.glint_map, sh.uv, sh.duvdx, sh.duvdy,
                                             prm->glint_footprint_scale, prm->glint_footprint_mode, mat.sigma_r);
        }

        // Next-event estimation: one light, chosen by select_pdf (render/scene_arrays.cpp).
        float u_select = rng_next(rng);
        float2 u_light_a = rng_next2(rng);  // separate draws: the order of calls inside a vector
        float2 u_light_b = rng_next2(rng);  // literal is unspecified
        float4 u_light = (float4)(u_light_a, u_light_b);
        if (lset->count > 0 && !bsdf_is_delta(m)) {
            uint li = light_select(lset, u_select);
            __global const Light* light = &lset->lights[li];
            bool delta_light = light->type == LIGHT_POINT || light->type == LIGHT_DISTANT;
            LightSample ls;
            if ((delta_light || prm->mis_mode != MIS_BSDF_ONLY) && light->select_pdf > 0.0f &&
                light_sample(lset, light, sh.p, u_light, &ls) && max_component(ls.radiance) > 0.0f) {
                float3 wi = frame_to_local(frame, ls.wi);
                float bsdf_pdf;
                float3 f = bsdf_eval(&bctx, m, wo, wi, entering, &bsdf_pdf);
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
                    if (!scene_occluded(sc, o, shadow_dir, shadow_dist, rays)) {
                        float pdf = light->select_pdf * ls.pdf;
                        float w = (ls.is_delta || prm->mis_mode == MIS_LIGHT_ONLY) ? 1.0f : power_heuristic(pdf, bsdf_pdf);
                        L += beta * f * fabs(wi.z) * ls.radiance * (w / pdf);
                    }
                }
            }
        }

        // Continue by sampling the BSDF.
        BsdfSample bs;
        float u_lobe = rng_next(rng);
        if (!bsdf_sample(&bctx, m, wo, entering, u_lobe, rng_next2(rng), &bs)) break;
        float3 wi_world = frame_to_world(frame, bs.wi);
        // The shading normal may send a direction to the wrong side of the geometry: end it.
        if ((dot(wi_world, sh.ng) > 0.0f) != (bs.wi.z > 0.0f)) break;
        beta *= bs.weight;
        if (bs.is_transmission) eta_scale *= bs.eta * bs.eta;
        prev_delta = bs.is_delta;
        prev_pdf = bs.pdf;
        prev_p = sh.p;

        // Russian roulette (pbrt-v4 rule): from the second scattering event on, survive with
        // max(beta) (times eta_scale).
        float rr_beta = max_component(beta) * eta_scale;
        if (!(max_component(beta) > 0.0f)) break;
        if (rr_beta < 1.0f && depth > 1) {
            float q = fmax(0.0f, 1.0f - rr_beta);
            if (rng_next(rng) < q) break;
            beta /= 1.0f - q;
        }

        ray.o = surface_offset_origin(sh.p, sh.ng, wi_world);
        ray.d = wi_world;
        ray.has_differentials = false;  // from here the footprint follows the ray cone
        ray.cone_width += ray.cone_spread * h.t;
    }
    return L;
}

#endif
