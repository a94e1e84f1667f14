"""The race scene (bench/race/race.yaml) in Blender 3.4 Cycles, rendered once and saved as numpy.

    blender -b --factory-startup -t 1 -P bench/race/race_cycles.py -- SPP SEED OUT.npy [WIDTH HEIGHT]

The same picture and the same physics as camsim's config, with Blender's conventions (measured,
bench/RESULTS.md "The race"):
- an area light of power P has radiance P/(4A) in Cycles (the physical one is P/(πA)), so the
  light's power here is 4/π × camsim's 150 W;
- Blender takes the field of view from the focal length (the sensor at f) and ignores focus, where
  camsim puts the sensor at the image distance v: race.yaml's pixel pitch is Blender's × v/f;
- Cycles' f/N is a stop of diameter f/N: camsim's `aperture_diameter_mm` of 50/2.8.
Cycles: CPU, one thread, no denoiser, no adaptive sampling, a box pixel filter one pixel wide
(camsim's box over the pixel footprint), 4 bounces, no clamping; the sampling pattern, light
threshold and roulette are Cycles' defaults (all unbiased). Spheres are UV spheres of 256 × 128
faces, smooth shaded (Cycles has no analytic sphere). The world is black.
Prints `cycles_render_seconds S`: the time of bpy.ops.render.render (scene sync, BVH, sampling).
"""
import math
import sys
import time

import bpy
import numpy as np
from mathutils import Vector

argv = sys.argv[sys.argv.index("--") + 1:]
spp, seed, out = int(argv[0]), int(argv[1]), argv[2]
width, height = (int(argv[3]), int(argv[4])) if len(argv) >= 5 else (320, 240)

scene = bpy.context.scene
for obj in list(scene.objects):
    bpy.data.objects.remove(obj, do_unlink=True)


def diffuse(name, albedo):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    nodes, links = m.node_tree.nodes, m.node_tree.links
    nodes.clear()
    bsdf = nodes.new("ShaderNodeBsdfDiffuse")
    bsdf.inputs["Color"].default_value = (albedo, albedo, albedo, 1.0)
    bsdf.inputs["Roughness"].default_value = 0.0  # Lambert
    outp = nodes.new("ShaderNodeOutputMaterial")
    links.new(bsdf.outputs["BSDF"], outp.inputs["Surface"])
    return m


bpy.ops.mesh.primitive_plane_add(size=8.0, location=(0, 0, 0))
scene.objects[-1].data.materials.append(diffuse("floor", 0.5))
for name, radius, albedo, centre in (("near", 0.3, 0.8, (-0.75, -1.0, 0.3)),
                                     ("middle", 0.35, 0.6, (0.0, 0.0, 0.35)),
                                     ("far", 0.3, 0.3, (0.8, 1.3, 0.3))):
    bpy.ops.mesh.primitive_uv_sphere_add(segments=256, ring_count=128, radius=radius, location=centre)
    bpy.ops.object.shade_smooth()
    bpy.context.active_object.data.materials.append(diffuse(name, albedo))

light = bpy.data.lights.new("softbox", "AREA")
light.shape = "SQUARE"
light.size = 0.5
light.energy = 4.0 / math.pi * 150.0
light.color = (1.0, 1.0, 1.0)
light_obj = bpy.data.objects.new("softbox", light)
light_obj.location = (0.6, -0.6, 2.0)  # Blender's area light faces −z, as camsim's rotated one
scene.collection.objects.link(light_obj)

cam = bpy.data.cameras.new("camera")
cam.lens = 50.0
cam.sensor_fit = "HORIZONTAL"
cam.sensor_width = 36.0
cam.dof.use_dof = True
cam.dof.focus_distance = 3.2469
cam.dof.aperture_fstop = 2.8
cam.dof.aperture_blades = 0
cam_obj = bpy.data.objects.new("camera", cam)
cam_obj.location = (0.0, -3.2, 0.9)
cam_obj.rotation_mode = "QUATERNION"
cam_obj.rotation_quaternion = (Vector((0.0, 0.0, 0.35)) - cam_obj.location).to_track_quat("-Z", "Y")
scene.collection.objects.link(cam_obj)
scene.camera = cam_obj

world = scene.world or bpy.data.worlds.new("world")
scene.world = world
world.use_nodes = True
world.node_tree.nodes["Background"].inputs["Strength"].default_value = 0.0

r = scene.render
r.engine = "CYCLES"
r.resolution_x, r.resolution_y, r.resolution_percentage = width, height, 100
r.pixel_aspect_x = r.pixel_aspect_y = 1.0
r.threads_mode = "FIXED"
r.threads = 1
r.film_transparent = False
c = scene.cycles
c.device = "CPU"
c.samples = spp
c.seed = seed
c.use_adaptive_sampling = False
c.use_denoising = False
c.pixel_filter_type = "BOX"
c.filter_width = 1.0
c.max_bounces = 4
c.diffuse_bounces = 4
c.glossy_bounces = 4
c.transmission_bounces = 4
c.volume_bounces = 0
c.transparent_max_bounces = 4
c.sample_clamp_direct = 0.0
c.sample_clamp_indirect = 0.0
c.caustics_reflective = c.caustics_refractive = True
c.blur_glossy = 0.0
scene.view_settings.view_transform = "Standard"
scene.view_settings.look = "None"
scene.view_settings.exposure = 0.0
scene.view_settings.gamma = 1.0

t0 = time.perf_counter()
bpy.ops.render.render()
seconds = time.perf_counter() - t0

# The render result's float pixels, via an EXR (linear, scene-referred) read back as an image.
exr = out + ".exr"
r.image_settings.file_format = "OPEN_EXR"
r.image_settings.color_depth = "32"
r.image_settings.exr_codec = "ZIP"
bpy.data.images["Render Result"].save_render(exr)
img = bpy.data.images.load(exr)
px = np.empty(width * height * 4, dtype=np.float32)
img.pixels.foreach_get(px)
px = px.reshape(height, width, 4)[::-1, :, :3]  # Blender's rows run bottom to top
np.save(out, px)
print(f"cycles_render_seconds {seconds:.6f}")
