// Host <-> device struct layouts: the only place they are defined. Members are 4-byte scalars and
// 16-byte vectors only (never float3, bool, size_t or pointers), with explicit padding, so OpenCL C
// and C++ agree; host static_asserts (src/host/cl/layout.cpp) and the probe kernel
// (kernels/probe_layout.cl) check it on every device.
#ifndef KETTLE_SHARED_TYPES_H
#define KETTLE_SHARED_TYPES_H

#include "shared/compat.h"

#ifndef KETTLE_DEVICE
namespace kettle::dev {
#endif

// Four-child BVH node: the children's boxes in SoA lanes, so one float4 operation tests all four
// (explicit vectors are what PoCL turns into SIMD; a GPU runs them as four scalar lanes).
// Lane i: child[i] >= 0 and count[i] == 0: inner node index; count[i] > 0: the first of
// count[i] triangles in BVH order; child[i] < 0: empty slot. 128 bytes.
#define BVH_WIDTH 4
// Levels of inner nodes on any root-to-leaf path, root included: the builder refuses deeper trees
// (accel/bvh_builder.cpp). The traversal pushes at most BVH_WIDTH - 1 nodes per level, so its
// stack of BVH_STACK_SIZE entries cannot overflow.
#define BVH_MAX_DEPTH 42
#define BVH_STACK_SIZE ((BVH_WIDTH - 1) * BVH_MAX_DEPTH)
typedef struct {
    float4 lo_x, hi_x;
    float4 lo_y, hi_y;
    float4 lo_z, hi_z;
    int4 child;
    int4 count;
} BvhNode;

// Triangle vertices in world space, in BVH order, for intersection only (48 bytes).
typedef struct {
    float4 v0, v1, v2;
} Triangle;

// What shading needs about a triangle, in BVH order: vertex indices and material.
typedef struct {
    uint i0, i1, i2;
    uint material;
} TriangleInfo;

// Per-vertex shading data. has_normal/has_uv are per mesh but stored per vertex to keep the
// kernel free of a mesh table: normal.w = 1 if the normal is real, uv.z = 1 if uv is real.
typedef struct {
    float4 normal;  // xyz unit shading normal, w: 1 = given, 0 = use the geometric normal
    float4 uv;      // xy texture coordinates, z: 1 = given, 0 = pbrt's per-triangle default
} Vertex;

#define MATERIAL_DIFFUSE 0u
#define MATERIAL_CONDUCTOR 1u
#define MATERIAL_DIELECTRIC 2u
#define MATERIAL_INTERFACE 3u  // no scattering: the ray passes through unchanged
#define MATERIAL_GLINT 4u      // conductor whose NDF is the P-NDF of a normal map (glints/)

typedef struct {
    float4 reflectance;  // diffuse albedo (rgb)
    float4 eta;          // conductor: real part of the complex IOR (rgb); dielectric: eta.x is
                         // the IOR inside / outside (the side the geometric normal points to)
    float4 k;            // conductor: imaginary part (rgb)
    float alpha_x;       // GGX alpha along dp/du
    float alpha_y;       // GGX alpha along dp/dv
    uint type;           // MATERIAL_*
    int reflectance_texture;  // diffuse: index of an image texture replacing reflectance, or -1
    int normal_map;      // diffuse, conductor: texture of tangent-space normals (xyz, not rgb)
                         // that replaces the shading normal (pbrt-v4's "normalmap"), or -1
    int glint_map;       // glint: index into glint_maps
    float sigma_r;       // glint: intrinsic roughness (std. dev. on the projected disk)
    uint pad0;
} Material;

// A glint normal map as Gaussian position-normal elements (Yan et al. 2016), one per texel, and
// the min/max pyramid the query prunes with (host: glints/glint_map.cpp; device: glints/).
// Texel space: (U, V) = (u * width, v * height); element (x, y) sits at (x + 0.5, y + 0.5) with
// y counted UP from the bottom row of the image. Elements are stored in that (y up) order.
#define GLINT_LEAF_SIZE 4      // texels per side of a level-0 pyramid block (= the float4 row of glint_ndf.cl)
#define GLINT_MAX_LEVELS 16
// Element spatial std. dev. in texels. Not the paper's FWHM = 1 texel (0.4247): the lattice's
// normalisation ripple sum_i N(u; u_i, sigma_h^2) = 1 +- 2 exp(-2 pi^2 sigma_h^2) per axis is 5.7%
// there, and in the glint regime (sigma_r < |J| x 1 texel) each s sees the ripple at one point
// (no footprint averages it out): D then ripples by +-11%. At 0.7 texel it is +-1.3e-4 per axis.
#define GLINT_SIGMA_H 0.7f
// Truncation of the Gaussians, in standard deviations. GLINT_WINDOW_SIGMAS: the query window
// (elements whose spatial weight is below exp(-25/2) = 3.7e-6 of the peak are left out).
// GLINT_PRUNE_SIGMAS: the elements' normal bounds (spatial reach) and the normal-space test
// against s (sigma_r); a pruned element's term is below exp(-18) = 1.5e-8 of its peak
// w_i / (2 pi sqrt(det C_i)), so the pruned sum is the full one less at most 1.5e-8 E /
// (2 pi sigma_r^2) (tests/glint_test.cpp, PrunedEqualsUnpruned).
#define GLINT_WINDOW_SIGMAS 5.0f
#define GLINT_PRUNE_SIGMAS 6.0f
// Footprints (texels): GLINT_FOOTPRINT_MIN_SIGMA^2 I is added to every footprint (it damps the
// element lattice's normalisation ripple to < 1e-3, glints.md); the largest standard deviation is
// capped at GLINT_FOOTPRINT_MAX_SIGMA so a query's cost stays bounded (glints/footprint.cl).
#define GLINT_FOOTPRINT_MIN_SIGMA 0.5f
#define GLINT_FOOTPRINT_MAX_SIGMA 16.0f
typedef struct {
    uint element_offset;  // first element in glint_normals / glint_jacobians
    uint width, height;   // texels
    uint level_count;     // pyramid levels: 0 = GLINT_LEAF_SIZE^2 blocks, the last is 1 x 1
    uint level_offset[GLINT_MAX_LEVELS];  // first node of each level in glint_bounds
    uint level_width[GLINT_MAX_LEVELS];   // nodes per row and column of each level
    uint level_height[GLINT_MAX_LEVELS];
} GlintMap;

// A participating medium (media/): sigma_t(x) = density(x) (sigma_a + sigma_s), per unit
// length in world space. Homogeneous: density 1 everywhere. Grid: density trilinear between
// samples at integer grid coordinates (i, j, k), 0 beyond them; a ray sees it only inside the box
// [grid_lo, grid_hi] of grid coordinates. Triangles name the media on their two sides in
// tri_medium (MEDIUM_PACK).
#define MEDIUM_HOMOGENEOUS 0u
#define MEDIUM_GRID 1u
#define MEDIUM_NONE 0xffffu  // vacuum
// tri_medium: the medium behind the geometric normal (inside) in the low 16 bits, the one it
// points into (outside) in the high 16 bits.
#define MEDIUM_PACK(inside, outside) ((uint)(inside) | ((uint)(outside) << 16))
typedef struct {
    float4 sigma_a;   // rgb, the scene's scale applied
    float4 sigma_s;
    float4 grid_from_world[3];  // grid: rows of the affine map from world to grid coordinates
    float4 grid_lo;   // grid: xyz the box, in grid coordinates
    float4 grid_hi;
    uint type;        // MEDIUM_*
    float g;          // Henyey-Greenstein asymmetry
    float majorant;   // an upper bound of max(sigma_t) over the medium (delta tracking)
    uint density_offset;  // grid: first sample in medium_density
    uint nx, ny, nz;  // grid: samples per axis, x fastest
    uint majorant_offset;  // grid with mx > 0: its majorant cells in medium_density, x fastest:
                           // cell (i, j, k) bounds sigma_t over grid coordinates
                           // grid_lo + [i, i + 1) x [j, j + 1) x [k, k + 1) times cell_size
    uint mx, my, mz;  // majorant cells per axis (0: one cell, `majorant`, over the whole box)
    float cell_size;  // grid units per majorant cell (MEDIUM_MAJORANT_CELL)
    uint pad0, pad1, pad2, pad3;
} Medium;
// Voxels per side of a majorant cell: fine enough to skip a plume's empty space, coarse enough
// that a walk crosses few cells.
#define MEDIUM_MAJORANT_CELL 4.0f
// The probability that a direction from a medium collision is aimed at a point light rather than
// phase sampled (media/aim.cl; here for the tests).
#define MEDIA_AIM_PROB 0.75f

#define LIGHT_POINT 0u
#define LIGHT_DISTANT 1u
#define LIGHT_INFINITE 2u   // constant radiance, plus the environment image when there is one
#define LIGHT_TRIANGLE 3u   // one emitting triangle of an area light

typedef struct {
    float4 position;   // point: world position; distant: unit direction toward the light;
                       // triangle: vertex p0
    float4 emission;   // point: intensity; distant/infinite/triangle: radiance (rgb)
    float4 p1, p2;     // triangle: the other vertices (emits on the side of (p1-p0) x (p2-p0))
    uint type;         // LIGHT_*
    uint two_sided;    // triangle: emits on both sides
    float select_pdf;  // probability that light selection picks this light (render/scene_arrays.cpp)
    float area;        // triangle: its area
} Light;

// Image texture descriptor; texels are float4 (linear rgb) in one shared array.
typedef struct {
    uint offset;       // first texel in the texel array
    uint width, height;
    uint pad0;
    float uscale, vscale, udelta, vdelta;  // uv' = uv * scale + delta; looked up at (u', 1 - v')
} TextureInfo;

#define ENV_MAPPING_EQUAL_AREA 0u  // pbrt-v4's square equal-area octahedral map
#define ENV_MAPPING_LATLONG 1u     // 2:1 latitude-longitude, +z up (kettle extension)

#define FILTER_BOX 0u
#define FILTER_GAUSSIAN 1u
// Bins of the tabulated 1D filter distribution used to importance-sample the pixel filter.
#define FILTER_TABLE_SIZE 64

// Everything a render launch needs besides the scene arrays (one buffer, not kernel arguments).
typedef struct {
    float4 camera_origin;   // world
    float4 camera_right;    // world unit vectors of pbrt's camera axes
    float4 camera_up;
    float4 camera_forward;
    float4 env_radiance;    // sum of constant infinite lights (rgb)

    float screen_x;         // half-extent of the image plane at z = 1 (tan(fov/2) * aspect)
    float screen_y;
    float lens_radius;
    float focal_distance;

    uint width;
    uint height;
    uint max_depth;         // scattering events (pbrt-v4 maxdepth)
    uint seed;

    uint sample_begin;      // index of the first sample this launch takes per pixel
    uint sample_count;      // samples per pixel in this launch
    uint light_count;
    uint env_light_index;   // index of the infinite light in the light list, or ~0u

    uint filter_type;       // FILTER_*
    float filter_radius_x;
    float filter_radius_y;
    float filter_sigma;

    // Environment image of the infinite light (env_width == 0: constant only). Directions are
    // taken to the map's frame by the rows of env_light_from_world. The distribution arrays
    // (see light/environment.cl) follow the texels in the env buffers.
    float4 env_light_from_world[3];  // rows of the linear part of the map's inverse transform
    float4 env_world_from_light[3];  // columns of its inverse (rotations and uniform scales)
    uint env_width;
    uint env_height;
    uint env_mapping;       // ENV_MAPPING_*
    uint mis_mode;          // MIS_* (testing and charts: which techniques reach the lights)

    // Gaussian filter: cdf over [-radius, radius] per axis, FILTER_TABLE_SIZE + 1 entries each,
    // and the integral of the 1D filter (to turn bin probabilities into a pdf).
    float filter_cdf_x[FILTER_TABLE_SIZE + 1];
    float filter_cdf_y[FILTER_TABLE_SIZE + 1];
    float filter_integral_x;
    float filter_integral_y;
    uint pixel_begin;       // this launch covers pixels [pixel_begin, pixel_end)
    uint pixel_end;
    float glint_footprint_scale;  // footprint covariance per pixel-differential outer product
                                  // (1 / (12 spp): a sub-pixel box's variance, glints/footprint.cl)
    uint glint_footprint_mode;    // GLINT_FOOTPRINT_*
    uint camera_medium;           // the medium the camera sits in, or MEDIUM_NONE
    uint medium_count;            // 0: no media (the integrator skips every medium step)
    uint media_sampling;          // MEDIA_SAMPLING_*: which techniques reach lights from media
    float march_step;             // MEDIA_SAMPLING_MARCH: the ray marcher's step, in voxels
    uint rr_depth;                // Russian roulette from the rr_depth-th scattering event on
                                  // (2: pbrt-v4's rule; 5, the default, as Mitsuba 3)
    uint sampler;                 // SAMPLER_*: how a sample's bounce dimensions are drawn
    uint transmittance;           // TRANSMITTANCE_*: how a grid's transmittance is estimated
    float glint_pixel_var_x;      // GLINT_FOOTPRINT_PIXEL: the pixel filter's variance per axis
    float glint_pixel_var_y;      // (pixels^2; a box of radius r: r^2 / 3)
    uint emitter_count;           // lights a sampled ray can hit (triangles, the infinite light): with
                                  // none, no BSDF sample's pdf is used (MIS weights at emitters only)
} RenderParams;

// Transmittance through grids (MEDIA_SAMPLING_MARCH marches whatever this says):
#define TRANSMITTANCE_RATIO 0u   // ratio tracking (pbrt-v4, Mitsuba 3): the delta baseline's
#define TRANSMITTANCE_SERIES 1u  // unbiased ray march (media/medium.cl) everywhere
#define TRANSMITTANCE_MIXED 2u   // the march on equi-angular's segments in single scattering
                                 // (maxdepth 1), ratio tracking elsewhere: mis and equiangular's

#define SAMPLER_INDEPENDENT 0u  // every dimension an independent hash (pbrt-v4 "independent")
#define SAMPLER_SOBOL 1u        // padded Owen-scrambled Sobol (0,2)-sequences, common/rng.cl

#define MEDIA_SAMPLING_DELTA 0u        // distance sampling (delta tracking) only: pbrt-v4, Mitsuba 3
#define MEDIA_SAMPLING_EQUIANGULAR 1u  // equi-angular for point and area lights (distance for the others)
#define MEDIA_SAMPLING_MIS 2u          // both, power heuristic (the default)
// The original seed's biased estimator, for charts of its bias: EQUIANGULAR's techniques with
// every transmittance of a grid by a fixed-step ray march (jittered once per ray) instead of
// ratio tracking. exp of an unbiased optical depth is biased high (Jensen).
#define MEDIA_SAMPLING_MARCH 3u

#define GLINT_FOOTPRINT_FULL 0u  // covariance from both differentials
#define GLINT_FOOTPRINT_AXES 1u  // the seed's two-axis approximation
#define GLINT_FOOTPRINT_PIXEL 2u // FULL, but at a camera ray's hit the point and distant lights
                                 // see the whole pixel filter's covariance centred on the pixel
                                 // (glints/footprint.cl)

#define MIS_BOTH 0u        // next-event estimation and BSDF sampling, power heuristic
#define MIS_LIGHT_ONLY 1u  // lights only through next-event estimation
#define MIS_BSDF_ONLY 2u   // lights only when BSDF sampling hits them (delta lights still by NEE)

// Ray in/out records for the traversal test and benchmark kernels.
typedef struct {
    float4 origin;     // w = tmin
    float4 direction;  // w = tmax
} RayRecord;

typedef struct {
    float t;       // hit distance, or INFINITY on a miss
    uint prim;     // triangle in BVH order, or ~0u on a miss
    float b1, b2;  // barycentrics of v1 and v2
} HitRecord;

#ifndef KETTLE_DEVICE
}  // namespace kettle::dev
#endif

#endif
