"""Blender-side half of the Cycles peer (run by cycles_peer.py / error_vs_time.py, not by hand):

    blender -b --factory-startup --python-exit-code 1 -P bench/media/cycles_server.py -- SCENE.json

Builds the scene described by SCENE.json (written by cycles_peer.py: the plume or a calibration
plane, a point light, a pbrt-matched camera), then reads commands from stdin, one per line:
    render SPP SEED METHOD OUT.exr     METHOD: DISTANCE | EQUIANGULAR | MULTIPLE_IMPORTANCE
    quit
and answers each on stdout with one line `@@CYCLES {json}` holding the wall time of
bpy.ops.render.render() (the scene is synced by every render; persistent data would ignore the
new sample count and seed).
"""
import json
import math
import sys
import time

import bpy
import mathutils

args = sys.argv[sys.argv.index("--") + 1:]
desc = json.load(open(args[0]))


def reply(**kw):
    sys.stdout.write("@@CYCLES " + json.dumps(kw) + "\n")
    sys.stdout.flush()


scene = bpy.context.scene
for ob in list(bpy.data.objects):
    bpy.data.objects.remove(ob, do_unlink=True)
world = bpy.data.worlds.new("black")
world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0
scene.world = world

scene.render.engine = "CYCLES"
cy = scene.cycles
cy.device = "CPU"
cy.samples = 1
cy.use_adaptive_sampling = False
cy.use_denoising = False
cy.use_animated_seed = False
cy.seed = 0
cy.sample_clamp_direct = 0.0
cy.sample_clamp_indirect = 0.0
cy.blur_glossy = 0.0
cy.caustics_reflective = True
cy.caustics_refractive = True
# Single scattering (kettle's maxdepth 1): no bounces after the first vertex's next-event estimate.
b = desc["bounces"]
cy.max_bounces = b
cy.diffuse_bounces = b
cy.glossy_bounces = b
cy.transmission_bounces = b
cy.volume_bounces = b
cy.transparent_max_bounces = 8
cy.min_light_bounces = 0
cy.min_transparent_bounces = 0
cy.light_sampling_threshold = 0.0
cy.volume_step_rate = desc.get("volume_step_rate", 1.0)
cy.volume_max_steps = 4096
cy.pixel_filter_type = "BOX"
cy.filter_width = 1.0
scene.render.filter_size = 1.0
scene.render.threads_mode = "FIXED"
scene.render.threads = desc.get("threads", 2)
scene.render.use_persistent_data = False  # True ignores later changes of samples and seed
scene.render.resolution_x = desc["width"]
scene.render.resolution_y = desc["height"]
scene.render.resolution_percentage = 100
scene.render.film_transparent = False
scene.render.use_compositing = False
scene.render.use_sequencer = False
scene.view_settings.view_transform = "Standard"
scene.view_settings.look = "None"
scene.view_settings.exposure = 0.0
scene.view_settings.gamma = 1.0
scene.render.image_settings.file_format = "OPEN_EXR"
scene.render.image_settings.color_depth = "32"
scene.render.image_settings.exr_codec = "ZIP"
if hasattr(cy, "use_light_tree"):
    cy.use_light_tree = False

# Camera: pbrt LookAt; the fov spans the shorter image axis.
cam_data = bpy.data.cameras.new("cam")
cam_data.type = "PERSP"
cam_data.sensor_fit = "HORIZONTAL" if desc["width"] <= desc["height"] else "VERTICAL"
cam_data.angle = math.radians(desc["fov"])
cam_data.clip_start = 1e-3
cam_data.clip_end = 1e3
cam = bpy.data.objects.new("cam", cam_data)
scene.collection.objects.link(cam)
eye = mathutils.Vector(desc["eye"])
fwd = (mathutils.Vector(desc["target"]) - eye).normalized()
cam.matrix_world = mathutils.Matrix.Translation(eye) @ fwd.to_track_quat("-Z", "Y").to_matrix().to_4x4()
# to_track_quat(-Z, Y) keeps the camera's local Y as close to world +Z as possible (pbrt's up).
scene.camera = cam

