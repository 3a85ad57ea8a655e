# Bakes the steam plume in data/volumes/ with Blender's Mantaflow smoke solver (Blender 3.4, run
# headless by scripts/make-plume.sh). Everything here is fixed (no random seeds are used, the
# emitter's variation is a procedural clouds texture), so a rerun bakes the same simulation.
#
#   blender -b --factory-startup --python-exit-code 1 -P bake_plume.py -- CACHE_DIR FRAME_END
#
# Units are Blender units (metres). Domain: x, y in [-0.5, 0.5], z in [0, 2]. Emitter (the tea
# surface): a disk of radius 0.3 centred on the z axis, z in [0.03125, 0.09375] (2 cells thick).
import sys

import bpy

args = sys.argv[sys.argv.index("--") + 1:]
cache_dir, frame_end = args[0], int(args[1])

bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.frame_start, scene.frame_end = 1, frame_end
scene.render.fps = 24

# --- Domain: 1 x 1 x 2, 64 cells on the long (z) axis, so 32 x 32 x 64 cells of 1/32 unit -----
bpy.ops.mesh.primitive_cube_add(size=1.0, location=(0.0, 0.0, 1.0))
domain = bpy.context.object
domain.name = "SteamDomain"
domain.scale = (1.0, 1.0, 2.0)
# Applied, so the domain object carries no scale: the cache's voxel size is then plainly 1/32.
bpy.ops.object.transform_apply(location=False, rotation=False, scale=True)
ds = domain.modifiers.new("Fluid", 'FLUID')
ds.fluid_type = 'DOMAIN'
ds = ds.domain_settings
ds.domain_type = 'GAS'
ds.resolution_max = 64
ds.use_adaptive_domain = False   # the grid box stays the whole domain
ds.use_noise = False             # no high-res wavelet pass: the base grid is what is saved
ds.vorticity = 0.15              # vorticity confinement: keeps the small curls the grid would smear
ds.alpha = 0.0                   # steam rises because it is hot, not because it is dense: ...
ds.beta = 1.2                    # ... buoyancy from temperature only
# Steam evaporates as it mixes with dry air: dissolve slowly (logarithmic fade), so the plume thins
# out towards the top instead of piling up against the lid.
ds.use_dissolve_smoke = True
ds.use_dissolve_smoke_log = True
ds.dissolve_speed = 40
ds.cache_type = 'ALL'
ds.cache_directory = cache_dir
ds.cache_frame_start, ds.cache_frame_end = 1, frame_end
ds.cache_data_format = 'OPENVDB'
ds.openvdb_cache_compress_type = 'BLOSC'
ds.openvdb_data_depth = '32'     # full float: the committed values are exactly what was simulated

# --- Emitter: the tea surface, a disk 0.6 of the domain width across, at the bottom ------------
bpy.ops.mesh.primitive_cylinder_add(vertices=64, radius=0.3, depth=0.0625, location=(0.0, 0.0, 0.0625))
tea = bpy.context.object
tea.name = "TeaSurface"
fs = tea.modifiers.new("Fluid", 'FLUID')
fs.fluid_type = 'FLOW'
fs = fs.flow_settings
fs.flow_type = 'SMOKE'
fs.flow_behavior = 'INFLOW'
fs.flow_source = 'MESH'
fs.volume_density = 1.0          # emit from the whole disk volume, not just near its surface
fs.surface_distance = 1.0
fs.density = 1.0
fs.temperature = 1.0
fs.use_initial_velocity = True
fs.velocity_coord = (0.0, 0.0, 0.4)  # a gentle upward push; heat does the rest
# A patchy emission (a clouds texture, deterministic) breaks the disk's symmetry so the plume curls.
tex = bpy.data.textures.new("TeaPatches", 'CLOUDS')
tex.noise_scale = 0.25
fs.use_texture = True
fs.noise_texture = tex
fs.texture_map_type = 'AUTO'

# --- Bake (the operator runs synchronously in background mode) ---------------------------------
# Debian 12's Blender 3.4.1 (built with Python 3.11) fails the first evaluation after a flow turns on
# the heat or initial-velocity grids ("'NoneType' object has no attribute 'getDataPointer'"); the
# next evaluation allocates them (the baked files do hold a non-empty "temperature" grid). So
# evaluate once and accept that failure. Left uncaught it would also make Mantaflow abort at exit.
try:
    bpy.context.view_layer.update()
except Exception as e:  # Blender raises it as a SystemError from ViewLayer.update()
    print("bake_plume: first evaluation failed as expected on this Blender:", e, flush=True)
bpy.context.view_layer.update()
with bpy.context.temp_override(scene=scene, object=domain, active_object=domain):
    if bpy.ops.fluid.bake_all() != {'FINISHED'}:
        raise RuntimeError("fluid bake failed")

print("bake_plume: baked frames 1 to", frame_end, "into", cache_dir, flush=True)
