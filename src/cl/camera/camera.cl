// pbrt-v4 perspective camera: fov spans the shorter image axis, raster y runs down, thin lens.
// Rays carry differentials for one pixel step in x and y (the glint footprint needs them).
#ifndef KETTLE_CAMERA_CL
#define KETTLE_CAMERA_CL

#include "shared/types.h"
#include "common/math.cl"

// Footprints: camera rays carry differentials (the exact pixel footprint at the first hit).
// Past the first bounce kettle's rule is a ray cone (Akenine-Moller et al. 2019, without the
// curvature term): the footprint's width grows by `cone_spread` (the pixel's angle) per unit of
// distance travelled, whatever the surfaces in between did. A glint hit seen in a mirror or
// through glass thus gets the footprint a camera ray would have at the same path length.
typedef struct {
    float3 o, d;
    float3 ox, dx;  // the ray one pixel to the right
    float3 oy, dy;  // the ray one pixel down
    bool has_differentials;
    float cone_width;   // footprint width at o
    float cone_spread;  // growth of the width per unit distance (radians)
    float2 film_offset; // a camera ray's offset from its pixel's centre (pixels), for footprints
                        // centred on the pixel (GLINT_FOOTPRINT_PIXEL)
} Ray;

static inline float2 sample_concentric_disk(float2 u) {
    float2 p = 2.0f * u - 1.0f;
    if (p.x == 0.0f && p.y == 0.0f) return (float2)(0.0f, 0.0f);
    float r, turns;  // the angle theta = 2 pi turns
    if (fabs(p.x) > fabs(p.y)) { r = p.x; turns = 0.125f * (p.y / p.x); }
    else { r = p.y; turns = 0.25f - 0.125f * (p.x / p.y); }
    return r * unit_circle(turns);
}

// One camera-space ray through raster position (rx, ry) from lens point `lens`.
static inline void camera_ray_camera_space(__global const RenderParams* p, float rx, float ry,
                                    float2 lens, float3* o, float3* d) {
    float sx = -p->screen_x + 2.0f * p->screen_x * (rx / (float)p->width);
    float sy = p->screen_y - 2.0f * p->screen_y * (ry / (float)p->height);
    float3 dir = (float3)(sx, sy, 1.0f);
    float3 origin = (float3)(0.0f, 0.0f, 0.0f);
    if (p->lens_radius > 0.0f) {
        float3 focus = dir * p->focal_distance;  // dir.z == 1: the focal plane is z = focal_distance
        origin = (float3)(lens.x, lens.y, 0.0f);
        dir = focus - origin;
    }
    *o = origin;
    *d = normalize(dir);
}

static inline float3 camera_to_world_dir(__global const RenderParams* p, float3 v) {
    return p->camera_right.xyz * v.x + p->camera_up.xyz * v.y + p->camera_forward.xyz * v.z;
}

// The camera ray through raster position pixel_centre + film_offset.
static inline Ray camera_generate_ray(__global const RenderParams* p, float2 pixel_centre, float2 film_offset,
                                      float2 u_lens) {
    float rx = pixel_centre.x + film_offset.x, ry = pixel_centre.y + film_offset.y;
    float2 lens = p->lens_radius * sample_concentric_disk(u_lens);
    float3 o, d, ox, dx, oy, dy;
    camera_ray_camera_space(p, rx, ry, lens, &o, &d);
    camera_ray_camera_space(p, rx + 1.0f, ry, lens, &ox, &dx);
    camera_ray_camera_space(p, rx, ry + 1.0f, lens, &oy, &dy);
    Ray r;
    r.o = p->camera_origin.xyz + camera_to_world_dir(p, o);
    r.d = camera_to_world_dir(p, d);
    r.ox = p->camera_origin.xyz + camera_to_world_dir(p, ox);
    r.dx = camera_to_world_dir(p, dx);
    r.oy = p->camera_origin.xyz + camera_to_world_dir(p, oy);
    r.dy = camera_to_world_dir(p, dy);
    r.has_differentials = true;
    r.cone_width = 0.0f;  // pinhole; a lens's own blur is not a footprint the glints should filter
    r.cone_spread = 2.0f * p->screen_y / (float)p->height;  // one pixel at z = 1
    r.film_offset = film_offset;
    return r;
}

#endif
