// The scene as the integrator sees it (SceneView) and what a shadow ray sees of it: blocked or
// not, and the media's transmittance on its way.
#ifndef KETTLE_INTEGRATOR_SCENE_VIEW_CL
#define KETTLE_INTEGRATOR_SCENE_VIEW_CL

#include "shared/types.h"
#include "shared/scene_buffers.h"
#include "common/math.cl"
#include "common/rng.cl"
#include "accel/bvh.cl"
#include "geometry/surface.cl"
#include "light/lights.cl"
#include "glints/glint_ndf.cl"
#include "media/medium.cl"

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

// The transmittance of medium m over [ta, tb] of the ray as the render's technique estimates it:
// the biased ray marcher of MEDIA_SAMPLING_MARCH, else params->transmittance's unbiased one
// (`equiangular`: for equi-angular sampling's segments, which TRANSMITTANCE_MIXED marches in
// single scattering, where equi-angular's estimate is the image; under multiple scattering, where
// the higher orders hold most of the noise, it ratio tracks them too: on the plume with a light
// inside at maxdepth 8 that took mis from 1.26 s to 0.66 s at 64 spp for 1.4x the relMSE, 1.37x
// to 1.03x delta tracking's relMSE x time; marching only the camera's segments gained no relMSE
// for 1.13 s).
// Unbiased estimates may be slightly negative: callers test for zero, not for positive.
static inline float3 scene_medium_transmittance(const SceneView* sc, const Medium* m, float3 o, float3 d, float ta,
                                                float tb, bool equiangular, Rng* r) {
    __global const RenderParams* p = sc->params;
    if (p->media_sampling == MEDIA_SAMPLING_MARCH)
        return medium_transmittance_marched(sc->medium_density, m, o, d, ta, tb, p->march_step, r);
    bool mixed_march = p->transmittance == TRANSMITTANCE_MIXED && equiangular && p->max_depth == 1u;
    if (p->transmittance == TRANSMITTANCE_SERIES || mixed_march)
        return medium_transmittance_series(sc->medium_density, m, o, d, ta, tb, r);
    return medium_transmittance(sc->medium_density, m, o, d, ta, tb, r);
}

// What reaches o from dist along d, per channel: 0 when something opaque is in the way, else the
// transmittance of the media the ray crosses, starting in `medium` and changing at every
// interface it passes. A scene without media takes scene_occluded's any-hit route.
static inline float3 scene_transmittance(const SceneView* sc, float3 o, float3 d, float dist, uint medium,
                                         bool equiangular, Rng* r, uint* rays) {
    if (sc->params->medium_count == 0u) return scene_occluded(sc, o, d, dist, rays) ? (float3)(0.0f) : (float3)(1.0f);
    float tmax = isfinite(dist) ? dist * (1.0f - 1e-4f) : INFINITY;
    float3 T = (float3)(1.0f);
    float tmin = 0.0f;
    for (uint k = 0; k <= PATH_MAX_PASS_THROUGH; ++k) {
        *rays += 1u;
        Hit h = bvh_traverse(sc->nodes, sc->tris, o, d, tmin, tmax, false);
        float t_end = h.prim == ~0u ? tmax : h.t;
        if (medium != MEDIUM_NONE) {
            Medium m = sc->media[medium];
            T *= scene_medium_transmittance(sc, &m, o, d, tmin, t_end, equiangular, r);
            if (all_zero3(T)) return (float3)(0.0f);
        }
        if (h.prim == ~0u) return T;
        if (sc->materials[sc->infos[h.prim].material].type != MATERIAL_INTERFACE) return (float3)(0.0f);
        float3 ns;
        float3 ng = surface_normals(sc->tris, sc->infos, sc->verts, h, &ns);
        medium = medium_toward(sc->tri_medium[h.prim], medium, d, ng);
        tmin = h.t * (1.0f + 1e-5f) + 1e-6f;  // past this interface
    }
    return (float3)(0.0f);  // a stack of interfaces too deep to follow: call it blocked
}

#endif
