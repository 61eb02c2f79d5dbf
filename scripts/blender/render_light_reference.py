# The light reference (issue 14): Blender's Cycles path-traces the scene umbra-make-light-scene wrote, so that
# umbra's light model is checked against light it did not compute. Pure Lambertian surfaces, a uniform sky, a sun
# of known irradiance, several diffuse bounces. Per camera and sun it writes CAMERA.SUN.exr (the full light,
# half-float RGB); per camera CAMERA.albedo.exr (Cycles' diffuse colour pass: the true reflectance); for the new
# views CAMERA.SUN.direct.exr (direct light only: sun and sky, no bounce). Then reference.json, which records the
# scene file it rendered so that a test can tell a stale reference.
#
#   blender -b --factory-startup -noaudio --python scripts/blender/render_light_reference.py -- SCENE_DIR OUT_DIR \
#       [--samples N] [--only CAMERA]
import argparse
import json
import math
import os
import re
import shutil
import sys
import time

import bpy
from mathutils import Matrix, Quaternion, Vector


def parse_arguments():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="render_light_reference.py")
    p.add_argument("scene_dir")
    p.add_argument("out_dir")
    p.add_argument("--samples", type=int, default=0, help="samples per pixel (default: the scene file's)")
    p.add_argument("--only", default="", help="render these cameras only (names, comma-separated): the others' renders and "
                   "times are kept, so a camera added to a scene costs only its own renders")
    return p.parse_args(argv)


def read_obj(path):
    """Vertices and, per group, its triangles (umbra's OBJ: v, g, f lines)."""
    vertices, groups, current = [], {}, "default"
    with open(path) as f:
        for line in f:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                vertices.append(tuple(float(x) for x in parts[1:4]))
            elif parts[0] == "g":
                current = parts[1]
                groups.setdefault(current, [])
            elif parts[0] == "f":
                groups.setdefault(current, []).append(tuple(int(x.split("/")[0]) - 1 for x in parts[1:4]))
    return vertices, groups


def diffuse_material(name, colour=None, texture=None, wall_texture=None):
    m = bpy.data.materials.new(name)
    m.use_nodes = True
    nodes, links = m.node_tree.nodes, m.node_tree.links
    nodes.clear()
    out = nodes.new("ShaderNodeOutputMaterial")
    bsdf = nodes.new("ShaderNodeBsdfDiffuse")
    bsdf.inputs["Roughness"].default_value = 0.0  # Lambert, not Oren-Nayar
    links.new(bsdf.outputs["BSDF"], out.inputs["Surface"])
    if texture:
        image = bpy.data.images.load(texture)
        image.colorspace_settings.name = "Non-Color"  # the texture holds linear reflectances
        tex = nodes.new("ShaderNodeTexImage")
        tex.image = image
        tex.extension = "EXTEND"
        tex.interpolation = "Linear"
        links.new(tex.outputs["Color"], bsdf.inputs["Color"])
    elif wall_texture:
        # Fine texture on walls: the colour varies by +-contrast with 3D noise of features scale_m wide, in world
        # coordinates so that every wall of a building gets its own pattern.
        noise = nodes.new("ShaderNodeTexNoise")
        noise.noise_dimensions = "3D"
        noise.inputs["Scale"].default_value = 1.0 / wall_texture["scale_m"]
        noise.inputs["Detail"].default_value = 2.0
        geometry = nodes.new("ShaderNodeNewGeometry")
        links.new(geometry.outputs["Position"], noise.inputs["Vector"])
        mix = nodes.new("ShaderNodeMixRGB")
        mix.blend_type = "MIX"
        c = wall_texture["contrast"]
        mix.inputs["Color1"].default_value = (*[x * (1 - c) for x in colour], 1.0)
        mix.inputs["Color2"].default_value = (*[min(x * (1 + c), 0.95) for x in colour], 1.0)
        links.new(noise.outputs["Fac"], mix.inputs["Fac"])
        links.new(mix.outputs["Color"], bsdf.inputs["Color"])
    else:
        bsdf.inputs["Color"].default_value = (*colour, 1.0)
    return m


