# Builds a camsim scene in bpy.context.scene from the description SCENE (written by
# `camsim export cycles --format json`; every number in it was computed by camsim's exporter,
# src/export/cycles.rs, which documents the mapping). This part only instantiates it.
# Tested with Blender 5.0.1 (pip install bpy==5.0.1). Conventions: papers/cycles-conventions.md.
import math

import bpy
from mathutils import Matrix


def _scene_settings(scene, d):
    r, c = d["render"], d["camera"]
    scene.render.engine = "CYCLES"
    cy = scene.cycles
    cy.device = "CPU"
    scene.render.resolution_x = r["resolution_x"]
    scene.render.resolution_y = r["resolution_y"]
    scene.render.resolution_percentage = 100
    scene.render.pixel_aspect_x = 1.0
    scene.render.pixel_aspect_y = 1.0
    scene.render.film_transparent = False
    scene.render.use_border = False
    cy.samples = r["samples"]
    cy.seed = r["seed"]
    cy.use_animated_seed = False
    cy.use_adaptive_sampling = False
    cy.use_denoising = False
    cy.sample_clamp_direct = 0.0
    cy.sample_clamp_indirect = 0.0
    cy.max_bounces = r["max_bounces"]
    cy.transparent_max_bounces = 0
    cy.pixel_filter_type = r["pixel_filter_type"]
    cy.filter_width = r["filter_width_px"]
    cy.film_exposure = 1.0
    vs = scene.view_settings
    vs.view_transform = r["view_transform"]
    vs.look = "None"
    vs.exposure = r["exposure_stops"]
    vs.gamma = 1.0
    img = scene.render.image_settings
    img.file_format = "OPEN_EXR"
    img.color_depth = r["color_depth"]
    img.color_mode = "RGB"
    img.exr_codec = "ZIP"
    scene.render.use_motion_blur = False


def _camera(scene, c):
    cam = bpy.data.cameras.new("camsim_camera")
    cam.type = "PERSP"
    cam.sensor_fit = c["sensor_fit"]
    cam.sensor_width = c["sensor_width_mm"]
    cam.sensor_height = c["sensor_height_mm"]
    cam.lens_unit = "MILLIMETERS"
    cam.lens = c["lens_mm"]
    cam.shift_x = 0.0
    cam.shift_y = 0.0
    cam.clip_start = c["clip_start_m"]
    cam.clip_end = c["clip_end_m"]
    dof = cam.dof
    dof.use_dof = c["use_dof"]
    dof.focus_object = None
    dof.focus_distance = c["focus_distance_m"]
    dof.aperture_fstop = c["aperture_fstop"]
    dof.aperture_blades = c["aperture_blades"]
    dof.aperture_rotation = c["aperture_rotation_rad"]
    dof.aperture_ratio = c["aperture_ratio"]
    ob = bpy.data.objects.new("camsim_camera", cam)
    scene.collection.objects.link(ob)
    ob.matrix_world = Matrix(c["matrix_world"])
    scene.camera = ob


def _world(scene, rgb):
    w = bpy.data.worlds.new("camsim_world")
    scene.world = w
    nt = w.node_tree
    nt.nodes.clear()
    bg = nt.nodes.new("ShaderNodeBackground")
    bg.inputs["Color"].default_value = (*rgb, 1.0)
    bg.inputs["Strength"].default_value = 1.0
    out = nt.nodes.new("ShaderNodeOutputWorld")
    nt.links.new(bg.outputs["Background"], out.inputs["Surface"])


def _vector(nt, xyz):
    """A constant vector node (values are not clamped, unlike a colour field)."""
    n = nt.nodes.new("ShaderNodeCombineXYZ")
    for i, v in enumerate(xyz):
        n.inputs[i].default_value = v
    return n.outputs[0]


def _math(nt, op, a, b):
    n = nt.nodes.new("ShaderNodeMath")
    n.operation = op
    for sock, v in zip(n.inputs, (a, b)):
        if isinstance(v, float):
            sock.default_value = v
        else:
            nt.links.new(v, sock)
    return n.outputs[0]


def _checker_index(nt, coords, axis, size_m):
    dot = nt.nodes.new("ShaderNodeVectorMath")
    dot.operation = "DOT_PRODUCT"
    nt.links.new(coords, dot.inputs[0])
    nt.links.new(_vector(nt, axis), dot.inputs[1])
    return _math(nt, "FLOOR", _math(nt, "DIVIDE", dot.outputs["Value"], size_m), 0.0)


def _radiance(nt, e):
    """Shader output socket with the radiance: a constant, or camsim's checkerboard."""
    if "rgb" in e:
        return _vector(nt, e["rgb"])
    ch = e["checkerboard"]
    coords = nt.nodes.new("ShaderNodeTexCoord").outputs["Object"]
    i = _checker_index(nt, coords, ch["s_axis"], ch["size_m"])
    j = _checker_index(nt, coords, ch["t_axis"], ch["size_m"])
    parity = _math(nt, "FLOORED_MODULO", _math(nt, "ADD", i, j), 2.0)
    c0 = ch["color0"]
    diff = [b - a for a, b in zip(c0, ch["color1"])]
    mix = nt.nodes.new("ShaderNodeVectorMath")
    mix.operation = "MULTIPLY_ADD"
    nt.links.new(parity, mix.inputs[0])
    nt.links.new(_vector(nt, diff), mix.inputs[1])
    nt.links.new(_vector(nt, c0), mix.inputs[2])
    return mix.outputs["Vector"]


