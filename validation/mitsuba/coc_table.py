#!/usr/bin/env python3
"""CoC equivalence table: Mitsuba 3 thin-lens blur, measured, vs camsim's, the seed's and the shader CoC.

For each configuration (focal length, f-number, focus S1, object depth S2) and each framing
(physical: exported fov from the image distance v; focal_length: fov from f), two scenes are written
as camsim JSON, exported with `camsim export mitsuba`, and rendered by Mitsuba (scalar_rgb,
independent sampler, box filter) in a film crop around the optical axis:
  point: a small fronto-parallel emitting disk on the axis at S2. Its image is the uniform blur disk
         (diameter c) convolved with the emitter's own image (diameter d_e) and the pixel box, so the
         radial second moment about the axis is M = c²/8 + d_e²/8 + 1/6 px², and
         c_point = sqrt(8·(M − 1/6) − d_e²).
  edge:  a large emitting rectangle at S2 covering world x > 0 (image left of the axis). The
         difference of adjacent column means is the line-spread function convolved with two pixel
         boxes, variance V = c²/16 + 1/6 px² about the axis, so c_edge = sqrt(16·(V − 1/6)).
Each render is BATCHES independent renders (seeds common.batch_seed(SEED, k)); the standard error of each measured
diameter is the spread of the per-batch diameters / sqrt(BATCHES).

The width in pixels is chosen per row so that camsim's predicted blur is ~TARGET_PX (it only sets the
scale; every formula is compared in the same pixels). Writes validation/coc_table.csv and .md.
"""
import csv
import json
import math
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
import common  # noqa: E402

VARIANT = "scalar_rgb"
SPP = 4096
BATCHES = 16
SEED = 7100
TARGET_PX = 32.0
MAX_WIDTH = 16000
SENSOR_WIDTH_MM = 36.0
EMITTER_FRACTION = 0.3  # emitter image diameter / predicted blur diameter
MARGIN_PX = 4

# (focal length mm, f-number, focus S1 m, object depth S2 m)
CONFIGS = [
    (24, 1.4, 0.3, 0.2), (24, 2.8, 0.3, 0.6), (24, 16, 10.0, 0.5), (24, 8, 20.0, 1.0),
    (35, 2, 1.0, 0.5), (35, 5.6, 3.0, 10.0), (35, 11, 5.0, 1.2), (35, 1.4, 20.0, 5.0),
    (50, 1.4, 2.0, 1.2), (50, 2, 2.0, 5.0), (50, 4, 0.5, 0.3), (50, 8, 8.0, 2.0), (50, 16, 1.0, 0.4),
    (85, 1.4, 0.3, 0.25), (85, 2, 0.3, 0.4), (85, 2.8, 5.0, 2.0), (85, 4, 3.0, 20.0),
    (135, 2.8, 0.3, 0.28), (135, 2.8, 0.3, 0.33), (135, 5.6, 0.5, 0.45), (135, 5.6, 0.5, 0.6),
    (135, 4, 10.0, 5.0),
    (200, 4, 0.45, 0.42), (200, 4, 0.45, 0.5), (200, 8, 0.8, 0.7), (200, 8, 0.8, 1.0),
    (200, 2.8, 20.0, 10.0), (200, 16, 3.0, 6.0),
]


def formulas_px(f_mm, n, s1, s2, framing, width_px):
    """Unsigned blur diameters in px: camsim (Framing::signed_coc_px), seed variant, shader form."""
    f = f_mm * 1e-3
    a = f / n
    w = SENSOR_WIDTH_MM * 1e-3
    px = width_px / w
    camsim = a * f * (s2 - s1) / (s2 * (s1 - f))
    if framing == "focal_length":
        camsim *= f / (f * s1 / (s1 - f))
    seed = abs(s2 - s1) * a * f / (s1 * (s2 - f))
    shader = (a * f / (s1 - f)) * abs(s2 - s1) / s2
    return abs(camsim) * px, seed * px, shader * px


def px_per_tan(f_mm, s1, framing, width_px):
    f = f_mm * 1e-3
    d = f * s1 / (s1 - f) if framing == "physical" else f
    return width_px * d / (SENSOR_WIDTH_MM * 1e-3)


