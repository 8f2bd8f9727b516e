#!/usr/bin/env python3
"""Write the benchmark suite, data/scenes/bench/*.json: one scene per thing a renderer can be slow at.

    python3 validation/bench/make_scenes.py        # rewrites data/scenes/bench/

The files are committed; this script is their single source (the many-objects scene is generated,
and a scene-format change is made here once). Every scene is about 256² px and renders with
`camsim render` as it stands; `layers`, `polygon_squeeze` and `motion_curved` are in the exact
oracle's class (fronto-parallel rectangles, no vignetting), so `camsim oracle` gives their exact
expected image.
"""
import json
import os

HERE = os.path.dirname(os.path.abspath(__file__))
OUT = os.path.join(HERE, "..", "..", "data", "scenes", "bench")


def camera(w=256, h=256, f_number=2.0, focus_m=2.0, **extra):
    cam = {
        "resolution_px": [w, h], "sensor_width_mm": 36.0, "focal_length_mm": 50.0,
        "f_number": f_number, "focus_distance_m": focus_m, "framing": "physical",
        "focus_surface": "plane", "aperture": {"shape": "circle"},
        "position_m": [0, 0, 0], "look_at_m": [0, 0, 1], "up": [0, 1, 0],
    }
    cam.update(extra)
    return cam


def facing_rect(x, y, z, half_w, half_h, emission, **extra):
    """A rectangle at depth z facing the camera (normal u × v = −z)."""
    r = {"type": "rectangle", "center_m": [x, y, z], "u_m": [half_w, 0, 0], "v_m": [0, -half_h, 0],
         "emission": emission}
    r.update(extra)
    return r


def render(spp=256, sampler="sobol", seed=0):
    return {"spp": spp, "seed": seed, "sampler": sampler}


def checker(c0, c1, size_m):
    return {"checkerboard": {"color0": c0, "color1": c1, "size_m": size_m}}


# Five layers at 0.8–6 m that overlap on screen (occlusion), in front of and behind the 2 m focus.
LAYERS = [
    facing_rect(0.0, 0.0, 6.0, 3.0, 2.4, checker([0.1, 0.1, 0.1], [0.9, 0.9, 0.9], 0.3)),
    facing_rect(-0.35, 0.15, 3.5, 0.6, 0.45, [0.2, 0.6, 1.0]),
    facing_rect(0.2, -0.1, 2.0, 0.25, 0.3, checker([1.0, 0.3, 0.2], [0.2, 0.2, 0.2], 0.05)),
    facing_rect(0.12, 0.12, 1.2, 0.08, 0.06, [1.0, 0.9, 0.3]),
    facing_rect(-0.1, -0.09, 0.8, 0.05, 0.03, [0.3, 1.0, 0.4]),
]


