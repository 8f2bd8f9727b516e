#!/usr/bin/env python3
"""One-off Cycles probes behind the rows of papers/cycles-conventions.md that no stored reference
settles alone. Each builds a tiny scene directly in bpy, renders it and prints its numbers.

Usage: validation/cycles/env.sh's venv:  .venv-cycles/bin/python validation/cycles/probes.py [NAME ...]
Probes: emission_scale, one_sided, pixel_centre, shutter_tables, shutter_table_model, rolling_rows,
table_ends, compensated_sweep
(default: all).
"""
import math
import os
import sys
import tempfile

import bpy
import numpy as np
from bpy_extras import anim_utils

WORK = tempfile.mkdtemp(prefix="camsim-cycles-probe-")


def base(width, height, spp, lens_mm=18.0):
    """Empty scene, Cycles CPU, camsim's film settings, camera at the origin looking down −Z."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    s = bpy.context.scene
    s.render.engine = "CYCLES"
    s.cycles.device = "CPU"
    s.render.resolution_x, s.render.resolution_y = width, height
    s.render.resolution_percentage = 100
    s.cycles.samples = spp
    s.cycles.use_adaptive_sampling = False
    s.cycles.use_denoising = False
    s.cycles.max_bounces = 0
    s.cycles.pixel_filter_type = "BOX"
    s.cycles.filter_width = 1.0
    s.view_settings.view_transform = "Standard"
    s.render.image_settings.file_format = "OPEN_EXR"
    s.render.image_settings.color_depth = "32"
    cam = bpy.data.cameras.new("c")
    cam.sensor_fit = "HORIZONTAL"
    cam.sensor_width = 36.0
    cam.lens = lens_mm
    cam.clip_start = 1e-5
    ob = bpy.data.objects.new("c", cam)
    s.collection.objects.link(ob)
    s.camera = ob
    return s


def emitter(s, verts, strength=1.0, color=(1, 1, 1, 1)):
    me = bpy.data.meshes.new("e")
    me.from_pydata(verts, [], [tuple(range(len(verts)))])
    me.update()
    ob = bpy.data.objects.new("e", me)
    s.collection.objects.link(ob)
    mat = bpy.data.materials.new("m")
    nt = mat.node_tree
    nt.nodes.clear()
    em = nt.nodes.new("ShaderNodeEmission")
    em.inputs[0].default_value = color
    em.inputs[1].default_value = strength
    out = nt.nodes.new("ShaderNodeOutputMaterial")
    nt.links.new(em.outputs[0], out.inputs[0])
    me.materials.append(mat)
    return ob


def world(s, rgb):
    w = bpy.data.worlds.new("w")
    s.world = w
    bg = w.node_tree.nodes["Background"]
    bg.inputs[0].default_value = (*rgb, 1.0)
    bg.inputs[1].default_value = 1.0


def render(s, name):
    """Rendered RGB, row 0 at the top."""
    s.render.filepath = os.path.join(WORK, name + ".exr")
    bpy.ops.render.render(write_still=True)
    img = bpy.data.images.load(s.render.filepath)
    h, w = s.render.resolution_y, s.render.resolution_x
    return np.array(img.pixels[:]).reshape(h, w, 4)[::-1, :, :3]


def sweep(s, ob, start, end):
    s.frame_set(1)
    for frame, loc in ((1, start), (2, end)):
        ob.location = loc
        ob.keyframe_insert("location", frame=frame)
    ad = ob.animation_data
    for fc in anim_utils.action_get_channelbag_for_slot(ad.action, ad.action_slot).fcurves:
        for k in fc.keyframe_points:
            k.interpolation = "LINEAR"
    s.render.use_motion_blur = True
    s.render.motion_blur_shutter = 1.0
    s.render.motion_blur_position = "START"
    s.frame_set(1)


def curve(s, pts):
    cm = s.render.motion_blur_shutter_curve
    c = cm.curves[0]
    while len(c.points) > 2:
        c.points.remove(c.points[1])
    c.points[0].location = pts[0]
    c.points[1].location = pts[-1]
    for p in pts[1:-1]:
        c.points.new(*p)
    for p in c.points:
        p.handle_type = "VECTOR"
    cm.update()


def emission_scale():
    """Emission (S = 2.5, C = (0.4, 0.6, 0.8)) and world (0.1, 0.2, 0.3) pixel values."""
    s = base(40, 30, 16, lens_mm=50.0)
    world(s, (0.1, 0.2, 0.3))
    emitter(s, [(0.1, -0.2, -2), (0.6, -0.2, -2), (0.6, 0.2, -2), (0.1, 0.2, -2)], 2.5,
            (0.4, 0.6, 0.8, 1))
    px = render(s, "emission")
    print("emission_scale: emitter", px[15, 30], "want [1.0, 1.5, 2.0]; background", px[15, 2],
          "want [0.1, 0.2, 0.3]")


def one_sided():
    """A quad whose normal faces away from the camera still emits (Cycles is two-sided)."""
    s = base(40, 30, 16)
    emitter(s, [(-0.2, -0.2, -2), (-0.2, 0.2, -2), (0.2, 0.2, -2), (0.2, -0.2, -2)])
    ob = [o for o in bpy.data.objects if o.type == "MESH"][0]
    n = ob.data.polygons[0].normal
    px = render(s, "backface")
    print("one_sided: normal", tuple(n), "(camera at +z side:", "front" if n.z > 0 else "back",
          ") centre pixel", px[15, 20], "(emits from both sides)")


def pixel_centre():
    """Centroid of a small emitting sphere (point cloud) vs its projection in continuous pixels."""
    s = base(64, 64, 256, lens_mm=50.0)
    me = bpy.data.meshes.new("v")
    me.from_pydata([(0, 0, 0)], [], [])
    ob = bpy.data.objects.new("sph", me)
    s.collection.objects.link(ob)
    ob.location = (0.1, 0.05, -3)
    ng = bpy.data.node_groups.new("pts", "GeometryNodeTree")
    ng.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    ng.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    gi, go = ng.nodes.new("NodeGroupInput"), ng.nodes.new("NodeGroupOutput")
    mp = ng.nodes.new("GeometryNodeMeshToPoints")
    mp.inputs["Radius"].default_value = 0.05
    setm = ng.nodes.new("GeometryNodeSetMaterial")
    mat_src = emitter(s, [(9, 9, 9), (9.1, 9, 9), (9.1, 9.1, 9)])  # off-screen, lends its material
    setm.inputs["Material"].default_value = mat_src.data.materials[0]
    ng.links.new(gi.outputs[0], mp.inputs["Mesh"])
    ng.links.new(mp.outputs[0], setm.inputs["Geometry"])
    ng.links.new(setm.outputs[0], go.inputs[0])
    ob.modifiers.new("pts", "NODES").node_group = ng
    r = render(s, "centre")[:, :, 0]
    k = 64 / (2 * 18 / 50)
    cols, rows = np.arange(64) + 0.5, np.arange(64) + 0.5
    cx = (r.sum(0) * cols).sum() / r.sum()
    cy = (r.sum(1) * rows).sum() / r.sum()
    print(f"pixel_centre: centroid ({cx:.4f}, {cy:.4f}) px, projection ({32 + k * 0.1 / 3:.4f}, "
          f"{32 - k * 0.05 / 3:.4f}) px")


def shutter_tables():
    """A half-plane edge sweeping across 256 px: 1 − pixel value is the time CDF."""
    w, h, spp = 256, 4, 16384
    curves = {"box": ([(0, 1), (1, 1)], lambda t: t),
              "triangle": ([(0, 0), (0.5, 1), (1, 0)],
                           lambda t: np.where(t < 0.5, 2 * t * t, 1 - 2 * (1 - t) ** 2)),
              "trapezoid": ([(0, 0), (0.25, 1), (0.75, 1), (1, 0)],
                            lambda t: np.where(t < 0.25, 8 / 3 * t * t, np.where(
                                t < 0.75, 1 / 6 + 4 / 3 * (t - 0.25), 1 - 8 / 3 * (1 - t) ** 2)))}
    s = base(w, h, spp)
    ob = emitter(s, [(-3, -2, 0), (0, -2, 0), (0, 2, 0), (-3, 2, 0)])
    sweep(s, ob, (-0.9, 0, -1), (0.9, 0, -1))

    def expected(cdf):
        out = []
        for c in range(w):
            xs = -1 + (c + (np.arange(64) + 0.5) / 64) * 2 / w
            out.append((1 - cdf(np.clip((xs + 0.9) / 1.8, 0, 1))).mean())
        return np.array(out)

    for name, (pts, cdf) in curves.items():
        curve(s, pts)
        m = render(s, "sweep_" + name)[:, :, 0].mean(0)
        d = m - expected(cdf)
        shift = -(d.sum() * 2 / w) / 1.8
        line = f"shutter_tables: {name}: mean time − camsim's = {shift:+.5f} of the shutter"
        if name == "box":
            fits = {b: ((m - expected(lambda t, b=b: np.clip(t / (1 - b), 0, 1))) ** 2).sum()
                    for b in (0.0, 1 / 512, 1 / 256, 1 / 128)}
            line += "; box ends at 1 − b, Σ residual² by b: " + ", ".join(
                f"{b:.5f}: {v:.2e}" for b, v in fits.items())
        print(line)


def rolling_rows():
    """A thin vertical line sweeping under rolling shutter TOP, duration 0.5, 8 rows: each row's
    normalised time span (row 0 at the top). Expected [(r+1)/16, (r+1)/16 + 0.5]."""
    w, h = 256, 8
    s = base(w, h, 4096)
    ob = emitter(s, [(-1e-3, -2, 0), (1e-3, -2, 0), (1e-3, 2, 0), (-1e-3, 2, 0)])
    sweep(s, ob, (-0.9, 0, -1), (0.9, 0, -1))
    s.cycles.rolling_shutter_type = "TOP"
    s.cycles.rolling_shutter_duration = 0.5
    r = render(s, "rolling")[:, :, 0]
    tau = ((-1 + (np.arange(w) + 0.5) * 2 / w) + 0.9) / 1.8
    for row in range(h):
        p = r[row] / r[row].sum()
        nz = np.nonzero(p > 0)[0]
        print(f"rolling_rows: row {row}: τ ∈ [{tau[nz[0]]:.3f}, {tau[nz[-1]]:.3f}], mean "
              f"{(p * tau).sum():.4f} (expected [{(row + 1) / 16:.3f}, {(row + 1) / 16 + 0.5:.3f}],"
              f" mean {(row + 1) / 16 + 0.25:.4f})")


def cycles_shutter_times(curve, u, cell0="extrapolated"):
    """Cycles 5.0's time for uniform u under a shutter curve drawn as a function on [0, 1]
    (scene/camera.cpp, util/math_cdf.{h,cpp}, float32 as there): the 256-entry ramp read at
    x·256 − 1, a CDF of 255 cells at x_i = i/254, inverted at (i + 1/2)/256 onto index/256,
    then the kernel's linear lookup of the 256 entries (papers/cycles-conventions.md, difference 5)."""
    f32, size = np.float32, 256
    ramp = np.asarray(curve(np.arange(size) / (size - 1)), dtype=f32)

    def evaluate(x):
        x = f32(min(max(x, 0.0), 1.0)) * f32(size) - f32(1)
        i = int(x)
        frac = x - f32(i)
        if i < 0:  # x = 0: Cycles reads shutter_curve[-1] (probe table_ends settles its value)
            return {"extrapolated": f32(2) * ramp[0] - ramp[1], "zero": f32(0), "last": ramp[-1]}[cell0]
        return (f32(1) - frac) * ramp[i] + frac * ramp[i + 1] if i < size - 1 else ramp[-1]

    cells = size - 1
    cdf = np.zeros(cells + 1, f32)
    for i in range(cells):
        cdf[i + 1] = cdf[i] + abs(evaluate(f32(i) / f32(cells - 1)))
    cdf = (cdf * (f32(1) / cdf[cells])).astype(f32)
    cdf[cells] = 1
    table = np.zeros(size, f32)
    for i in range(size):
        x = (f32(i) + f32(0.5)) / f32(size)
        index = int(np.searchsorted(cdf, x, side="right")) - 1
        t = (x - cdf[index]) / (cdf[index + 1] - cdf[index]) if index < cells else 0.0
        table[i] = (index + t) / size if index < cells else 1.0
    x = np.asarray(u) * (size - 1)
    i = np.minimum(x.astype(int), size - 1)
    frac = x - i
    return (1 - frac) * table[i] + frac * table[np.minimum(i + 1, size - 1)]


