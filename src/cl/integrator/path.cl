// Unidirectional path tracer: next-event estimation at every non-delta vertex, BSDF sampling to
// continue, MIS (power heuristic) between the two wherever both can reach a light (infinite
// lights), Russian roulette. maxdepth counts scattering events as in pbrt-v4.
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

typedef struct {
    __global const RenderParams* params;
    __global const BvhNode* nodes;
    __global const Triangle* tris;
    __global const TriangleInfo* infos;
    __global const Vertex* verts;
    __global const Material* materials;
    __global const Light* lights;
} SceneView;

inline bool scene_occluded(const SceneView* sc, float3 o, float3 d, float dist, uint* rays) {
    *rays += 1u;
    float tmax = isfinite(dist) ? dist * (1.0f - 1e-4f) : INFINITY;
    Hit h = bvh_traverse(sc->nodes, sc->tris, o, d, 0.0f, tmax, true);
    return h.prim != ~0u;
}

// *rays counts every ray traced (closest hit and shadow), for the rays/s figure.
inline float3 path_trace(const SceneView* sc, Ray ray, Rng* rng, uint* rays) {
    __global const RenderParams* prm = sc->params;
    float3 L = (float3)(0.0f);
    float3 beta = (float3)(1.0f);
    bool prev_delta = true;  // the camera ray counts as a delta "bounce": no MIS for what it sees
    float prev_pdf = 0.0f;
    float light_select_pdf = prm->light_count > 0 ? 1.0f / (float)prm->light_count : 0.0f;

    for (uint depth = 0;; ++depth) {
        rng_start_bounce(rng, depth);
        Hit h = bvh_traverse(sc->nodes, sc->tris, ray.o, ray.d, 0.0f, INFINITY, false);
        *rays += 1u;
        if (h.prim == ~0u) {
            if (prm->env_light_index != ~0u) {
                float w = prev_delta ? 1.0f
                                     : power_heuristic(prev_pdf, light_select_pdf * light_infinite_pdf());
                L += beta * prm->env_radiance.xyz * w;
            }
            break;
        }
        if (depth == prm->max_depth) break;

        SurfaceHit sh = surface_from_hit(sc->tris, sc->infos, sc->verts, h, &ray);
        __global const Material* m = &sc->materials[sh.material];
        float3 wo_world = -ray.d;
        // Face the frame toward wo: every BSDF responds from both sides.
        if (dot(wo_world, sh.ng) < 0.0f) { sh.ng = -sh.ng; sh.ns = -sh.ns; }
        if (dot(wo_world, sh.ns) <= 0.0f) sh.ns = sh.ng;  // shading normal turned away: use ng
        Frame frame = frame_from_normal_tangent(sh.ns, sh.dpdu);
        float3 wo = frame_to_local(frame, wo_world);

        // Next-event estimation: one light, chosen uniformly.
        float u_select = rng_next(rng);
        float2 u_light = rng_next2(rng);
        if (prm->light_count > 0 && !bsdf_is_delta(m)) {
            uint li = min((uint)(u_select * (float)prm->light_count), prm->light_count - 1u);
            LightSample ls;
            if (light_sample(&sc->lights[li], sh.p, u_light, &ls) && max_component(ls.radiance) > 0.0f) {
                float3 wi = frame_to_local(frame, ls.wi);
                float bsdf_pdf;
                float3 f = bsdf_eval(m, wo, wi, &bsdf_pdf);
                // Light arriving from below the geometric surface cannot reach the shaded side.
                if (max_component(f) > 0.0f && dot(ls.wi, sh.ng) > 0.0f) {
                    float3 o = surface_offset_origin(sh.p, sh.ng, ls.wi);
                    if (!scene_occluded(sc, o, ls.wi, ls.distance, rays)) {
                        float pdf = light_select_pdf * ls.pdf;
                        float w = ls.is_delta ? 1.0f : power_heuristic(pdf, bsdf_pdf);
                        L += beta * f * fabs(wi.z) * ls.radiance * (w / pdf);
                    }
                }
            }
        }

        // Continue by sampling the BSDF.
        BsdfSample bs;
        if (!bsdf_sample(m, wo, rng_next2(rng), &bs)) break;
        float3 wi_world = frame_to_world(frame, bs.wi);
        if (dot(wi_world, sh.ng) <= 0.0f) break;  // shading normal sent it into the surface
        beta *= bs.weight;
        prev_delta = bs.is_delta;
        prev_pdf = bs.pdf;

        // Russian roulette (pbrt-v4 rule): once past the second bounce, survive with max(beta).
        float beta_max = max_component(beta);
        if (!(beta_max > 0.0f)) break;
        if (beta_max < 1.0f && depth > 1) {
            float q = fmax(0.0f, 1.0f - beta_max);
            if (rng_next(rng) < q) break;
            beta /= 1.0f - q;
        }

        ray.o = surface_offset_origin(sh.p, sh.ng, wi_world);
        ray.d = wi_world;
        ray.has_differentials = false;  // secondary footprints: decided with the glint issue
    }
    return L;
}

#endif