# The point light: Cycles' point lamp of power P watts has radiant intensity P / (4 pi) W/sr
# (checked by cycles_peer.py --calibrate against kettle and the analytic value).
for L in desc["lights"]:
    ld = bpy.data.lights.new("light", "POINT")
    ld.energy = L["watts"]
    ld.color = (1.0, 1.0, 1.0)
    ld.shadow_soft_size = 0.0
    ld.cycles.max_bounces = 1024
    ld.cycles.cast_shadow = True
    ld.cycles.use_multiple_importance_sampling = True
    lo = bpy.data.objects.new("light", ld)
    lo.location = L["position"]
    scene.collection.objects.link(lo)

mat = None
if desc["kind"] == "plume":
    vol = bpy.data.volumes.new("plume")
    vol.filepath = desc["vdb"]
    vol.render.precision = "FULL"
    vol.render.clipping = 0.0
    vol.render.space = "OBJECT"
    vol.render.step_size = 0.0          # 0: automatic (from the voxel size)
    vo = bpy.data.objects.new("plume", vol)
    scene.collection.objects.link(vo)   # identity transform: Blender world = file world = index / 32
    vo.location = desc.get("offset", (0.0, 0.0, 0.0))   # a diagnostic shift (default none)
    mat = bpy.data.materials.new("steam")
    mat.use_nodes = True
    nt = mat.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    attr = nt.nodes.new("ShaderNodeAttribute")
    attr.attribute_type = "GEOMETRY"
    attr.attribute_name = "density"
    ms = nt.nodes.new("ShaderNodeMath"); ms.operation = "MULTIPLY"; ms.inputs[1].default_value = desc["sigma_s"]
    ma = nt.nodes.new("ShaderNodeMath"); ma.operation = "MULTIPLY"; ma.inputs[1].default_value = desc["sigma_a"]
    ms.use_clamp = ma.use_clamp = False
    nt.links.new(attr.outputs["Fac"], ms.inputs[0])
    nt.links.new(attr.outputs["Fac"], ma.inputs[0])
    sc = nt.nodes.new("ShaderNodeVolumeScatter")     # sigma_s = color * density
    sc.inputs["Color"].default_value = (1, 1, 1, 1)
    sc.inputs["Anisotropy"].default_value = desc["g"]
    nt.links.new(ms.outputs[0], sc.inputs["Density"])
    ab = nt.nodes.new("ShaderNodeVolumeAbsorption")  # sigma_a = (1 - color) * density
    ab.inputs["Color"].default_value = (0, 0, 0, 1)
    nt.links.new(ma.outputs[0], ab.inputs["Density"])
    add = nt.nodes.new("ShaderNodeAddShader")
    nt.links.new(sc.outputs[0], add.inputs[0])
    nt.links.new(ab.outputs[0], add.inputs[1])
    nt.links.new(add.outputs[0], out.inputs["Volume"])
    mat.cycles.volume_interpolation = "LINEAR"
    mat.cycles.homogeneous_volume = False
    vol.materials.append(mat)
elif desc["kind"] == "plane":
    # Calibration: a diffuse plane of reflectance rho, its centre below the light.
    me = bpy.data.meshes.new("plane")
    s = desc["plane_half"]
    z = desc["plane_z"]
    me.from_pydata([(-s, -s, z), (s, -s, z), (s, s, z), (-s, s, z)], [], [(0, 1, 2, 3)])
    po = bpy.data.objects.new("plane", me)
    scene.collection.objects.link(po)
    mat = bpy.data.materials.new("diffuse")
    mat.use_nodes = True
    nt = mat.node_tree
    for n in list(nt.nodes):
        nt.nodes.remove(n)
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    d = nt.nodes.new("ShaderNodeBsdfDiffuse")
    d.inputs["Color"].default_value = (desc["rho"],) * 3 + (1,)
    d.inputs["Roughness"].default_value = 0.0
    nt.links.new(d.outputs[0], out.inputs["Surface"])
    me.materials.append(mat)

reply(ready=True, blender=bpy.app.version_string)
for line in sys.stdin:
    parts = line.split()
    if not parts:
        continue
    if parts[0] == "quit":
        break
    if parts[0] != "render":
        reply(error="unknown command " + parts[0])
        continue
    spp, seed, method, path = int(parts[1]), int(parts[2]), parts[3], parts[4]
    if mat is not None and desc["kind"] == "plume":
        mat.cycles.volume_sampling = method
    cy.samples = spp
    cy.seed = seed
    t0 = time.perf_counter()
    bpy.ops.render.render(write_still=False)
    wall = time.perf_counter() - t0
    bpy.data.images["Render Result"].save_render(path)
    reply(spp=spp, seed=seed, method=method, path=path, wall=wall)