def shutter_table_model():
    """The triangle (peak 0.3) of cycles_motion_triangle: the swept edge's time CDF against
    camsim's and against the replica of Cycles' table (cycles_shutter_times)."""
    w, h, spp, a = 256, 4, 16384, 0.3
    s = base(w, h, spp)
    ob = emitter(s, [(-3, -2, 0), (0, -2, 0), (0, 2, 0), (-3, 2, 0)])
    sweep(s, ob, (-0.9, 0, -1), (0.9, 0, -1))
    curve(s, [(0, 0), (a, 1), (1, 0)])
    m = render(s, "sweep_triangle_03")[:, :, 0].mean(0)
    times = np.sort(cycles_shutter_times(lambda t: np.where(t < a, t / a, (1 - t) / (1 - a)),
                                         (np.arange(1 << 21) + 0.5) / (1 << 21)))
    camsim_cdf = lambda t: np.where(t < a, t * t / a, 1 - (1 - t) ** 2 / (1 - a))
    replica_cdf = lambda t: np.searchsorted(times, t) / len(times)
    worst = {"camsim": 0.0, "replica": 0.0}
    for c in range(w):
        xs = -1 + (c + (np.arange(64) + 0.5) / 64) * 2 / w
        tau = np.clip((xs + 0.9) / 1.8, 0, 1)
        for name, cdf in (("camsim", camsim_cdf), ("replica", replica_cdf)):
            worst[name] = max(worst[name], abs(m[c] - (1 - cdf(tau)).mean()))
    print(f"shutter_table_model: triangle peak {a}: max |CDF difference| vs camsim "
          f"{worst['camsim']:.2e}, vs the replica of Cycles' table {worst['replica']:.2e}; replica "
          f"support [{times[0]:.4f}, {times[-1]:.4f}], mean {times.mean():.5f} (camsim "
          f"{(1 + a) / 3:.5f}), variance {times.var():.5f} (camsim {(1 - a + a * a) / 18:.5f})")