def scenes():
    yield "layers", {
        "camera": camera(256, 192),
        "background": [0.05, 0.05, 0.08],
        "objects": LAYERS,
        "render": render(),
    }
    yield "spheres_disks", {
        "camera": camera(f_number=2.8, focus_m=3.0),
        "background": [0.02, 0.02, 0.02],
        "objects": [
            {"type": "sphere", "center_m": [0.5 * (i - 2), 0.25 * (i % 2), 2.0 + 0.8 * i],
             "radius_m": 0.12 + 0.03 * i, "emission": [0.3 + 0.15 * i, 0.8 - 0.1 * i, 0.5]}
            for i in range(5)
        ] + [
            {"type": "disk", "center_m": [0.4 * (i - 1.5), -0.35, 1.5 + 1.2 * i],
             "normal": [0.2 * (i - 1.5), 0.3, -1], "radius_m": 0.15, "emission": [0.9, 0.4, 0.2 + 0.2 * i]}
            for i in range(4)
        ],
        "render": render(),
    }
    yield "sdf", {
        "camera": camera(f_number=4.0, focus_m=2.5),
        "background": [0.05, 0.05, 0.05],
        "objects": [
            {"type": "sdf", "emission": [0.8, 0.6, 0.3], "sdf": {
                "type": "smooth_union", "blend_m": 0.15, "children": [
                    {"type": "sphere", "center_m": [-0.2, 0.0, 2.5], "radius_m": 0.3},
                    {"type": "sphere", "center_m": [0.25, 0.1, 2.7], "radius_m": 0.25},
                    {"type": "box", "center_m": [0.0, -0.3, 2.6], "half_extents_m": [0.4, 0.08, 0.3]},
                ]}},
            facing_rect(0.0, 0.0, 5.0, 2.5, 2.5, checker([0.2, 0.2, 0.25], [0.5, 0.5, 0.55], 0.4)),
        ],
        "render": render(),
    }
    yield "polygon_squeeze", {
        "camera": camera(256, 192, f_number=1.8,
                         aperture={"shape": "polygon", "blades": 6, "rotation_deg": 15, "squeeze": 1.5}),
        "background": [0.05, 0.05, 0.08],
        "objects": LAYERS,
        "render": render(),
    }
    yield "motion_curved", {
        "camera": camera(256, 192, f_number=2.8,
                         shutter={"open_s": 0.0, "close_s": 0.02,
                                  "curve": {"type": "tabulated", "values": [0.0, 1.0, 0.6, 0.9, 0.2]}}),
        "background": [0.05, 0.05, 0.08],
        "objects": [
            LAYERS[0],
            facing_rect(-0.35, 0.15, 3.5, 0.6, 0.45, [0.2, 0.6, 1.0], velocity_m_per_s=[8.0, 0.0, 0.0]),
            facing_rect(0.2, -0.1, 2.0, 0.25, 0.3, checker([1.0, 0.3, 0.2], [0.2, 0.2, 0.2], 0.05),
                        velocity_m_per_s=[-3.0, 2.0, 0.0]),
            facing_rect(0.12, 0.12, 1.2, 0.08, 0.06, [1.0, 0.9, 0.3], velocity_m_per_s=[0.0, -2.5, 0.0]),
        ],
        "render": render(),
    }
    yield "lambert_lights", {
        "camera": camera(f_number=2.8, focus_m=3.0, position_m=[0, 0.6, -0.5], look_at_m=[0, 0.1, 3.0]),
        "background": [0.0, 0.0, 0.0],
        "objects": [
            {"type": "plane", "point_m": [0, -0.4, 0], "normal": [0, 1, 0],
             "albedo": checker([0.7, 0.7, 0.7], [0.3, 0.3, 0.3], 0.5)},
            {"type": "sphere", "center_m": [-0.5, 0.0, 3.0], "radius_m": 0.4, "albedo": [0.8, 0.3, 0.2]},
            {"type": "box", "center_m": [0.6, -0.1, 3.5], "half_extents_m": [0.3, 0.3, 0.3], "albedo": [0.2, 0.5, 0.8]},
            {"type": "sphere", "center_m": [0.1, -0.2, 2.2], "radius_m": 0.2, "albedo": [0.9, 0.9, 0.9]},
        ],
        "lights": [
            {"type": "point", "position_m": [1.5, 2.0, 1.0], "intensity": [6.0, 6.0, 5.0]},
            {"type": "rectangle", "center_m": [-1.0, 1.5, 3.0], "u_m": [0.4, 0, 0], "v_m": [0, 0, 0.4],
             "radiance": [4.0, 4.0, 4.0]},
        ],
        "render": render(),
    }
    # lambert_lights in the shapes Mitsuba 3 expresses (camsim export mitsuba writes it): the
    # infinite plane a finite floor rectangle, the box a sphere; the same lights.
    yield "lambert_spheres", {
        "camera": camera(f_number=2.8, focus_m=3.0, position_m=[0, 0.6, -0.5], look_at_m=[0, 0.1, 3.0]),
        "background": [0.0, 0.0, 0.0],
        "objects": [
            {"type": "rectangle", "center_m": [0, -0.4, 4.0], "u_m": [4.0, 0, 0], "v_m": [0, 0, -5.0],
             "albedo": checker([0.7, 0.7, 0.7], [0.3, 0.3, 0.3], 0.5)},
            {"type": "sphere", "center_m": [-0.5, 0.0, 3.0], "radius_m": 0.4, "albedo": [0.8, 0.3, 0.2]},
            {"type": "sphere", "center_m": [0.6, -0.1, 3.5], "radius_m": 0.3, "albedo": [0.2, 0.5, 0.8]},
            {"type": "sphere", "center_m": [0.1, -0.2, 2.2], "radius_m": 0.2, "albedo": [0.9, 0.9, 0.9]},
        ],
        "lights": [
            {"type": "point", "position_m": [1.5, 2.0, 1.0], "intensity": [6.0, 6.0, 5.0]},
            {"type": "rectangle", "center_m": [-1.0, 1.5, 3.0], "u_m": [0.4, 0, 0], "v_m": [0, 0, 0.4],
             "radiance": [4.0, 4.0, 4.0]},
        ],
        "render": render(),
    }
    # 32 × 32 × 1.25 ≈ 1280 small spheres on a tilted lattice in depth: a flat list costs O(n) per ray.
    spheres = []
    for j in range(32):
        for i in range(40):
            z = 2.0 + 0.1 * j + 0.05 * (i % 5)
            x = (i - 19.5) * 0.045 * z / 2.0
            y = (j - 15.5) * 0.04 * z / 2.0
            spheres.append({"type": "sphere", "center_m": [round(x, 5), round(y, 5), round(z, 5)],
                            "radius_m": 0.012 * z / 2.0,
                            "emission": [round(0.3 + 0.7 * (i % 7) / 6, 3), round(0.3 + 0.7 * (j % 5) / 4, 3), 0.6]})
    yield "many_spheres", {
        "camera": camera(f_number=2.8, focus_m=3.0),
        "background": [0.02, 0.02, 0.03],
        "objects": spheres,
        "render": render(),
    }


def main():
    os.makedirs(OUT, exist_ok=True)
    for name, scene in scenes():
        scene = {"version": 2, **scene}  # scene format 2 (docs/scene-format.md)
        with open(os.path.join(OUT, name + ".json"), "w") as f:
            json.dump(scene, f, indent=1)
            f.write("\n")
        print(f"{name}: {len(scene['objects'])} objects")


if __name__ == "__main__":
    main()