def _material(name, e):
    """One-sided emission: radiance on the front (normal) side, black on the back."""
    mat = bpy.data.materials.new(name)
    nt = mat.node_tree
    nt.nodes.clear()
    front = nt.nodes.new("ShaderNodeEmission")
    nt.links.new(_radiance(nt, e), front.inputs["Color"])
    front.inputs["Strength"].default_value = 1.0
    back = nt.nodes.new("ShaderNodeEmission")
    back.inputs["Color"].default_value = (0.0, 0.0, 0.0, 1.0)
    back.inputs["Strength"].default_value = 0.0
    mix = nt.nodes.new("ShaderNodeMixShader")
    geo = nt.nodes.new("ShaderNodeNewGeometry")
    nt.links.new(geo.outputs["Backfacing"], mix.inputs["Fac"])
    nt.links.new(front.outputs["Emission"], mix.inputs[1])
    nt.links.new(back.outputs["Emission"], mix.inputs[2])
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    nt.links.new(mix.outputs["Shader"], out.inputs["Surface"])
    return mat


def _sphere_nodes(name, radius_m, mat):
    """Geometry nodes turning the object's one vertex into a point: Cycles renders points as exact
    ray-traced spheres."""
    ng = bpy.data.node_groups.new(name, "GeometryNodeTree")
    ng.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    ng.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    gin = ng.nodes.new("NodeGroupInput")
    gout = ng.nodes.new("NodeGroupOutput")
    pts = ng.nodes.new("GeometryNodeMeshToPoints")
    pts.inputs["Radius"].default_value = radius_m
    setm = ng.nodes.new("GeometryNodeSetMaterial")
    setm.inputs["Material"].default_value = mat
    ng.links.new(gin.outputs[0], pts.inputs["Mesh"])
    ng.links.new(pts.outputs["Points"], setm.inputs["Geometry"])
    ng.links.new(setm.outputs["Geometry"], gout.inputs[0])
    return ng


def _disk_vertices(g):
    n, r = g["segments"], g["polygon_radius_m"]
    b1, b2 = g["b1"], g["b2"]
    out = []
    for k in range(n):
        a = 2.0 * math.pi * k / n
        ca, sa = r * math.cos(a), r * math.sin(a)
        out.append(tuple(ca * x + sa * y for x, y in zip(b1, b2)))
    return out


def _object(scene, o):
    name, g = o["name"], o["geometry"]
    mat = _material(name, o["emission"])
    me = bpy.data.meshes.new(name)
    if g["kind"] == "mesh":
        me.from_pydata([tuple(v) for v in g["vertices_m"]], [], [tuple(f) for f in g["faces"]])
    elif g["kind"] == "disk":
        me.from_pydata(_disk_vertices(g), [], [tuple(range(g["segments"]))])
    elif g["kind"] == "sphere":
        me.from_pydata([(0.0, 0.0, 0.0)], [], [])
    else:
        raise ValueError(f"{o['json_path']}: unknown geometry kind {g['kind']!r}")
    me.update()
    ob = bpy.data.objects.new(name, me)
    scene.collection.objects.link(ob)
    if g["kind"] == "sphere":
        ob.modifiers.new(name, "NODES").node_group = _sphere_nodes(name, g["radius_m"], mat)
    else:
        me.materials.append(mat)
    ob.location = o["location_m"]
    return ob


def _keyframe_linear(scene, ob, frames_locations):
    from bpy_extras import anim_utils

    for frame, loc in frames_locations:
        ob.location = loc
        ob.keyframe_insert("location", frame=frame)
    ad = ob.animation_data
    bag = anim_utils.action_get_channelbag_for_slot(ad.action, ad.action_slot)
    for fc in bag.fcurves:
        for k in fc.keyframe_points:
            k.interpolation = "LINEAR"
        fc.extrapolation = "LINEAR"


def _motion(scene, m, moving):
    f0 = m["frame_start"]
    scene.frame_set(f0)
    for ob, start, end in moving:
        _keyframe_linear(scene, ob, [(f0, start), (f0 + m["shutter_frames"], end)])
    r = scene.render
    r.use_motion_blur = True
    r.motion_blur_shutter = m["shutter_frames"]
    r.motion_blur_position = m["position"]
    cm = r.motion_blur_shutter_curve
    curve = cm.curves[0]
    pts = m["curve_points"]
    while len(curve.points) > 2:
        curve.points.remove(curve.points[1])
    curve.points[0].location = pts[0]
    curve.points[1].location = pts[-1]
    for p in pts[1:-1]:
        curve.points.new(*p)
    for p in curve.points:
        p.handle_type = "VECTOR"
    cm.use_clip = True
    cm.update()
    rolling = m.get("rolling")
    scene.cycles.rolling_shutter_type = rolling["type"] if rolling else "NONE"
    if rolling:
        scene.cycles.rolling_shutter_duration = rolling["duration"]
    for ob in scene.objects:
        ob.cycles.motion_steps = 1
    scene.frame_set(f0)


def build(d):
    """Replace the current file with an empty one and build the scene `d` in it."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    scene = bpy.context.scene
    _scene_settings(scene, d)
    _camera(scene, d["camera"])
    _world(scene, d["world_rgb"])
    moving = []
    for o in d["objects"]:
        ob = _object(scene, o)
        if o.get("location_end_m") is not None:
            moving.append((ob, o["location_m"], o["location_end_m"]))
    if d.get("motion") is not None and moving:
        _motion(scene, d["motion"], moving)
    return scene