def table_ends():
    """Which weight Cycles gives the first cell of its shutter CDF: `shutter_curve_eval(0)` reads
    the ramp at index −1 (`(int)(0·N − 1)`). A half-plane edge crosses the image while τ ∈ [0, w]
    (then [1 − w, 1]), so column c shows P(τ > τ_c) at a resolution of w/W of the shutter; the
    curves box and falling ramp (1 → 0) tell apart a cell-0 weight of the extrapolated ramp
    (2r₀ − r₁), of 0, and of the ramp's last entry."""
    w_px, spp, w = 128, 2048, 0.025
    s = base(w_px, 1, spp)
    ob = emitter(s, [(-400, -2, 0), (0, -2, 0), (0, 2, 0), (-400, 2, 0)])
    xs = -1 + (np.arange(w_px) + 0.5) * 2 / w_px
    for name, pts, fn in (("box", [(0, 1), (1, 1)], lambda t: np.ones_like(t)),
                          ("falling", [(0, 1), (1, 0)], lambda t: 1 - t)):
        curve(s, pts)
        for end, (a, b) in (("early", (-1.0, -1 + 2 / w)), ("late", (-1 - 2 * (1 - w) / w, 1.0))):
            sweep(s, ob, (a, 0, -1), (b, 0, -1))
            curve(s, pts)
            m = render(s, f"ends_{name}_{end}")[0, :, 0]
            tau = (xs + 1) * w / 2 if end == "early" else 1 - w + (xs + 1) * w / 2
            fits = {}
            for rule in ("extrapolated", "zero", "last"):
                times = cycles_shutter_times(fn, (np.arange(1 << 18) + 0.5) / (1 << 18), rule)
                model = 1 - np.searchsorted(np.sort(times), tau) / len(times)
                fits[rule] = np.abs(m - model).max()
            print(f"table_ends: {name} {end}: max |measured − model| " + ", ".join(
                f"{k} {v:.3f}" for k, v in fits.items()))


