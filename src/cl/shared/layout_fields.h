// The struct members whose offsets the layout probe compares between host and device. One list,
// expanded by the probe kernel (kernels/probe_layout.cl) and by the host (src/host/cl/layout.cpp).
#ifndef KETTLE_SHARED_LAYOUT_FIELDS_H
#define KETTLE_SHARED_LAYOUT_FIELDS_H

#define KETTLE_LAYOUT_FIELDS(SIZE, OFFSET)                                                       \
    SIZE(BvhNode) OFFSET(BvhNode, hi_x) OFFSET(BvhNode, lo_z) OFFSET(BvhNode, child)              \
    OFFSET(BvhNode, count)                                                                       \
    SIZE(Triangle) OFFSET(Triangle, v1) OFFSET(Triangle, v2)                                     \
    SIZE(TriangleInfo) OFFSET(TriangleInfo, i1) OFFSET(TriangleInfo, material)                   \
    SIZE(Vertex) OFFSET(Vertex, uv)                                                              \
    SIZE(Material) OFFSET(Material, eta) OFFSET(Material, k) OFFSET(Material, alpha_x)           \
    OFFSET(Material, alpha_y) OFFSET(Material, type) OFFSET(Material, normal_map)                \
    OFFSET(Material, glint_map) OFFSET(Material, sigma_r)                                        \
    SIZE(GlintMap) OFFSET(GlintMap, level_count) OFFSET(GlintMap, level_offset)                  \
    OFFSET(GlintMap, level_width) OFFSET(GlintMap, level_height)                                 \
    SIZE(Light) OFFSET(Light, emission) OFFSET(Light, p1) OFFSET(Light, p2) OFFSET(Light, type)  \
    OFFSET(Light, select_pdf) OFFSET(Light, area)                                                \
    SIZE(Medium) OFFSET(Medium, sigma_s) OFFSET(Medium, grid_from_world) OFFSET(Medium, grid_lo)  \
    OFFSET(Medium, grid_hi) OFFSET(Medium, type) OFFSET(Medium, g) OFFSET(Medium, majorant)      \
    OFFSET(Medium, density_offset) OFFSET(Medium, nz) OFFSET(Medium, majorant_offset)           \
    OFFSET(Medium, mz) OFFSET(Medium, cell_size)                                                \
    SIZE(TextureInfo) OFFSET(TextureInfo, width) OFFSET(TextureInfo, uscale)                     \
    OFFSET(TextureInfo, vdelta)                                                                  \
    SIZE(RenderParams) OFFSET(RenderParams, camera_right) OFFSET(RenderParams, env_radiance)     \
    OFFSET(RenderParams, screen_x) OFFSET(RenderParams, width) OFFSET(RenderParams, seed)        \
    OFFSET(RenderParams, sample_begin) OFFSET(RenderParams, env_light_index)                     \
    OFFSET(RenderParams, filter_type) OFFSET(RenderParams, filter_sigma)                         \
    OFFSET(RenderParams, env_light_from_world) OFFSET(RenderParams, env_world_from_light)        \
    OFFSET(RenderParams, env_width)                                                              \
    OFFSET(RenderParams, env_mapping) OFFSET(RenderParams, mis_mode)                             \
    OFFSET(RenderParams, pixel_begin)                                                            \
    OFFSET(RenderParams, filter_cdf_x) OFFSET(RenderParams, filter_cdf_y)                        \
    OFFSET(RenderParams, filter_integral_x) OFFSET(RenderParams, filter_integral_y)              \
    OFFSET(RenderParams, glint_footprint_scale) OFFSET(RenderParams, glint_footprint_mode)       \
    OFFSET(RenderParams, camera_medium) OFFSET(RenderParams, medium_count)                       \
    OFFSET(RenderParams, media_sampling) OFFSET(RenderParams, march_step)                        \
    OFFSET(RenderParams, rr_depth) OFFSET(RenderParams, sampler)                                 \
    OFFSET(RenderParams, transmittance) OFFSET(RenderParams, glint_pixel_var_y)                  \
    OFFSET(RenderParams, emitter_count)                                                          \
    SIZE(RayRecord) OFFSET(RayRecord, direction)                                                 \
    SIZE(HitRecord) OFFSET(HitRecord, prim) OFFSET(HitRecord, b2)

#endif