def scene_json(f_mm, n, s1, width_px, objects):
    return {"version": 2,
            "camera": {"resolution_px": [width_px, width_px], "sensor_width_mm": SENSOR_WIDTH_MM,
                       "focal_length_mm": f_mm, "f_number": n, "focus_distance_m": s1,
                       "aperture": {"shape": "circle"}, "position_m": [0, 0, 0],
                       "look_at_m": [0, 0, 1], "up": [0, 1, 0]},
            "background": [0, 0, 0], "objects": objects,
            "render": {"spp": SPP // BATCHES, "seed": SEED, "sampler": "independent"}}


def render_crop(scene, framing, crop_w, crop_h):
    """Export through camsim, crop the film about the centre, render BATCHES times -> (K, h, w)."""
    import mitsuba as mi
    import numpy as np
    scene["camera"]["framing"] = framing
    path = tempfile.NamedTemporaryFile(suffix=".json", delete=False, mode="w")
    json.dump(scene, path)
    path.close()
    mod = common.export_dict_module(path.name)
    os.unlink(path.name)
    width = scene["camera"]["resolution_px"][0]
    out = []
    for k in range(BATCHES):
        d = common.set_spp_seed(mod.scene_dict(), SPP // BATCHES, common.batch_seed(SEED, k))
        film = d["sensor"]["film"]
        film.update({"crop_offset_x": (width - crop_w) // 2, "crop_offset_y": (width - crop_h) // 2,
                     "crop_width": crop_w, "crop_height": crop_h})
        img = np.array(mi.render(mi.load_dict(d)), dtype=np.float64)
        out.append(img[..., :3].mean(axis=-1))
    return np.stack(out)


def point_diameter(img, d_e):
    import numpy as np
    h, w = img.shape
    y, x = np.mgrid[0:h, 0:w]
    r2 = (x + 0.5 - w / 2) ** 2 + (y + 0.5 - h / 2) ** 2
    m = (img * r2).sum() / img.sum()
    return math.sqrt(max(8 * (m - 1 / 6) - d_e ** 2, 0.0))


def edge_diameter(img):
    import numpy as np
    prof = img.mean(axis=0)
    d = prof[1:] - prof[:-1]
    x = np.arange(1, len(prof)) - len(prof) / 2
    v = (d * x ** 2).sum() / d.sum()
    return math.sqrt(max(16 * (v - 1 / 6), 0.0))


def measure(batches, fn):
    import numpy as np
    pooled = fn(batches.mean(axis=0))
    each = np.array([fn(b) for b in batches])
    return pooled, each.std(ddof=1) / math.sqrt(len(each))


def row(cfg, framing):
    f_mm, n, s1, s2 = cfg
    unit = formulas_px(f_mm, n, s1, s2, framing, 1.0)[0]
    width = int(min(MAX_WIDTH, max(64, 2 * round(TARGET_PX / unit / 2))))
    camsim, seed, shader = formulas_px(f_mm, n, s1, s2, framing, width)
    k = px_per_tan(f_mm, s1, framing, width)
    d_e = EMITTER_FRACTION * camsim
    r_e = d_e * s2 / (2 * k)
    crop = 2 * math.ceil((max(camsim, seed, shader) * 1.15 + d_e) / 2 + MARGIN_PX)
    half = (crop / 2 + 2) * 20 * s2 / k
    point = [{"type": "disk", "center_m": [0, 0, s2], "normal": [0, 0, -1], "radius_m": r_e,
              "emission": [1, 1, 1]}]
    edge = [{"type": "rectangle", "center_m": [half, 0, s2], "u_m": [half, 0, 0], "v_m": [0, -half, 0],
             "emission": [1, 1, 1]}]
    pb = render_crop(scene_json(f_mm, n, s1, width, point), framing, crop, crop)
    eb = render_crop(scene_json(f_mm, n, s1, width, edge), framing, crop, 16)
    cp, cp_se = measure(pb, lambda im: point_diameter(im, d_e))
    ce, ce_se = measure(eb, edge_diameter)
    return {"framing": framing, "focal_length_mm": f_mm, "f_number": n, "focus_m": s1, "depth_m": s2,
            "side": "behind" if s2 > s1 else "front", "near_macro": 2 * f_mm * 1e-3 <= s1 <= 4 * f_mm * 1e-3,
            "width_px": width, "sensor_width_mm": SENSOR_WIDTH_MM, "emitter_image_px": d_e,
            "point_px": cp, "point_se_px": cp_se, "edge_px": ce, "edge_se_px": ce_se,
            "camsim_px": camsim, "seed_px": seed, "shader_px": shader, "spp": SPP}


def main():
    import mitsuba as mi
    mi.set_variant(VARIANT)
    rows = []
    t0 = time.time()
    for cfg in CONFIGS:
        for framing in ("physical", "focal_length"):
            r = row(cfg, framing)
            rows.append(r)
            print(f"{framing:12s} f={cfg[0]:>3} N={cfg[1]:<4} S1={cfg[2]:<5} S2={cfg[3]:<5} W={r['width_px']:>5}"
                  f" point {r['point_px']:.3f}±{r['point_se_px']:.3f} edge {r['edge_px']:.3f}±{r['edge_se_px']:.3f}"
                  f" camsim {r['camsim_px']:.3f} seed {r['seed_px']:.3f} shader {r['shader_px']:.3f}"
                  f"  [{time.time() - t0:.0f} s]", flush=True)
    out_csv = os.path.join(common.REPO, "validation", "coc_table.csv")
    keys = list(rows[0].keys())
    with open(out_csv + ".tmp", "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (f"{v:.6g}" if isinstance(v, float) else v) for k, v in r.items()})
    os.replace(out_csv + ".tmp", out_csv)
    write_markdown(rows, mi.__version__)


def rel(pred, meas):
    return (pred - meas) / meas


def write_markdown(rows, version):
    lines = [
        "# CoC equivalence: Mitsuba 3 thin-lens blur vs camsim, the seed variant and the shader form",
        "",
        f"Generated by `validation/mitsuba/coc_table.py` (Mitsuba {version}, `{VARIANT}`, {SPP} spp in "
        f"{BATCHES} batches, independent sampler, box filter), every scene exported by `camsim export mitsuba`.",
        "Checked by `cargo test --test integration mitsuba_coc_table::` (recomputes the formulas from the stored CSV).",
        "",
        "- **Framing** per row: `physical` = exported fov from the image distance v (camsim's default);",
        "  `focal_length` = fov from f (Mitsuba/pbrt/Cycles' usual framing).",
        "- **Measured**: `point` = blur diameter from the radial second moment of a small on-axis emitter",
        "  (its own image and the pixel box removed); `edge` = from the variance of a defocused edge's",
        "  line-spread function. ± is one standard error from the batch spread.",
        "- **Formulas** (unsigned, px): camsim = `Framing::signed_coc_px`; seed = `seed_variant_coc_m`·W/w;",
        "  shader = `shader_coc(shader_aperture_size_m, S2, S1)`·W/w (apertureSize = A·f/(S1−f)).",
        "- Relative errors are against the point measurement.",
        "",
        "| framing | f mm | N | S1 m | S2 m | side | W px | point px | edge px | camsim px | err | seed px | err | shader px | err |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    worst = {"camsim": 0.0, "seed": 0.0, "shader": 0.0}
    for r in rows:
        errs = {k: rel(r[k + "_px"], r["point_px"]) for k in worst}
        for k in worst:
            worst[k] = max(worst[k], abs(errs[k]))
        lines.append(
            f"| {r['framing']} | {r['focal_length_mm']} | {r['f_number']} | {r['focus_m']} | {r['depth_m']} | "
            f"{r['side']}{' (macro)' if r['near_macro'] else ''} | {r['width_px']} | "
            f"{r['point_px']:.3f} ± {r['point_se_px']:.3f} | {r['edge_px']:.3f} ± {r['edge_se_px']:.3f} | "
            f"{r['camsim_px']:.3f} | {100 * errs['camsim']:+.2f}% | {r['seed_px']:.3f} | {100 * errs['seed']:+.1f}% | "
            f"{r['shader_px']:.3f} | {100 * errs['shader']:+.1f}% |")
    lines += ["", "**Worst |relative error| over all rows:** "
              + ", ".join(f"{k} {100 * v:.2f}%" for k, v in worst.items()), ""]
    path = os.path.join(common.REPO, "validation", "coc_table.md")
    with open(path + ".tmp", "w") as fh:
        fh.write("\n".join(lines))
    os.replace(path + ".tmp", path)


if __name__ == "__main__":
    main()