def compensated_sweep():
    """The exporter's compensating shutter table (exporter version 2) for cycles_motion_triangle
    (triangle, peak 0.3): the swept edge's time CDF in camsim's unit time against camsim's, and
    the CurveMapping's ramp against the model of Blender's 257-entry curve table."""
    import json
    import subprocess
    repo = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
    camsim = os.environ.get("CAMSIM") or os.path.join(repo, "target", "debug", "camsim")
    out = os.path.join(tempfile.mkdtemp(), "d.json")
    subprocess.run([camsim, "export", "cycles", os.path.join(repo, "data/scenes/cycles_motion_triangle.json"),
                    "--format", "json", "--out", out], check=True)
    with open(out) as f:
        m = json.load(f)["motion"]
    table = m["shutter_table"]
    x0, per_tau, pts = table["unit_time_at_tau0"], table["unit_time_per_tau"], m["curve_points"]
    w, h, spp, a = 256, 4, 16384, 0.3
    s = base(w, h, spp)
    ob = emitter(s, [(-3, -2, 0), (0, -2, 0), (0, 2, 0), (-3, 2, 0)])
    sweep(s, ob, (-0.9, 0, -1), (0.9, 0, -1))
    curve(s, [tuple(p) for p in pts])
    cm = s.render.motion_blur_shutter_curve
    px, py = np.array(pts).T
    ramp = np.array([cm.evaluate(cm.curves[0], j / 255) for j in range(256)])
    grid = np.interp(np.arange(257) / 256, px, py)
    model = np.interp(np.arange(256) / 255 * 256, np.arange(257), grid)
    m_img = render(s, "sweep_compensated")[:, :, 0].mean(0)
    camsim_cdf = lambda t: np.where(t < 0, 0, np.where(t < a, t * t / a, np.where(
        t < 1, 1 - (1 - t) ** 2 / (1 - a), 1)))
    worst, cdf = 0.0, []
    for c in range(w):
        xs = -1 + (c + (np.arange(64) + 0.5) / 64) * 2 / w
        x = x0 + np.clip((xs + 0.9) / 1.8, 0, 1) * per_tau
        worst = max(worst, abs(m_img[c] - (1 - camsim_cdf(x)).mean()))
    # Time moments from the measured CDF (pixel centres; 1 − value = CDF at the column's time).
    xc = x0 + np.clip((-1 + (np.arange(w) + 0.5) * 2 / w + 0.9) / 1.8, 0, 1) * per_tau
    dens = -np.diff(np.concatenate([[1.0], m_img, [0.0]]))
    mid = np.concatenate([[xc[0]], (xc[1:] + xc[:-1]) / 2, [xc[-1]]])
    mean = (dens * mid).sum()
    var = (dens * mid * mid).sum() - mean * mean
    print(f"compensated_sweep: ramp vs model of Blender's curve table: max |diff| "
          f"{np.abs(ramp - model).max():.1e} (vs the points themselves {np.abs(ramp - py).max():.1e}); "
          f"max |CDF difference| vs camsim {worst:.2e}; mean {mean:.5f} (camsim {(1 + a) / 3:.5f}), "
          f"variance {var:.5f} (camsim {(1 - a + a * a) / 18:.5f}; column binning adds "
          f"{(per_tau * 2 / w / 1.8) ** 2 / 12:.1e})")


PROBES = {"emission_scale": emission_scale, "one_sided": one_sided, "pixel_centre": pixel_centre,
          "shutter_tables": shutter_tables, "shutter_table_model": shutter_table_model,
          "rolling_rows": rolling_rows, "table_ends": table_ends,
          "compensated_sweep": compensated_sweep}

if __name__ == "__main__":
    print("Blender", bpy.app.version_string)
    for name in sys.argv[1:] or PROBES:
        PROBES[name]()
