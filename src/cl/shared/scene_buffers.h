// The scene's read-only device buffers: one list, in kernel argument order (after the params
// buffer, before the film buffers), expanded on the device into the kernel parameter list, the
// SceneView fields and their initialisation and light_set_make's parameters
// (integrator/path.cl), and on the host into the Renderer's buffers, their upload from
// SceneArrays, the kernel arguments and the memory check (src/host/render/renderer.cpp).
//
// X(type, name, arrays, group):
//   type    element type, as OpenCL C spells it (the host checks SceneArrays' vector holds it)
//   name    the kernel parameter, SceneView field and host SceneBuffers member
//   arrays  the SceneArrays member the host uploads (src/host/render/scene_arrays.h)
//   group   GEOMETRY, MATERIALS, TEXTURES, GLINTS, MEDIA: a SceneView field; LIGHTS: goes into the SceneView's
//           LightSet through light_set_make instead. The host's memory report sums by group.
#ifndef KETTLE_SHARED_SCENE_BUFFERS_H
#define KETTLE_SHARED_SCENE_BUFFERS_H

#include "shared/compat.h"

#define KETTLE_SCENE_BUFFERS(X)                                                             \
    X(BvhNode, nodes, nodes, GEOMETRY)                                                      \
    X(Triangle, tris, triangles, GEOMETRY)                                                  \
    X(TriangleInfo, infos, infos, GEOMETRY)                                                 \
    X(Vertex, verts, vertices, GEOMETRY)                                                    \
    X(Material, materials, materials, MATERIALS)                                            \
    X(int, tri_light, triangleLight, GEOMETRY) /* BVH order: the triangle's light, or -1 */ \
    X(Light, lights, lights, LIGHTS)                                                        \
    X(float, light_cdf, lightCdf, LIGHTS)                                                   \
    X(float4, env_texels, environment.texels, LIGHTS)                                       \
    X(float, env_dist, environment.distribution, LIGHTS)                                    \
    X(TextureInfo, textures, textures, TEXTURES)                                            \
    X(float4, texels, texels, TEXTURES)                                                     \
    X(GlintMap, glint_maps, glints.maps, GLINTS)                                            \
    X(float2, glint_normals, glints.normals, GLINTS)                                        \
    X(float4, glint_jacobians, glints.jacobians, GLINTS)                                    \
    X(float4, glint_bounds, glints.bounds, GLINTS)                                          \
    X(uint, tri_medium, triangleMedium, GEOMETRY) /* BVH order: MEDIUM_PACK(inside, outside) */ \
    X(Medium, media, media, MEDIA)                                                          \
    X(float, medium_density, mediumDensity, MEDIA)

// KETTLE_SCENE_IN_VIEW_<group>(...): its arguments for the groups kept as SceneView fields,
// nothing for the others; KETTLE_SCENE_IN_LIGHTS_<group>(...) the other way round.
#define KETTLE_SCENE_IN_VIEW_GEOMETRY(...) __VA_ARGS__
#define KETTLE_SCENE_IN_VIEW_MATERIALS(...) __VA_ARGS__
#define KETTLE_SCENE_IN_VIEW_TEXTURES(...) __VA_ARGS__
#define KETTLE_SCENE_IN_VIEW_GLINTS(...) __VA_ARGS__
#define KETTLE_SCENE_IN_VIEW_MEDIA(...) __VA_ARGS__
#define KETTLE_SCENE_IN_VIEW_LIGHTS(...)
#define KETTLE_SCENE_IN_LIGHTS_GEOMETRY(...)
#define KETTLE_SCENE_IN_LIGHTS_MATERIALS(...)
#define KETTLE_SCENE_IN_LIGHTS_TEXTURES(...)
#define KETTLE_SCENE_IN_LIGHTS_GLINTS(...)
#define KETTLE_SCENE_IN_LIGHTS_MEDIA(...)
#define KETTLE_SCENE_IN_LIGHTS_LIGHTS(...) __VA_ARGS__

#ifdef KETTLE_DEVICE
// `, __global const type* name` for every buffer: follows the params parameter,
// f(__global const RenderParams* params KETTLE_SCENE_BUFFER_PARAMS, ...).
#define KETTLE_SCENE_BUFFER_PARAM(type, name, arrays, group) , __global const type* name
#define KETTLE_SCENE_BUFFER_PARAMS KETTLE_SCENE_BUFFERS(KETTLE_SCENE_BUFFER_PARAM)
// `, name` for every buffer: the arguments matching KETTLE_SCENE_BUFFER_PARAMS.
#define KETTLE_SCENE_BUFFER_ARG(type, name, arrays, group) , name
#define KETTLE_SCENE_BUFFER_ARGS KETTLE_SCENE_BUFFERS(KETTLE_SCENE_BUFFER_ARG)

// The same two for the LIGHTS group only (light_set_make).
#define KETTLE_SCENE_LIGHT_PARAM(type, name, arrays, group) \
    KETTLE_SCENE_IN_LIGHTS_##group(, __global const type* name)
#define KETTLE_SCENE_LIGHT_PARAMS KETTLE_SCENE_BUFFERS(KETTLE_SCENE_LIGHT_PARAM)
#define KETTLE_SCENE_LIGHT_ARG(type, name, arrays, group) KETTLE_SCENE_IN_LIGHTS_##group(, name)
#define KETTLE_SCENE_LIGHT_ARGS KETTLE_SCENE_BUFFERS(KETTLE_SCENE_LIGHT_ARG)
#endif

#endif