def add_object(name, vertices, triangles, description):
    used = sorted({i for t in triangles for i in t})
    index = {v: k for k, v in enumerate(used)}
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([vertices[i] for i in used], [], [tuple(index[i] for i in t) for t in triangles])
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    bpy.context.scene.collection.objects.link(obj)
    if "texture" in description:
        x0, y0, x1, y1 = description["texture_extent"]
        mesh.materials.append(diffuse_material(name, texture=description["texture_path"]))
        uv = mesh.uv_layers.new(name="UVMap")
        for loop in mesh.loops:
            co = mesh.vertices[loop.vertex_index].co
            uv.data[loop.index].uv = ((co.x - x0) / (x1 - x0), (co.y - y0) / (y1 - y0))
    else:
        mesh.materials.append(diffuse_material(name + "-wall", colour=description["wall"],
                                               wall_texture=description.get("wall_texture")))
        mesh.materials.append(diffuse_material(name + "-roof", colour=description["roof"]))
        for polygon in mesh.polygons:
            polygon.material_index = 1 if polygon.normal.z > 0.5 else 0
    return obj


def camera_object(c):
    data = bpy.data.cameras.new(c["name"])
    data.sensor_fit = "HORIZONTAL"
    data.sensor_width = 36.0
    data.lens = c["focal_px"] * 36.0 / c["width"]
    data.clip_start, data.clip_end = 0.1, 10000.0
    obj = bpy.data.objects.new(c["name"], data)
    bpy.context.scene.collection.objects.link(obj)
    w, x, y, z = c["cam_from_world"]["rotation"]
    r = Quaternion((w, x, y, z)).to_matrix()  # world -> camera, COLMAP axes (x right, y down, z forward)
    t = Vector(c["cam_from_world"]["translation"])
    world_from_cam = r.transposed()
    centre = -(world_from_cam @ t)
    # Blender's camera looks down its -z with y up: flip COLMAP's y and z.
    rotation = world_from_cam @ Matrix(((1, 0, 0), (0, -1, 0), (0, 0, -1)))
    obj.matrix_world = Matrix.Translation(centre) @ rotation.to_4x4()
    return obj


def set_up_render(scene, description, samples):
    scene.render.engine = "CYCLES"
    cycles = scene.cycles
    cycles.device = "CPU"
    cycles.samples = samples
    cycles.use_adaptive_sampling = False
    cycles.use_denoising = False
    cycles.seed = 14
    bounces = description["diffuse_bounces"]
    cycles.max_bounces = bounces
    cycles.diffuse_bounces = bounces
    cycles.glossy_bounces = cycles.transmission_bounces = cycles.volume_bounces = cycles.transparent_max_bounces = 0
    cycles.caustics_reflective = cycles.caustics_refractive = False
    cycles.sample_clamp_direct = cycles.sample_clamp_indirect = 0.0
    # The classic scene: a box filter, as umbra's k x k supersampling; the family: Cycles' default.
    pixel_filter = description.get("pixel_filter", {"type": "BOX", "width_px": 1.0})
    cycles.pixel_filter_type = pixel_filter["type"]
    cycles.filter_width = pixel_filter["width_px"]
    scene.render.film_transparent = False
    scene.view_settings.view_transform = "Standard"
    cam = description["cameras"][0]
    scene.render.resolution_x, scene.render.resolution_y = cam["width"], cam["height"]
    scene.render.resolution_percentage = 100
    layer = scene.view_layers[0]
    layer.use_pass_diffuse_color = True
    layer.use_pass_diffuse_direct = True
    world = bpy.data.worlds.new("sky")
    world.use_nodes = True
    background = world.node_tree.nodes["Background"]
    background.inputs["Color"].default_value = (*description["sky_radiance"], 1.0)
    background.inputs["Strength"].default_value = 1.0
    scene.world = world


def set_up_outputs(scene, folder):
    """Compositor: the full light, the albedo and the direct light (diffuse direct x colour) to EXR files."""
    scene.use_nodes = True
    scene.render.use_compositing = True
    tree = scene.node_tree
    tree.nodes.clear()
    layers = tree.nodes.new("CompositorNodeRLayers")
    out = tree.nodes.new("CompositorNodeOutputFile")
    out.base_path = folder
    out.format.file_format = "OPEN_EXR"
    out.format.color_depth = "16"
    out.format.exr_codec = "ZIP"
    out.format.color_mode = "RGB"
    out.file_slots.clear()
    for slot in ("combined", "albedo", "direct"):
        out.file_slots.new(slot + "_")
    direct = tree.nodes.new("CompositorNodeMixRGB")
    direct.blend_type = "MULTIPLY"
    direct.use_clamp = False
    direct.inputs["Fac"].default_value = 1.0
    tree.links.new(layers.outputs["Image"], out.inputs[0])
    tree.links.new(layers.outputs["DiffCol"], out.inputs[1])
    tree.links.new(layers.outputs["DiffDir"], direct.inputs[1])
    tree.links.new(layers.outputs["DiffCol"], direct.inputs[2])
    tree.links.new(direct.outputs["Image"], out.inputs[2])


def main():
    args = parse_arguments()
    with open(os.path.join(args.scene_dir, "scene.json")) as f:
        description = json.load(f)
    samples = args.samples or description["samples"]
    os.makedirs(args.out_dir, exist_ok=True)
    work = os.path.join(args.out_dir, ".blender-work")
    shutil.rmtree(work, ignore_errors=True)
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    scene = bpy.context.scene
    vertices, groups = read_obj(os.path.join(args.scene_dir, description["mesh"]))
    for o in description["objects"]:
        if "texture" in o:
            o["texture_path"] = os.path.abspath(os.path.join(args.scene_dir, o["texture"]))
        add_object(o["name"], vertices, groups[o["name"]], o)
    set_up_render(scene, description, samples)
    set_up_outputs(scene, work)
    sun_data = bpy.data.lights.new("sun", type="SUN")
    sun_data.energy = description["sun_irradiance"]
    sun_data.angle = math.radians(description["sun_angle_deg"])
    sun = bpy.data.objects.new("sun", sun_data)
    scene.collection.objects.link(sun)
    only = [n for n in args.only.split(",") if n]
    unknown = [n for n in only if n not in {c["name"] for c in description["cameras"]}]
    if unknown:
        sys.exit("render_light_reference.py: " + os.path.join(args.scene_dir, "scene.json") + " has no camera named "
                 + ", ".join(unknown))
    cameras = [c for c in description["cameras"] if not only or c["name"] in only]
    seconds = {}
    previous = os.path.join(args.out_dir, "reference.json")
    if only and os.path.exists(previous):
        with open(previous) as f:
            seconds = json.load(f)["seconds"]
    for c in cameras:
        scene.camera = camera_object(c)
        scene.render.resolution_x, scene.render.resolution_y = c["width"], c["height"]
        for k, s in enumerate(description["suns"]):
            # The sun's light travels along its -z: point +z at the sun.
            sun.rotation_euler = Vector(s["toward_sun"]).to_track_quat("Z", "Y").to_euler()
            start = time.time()
            bpy.ops.render.render(write_still=False)
            seconds[c["name"] + "." + s["name"]] = round(time.time() - start, 2)
            kept = {"combined_": c["name"] + "." + s["name"] + ".exr"}
            if k == 0:
                kept["albedo_"] = c["name"] + ".albedo.exr"
            if c["role"] == "novel":
                kept["direct_"] = c["name"] + "." + s["name"] + ".direct.exr"
            for produced in os.listdir(work):
                prefix = re.sub(r"\d+\.exr$", "", produced)
                if prefix in kept:
                    os.replace(os.path.join(work, produced), os.path.join(args.out_dir, kept[prefix]))
            shutil.rmtree(work, ignore_errors=True)
            print("rendered", c["name"], s["name"], seconds[c["name"] + "." + s["name"]], "s", file=sys.stderr)
    shutil.copy(os.path.join(args.scene_dir, "scene.json"), os.path.join(args.out_dir, "scene.json"))
    with open(os.path.join(args.out_dir, "reference.json"), "w") as f:
        json.dump({"renderer": "Blender " + bpy.app.version_string + " Cycles (CPU)", "samples": samples,
                   "scene": "scene.json", "seconds": seconds}, f, indent=2)
        f.write("\n")


main()
