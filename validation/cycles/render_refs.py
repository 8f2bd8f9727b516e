#!/usr/bin/env python3
"""Render camsim's stored Blender/Cycles reference images (results go to data/cycles/).

For every data/scenes/cycles_*.json: export with `camsim export cycles --format bpy` (so the
exporter is what is tested), build the scene with Blender's Python, render BATCHES independent
Cycles renders (seeds batch_seed(SEED, k)) of SPP/BATCHES samples each on the CPU, and store
  data/cycles/NAME.exr  channels R, G, B (mean over all SPP samples) and R.var, G.var, B.var
                        (variance of that mean from the spread of the batch means: s²/BATCHES),
                        float32, ZIP-compressed, row 0 at the top.
Writes data/cycles/manifest.json with the Blender version, spp, batches, seeds, the scene's and the
image's sha256, the exporter version, the threads used and each scene's render time.

Replicate sets (REPLICATE_SETS, for the replicate judge, papers/replicate-judge.md): per set K
independent single renders of SPP samples at K seeds (Blender's default sampling pattern), of the
scene and of each twin (the scene with one camera parameter changed), stored as
  data/cycles/replicates/SET/VARIANT_K.exr  channels R, G, B, float32, ZIP, row 0 at the top,
with their sha256, seeds and the twin's change under "replicates" in manifest.json.

Usage: validation/cycles/regenerate.sh [NAME ...]   (creates the venv, builds camsim, runs this)
       NAME is a reference (data/scenes/NAME.json) or a replicate set (REPLICATE_SETS); default all.
       CYCLES_REPLICATE_OUT=DIR [CYCLES_REPLICATE_SPP=N] regenerate.sh SET: the set at N spp into
       DIR (not data/, no manifest), for the spp ladder in papers/cycles-conventions.md.
"""
import hashlib
import json
import os
import runpy
import subprocess
import sys
import tempfile
import time

import numpy as np

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
OUT = os.path.join(REPO, "data", "cycles")
SPP = 4096
BATCHES = 32
SEED = 20261215
THREADS = int(os.environ.get("CYCLES_THREADS", "2"))
REPLICATE_SEED = 20261224
REPLICATE_PREFIX = "cycles_replicates_"


def faster_aperture(j, scale):
    """Aperture diameter × scale (f-number / scale)."""
    j["camera"]["f_number"] = j["camera"]["f_number"] / scale


def turned_blades(j, deg):
    j["camera"]["aperture"]["rotation_deg"] = j["camera"]["aperture"]["rotation_deg"] + deg


def uncompensated_shutter(desc):
    """The export before exporter version 2: the curve as drawn over the open interval, without
    the compensation of Cycles' shutter table (papers/cycles-conventions.md, difference 5)."""
    m, t = desc["motion"], desc["motion"]["shutter_table"]
    open_s = m["time_start_s"] - t["unit_time_at_tau0"] * m["seconds_per_frame"] / t["unit_time_per_tau"]
    exposure_s = m["seconds_per_frame"] / t["unit_time_per_tau"]
    m["curve_points"] = t["drawn_curve_points"]
    m["time_start_s"], m["seconds_per_frame"] = open_s, exposure_s
    for o in desc["objects"]:
        if o.get("location_end_m") is not None:
            # Positions at the new τ = 0 and 1 along the same straight motion.
            a, b = np.array(o["location_m"]), np.array(o["location_end_m"])
            v = (b - a) / t["unit_time_per_tau"]
            start = a - t["unit_time_at_tau0"] * v
            o["location_m"], o["location_end_m"] = start.tolist(), (start + v).tolist()


# Replicate sets: scene, replicates K, spp per replicate, twins (name, change, edit of the scene
# and, optionally, of the exported description).
# The spp and K are chosen so the twins are near the judge's threshold (papers/cycles-conventions.md).
REPLICATE_SETS = {
    "motion_triangle": {
        "scene": "cycles_motion_triangle", "replicates": 8, "spp": 256,
        "twins": [("uncompensated", "the curve as drawn over the open interval (exporter version 1)",
                   None, uncompensated_shutter)]},
    "squeezed_polygon": {
        "scene": "cycles_replicates_polygon", "replicates": 8, "spp": 256,
        "twins": [("aperture_plus_3pct", "f_number / 1.03 (aperture diameter x 1.03)",
                   lambda j: faster_aperture(j, 1.03)),
                  ("rotation_plus_5deg", "aperture rotation_deg + 5",
                   lambda j: turned_blades(j, 5.0))]},
}


def camsim_binary():
    env = os.environ.get("CAMSIM")
    if env:
        return env
    for profile in ("release", "debug"):
        path = os.path.join(REPO, "target", profile, "camsim")
        if os.path.exists(path):
            return path
    subprocess.run(["cargo", "build", "--quiet", "--bin", "camsim"], cwd=REPO, check=True)
    return os.path.join(REPO, "target", "debug", "camsim")


def batch_seed(base, k):
    """Seeds hashed far apart (Cycles' seed is a 31-bit int)."""
    return (base * 1000003 + (k + 1) * 2654435761) % (1 << 31)


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def edit_export(script, edit):
    """Apply `edit` to the description inside an exported bpy script, in place."""
    with open(script) as f:
        text = f.read()
    head, rest = text.split("r'''", 1)
    body, tail = rest.split("'''", 1)
    desc = json.loads(body)
    edit(desc)
    with open(script, "w") as f:
        f.write(head + "r'''" + json.dumps(desc).replace("'", "\\u0027") + "'''" + tail)


def export_script(scene_path):
    """`camsim export cycles --format bpy` into a temp file (CAMSIM_EXPORT, if set, names the
    binary that exports; CAMSIM the one that renders). camsim refuses to replace a file it did
    not write, so the path is new, in a fresh directory (remove_script deletes both)."""
    out = os.path.join(tempfile.mkdtemp(), "scene.py")
    exporter = os.environ.get("CAMSIM_EXPORT") or camsim_binary()
    subprocess.run([exporter, "export", "cycles", scene_path, "--format", "bpy", "--out", out],
                   check=True)
    return out


def remove_script(script):
    os.unlink(script)
    os.rmdir(os.path.dirname(script))


def read_exr_rgb(path):
    import OpenEXR
    with OpenEXR.File(path) as f:
        ch = f.channels()
        if "RGB" in ch:
            return np.asarray(ch["RGB"].pixels, dtype=np.float64)
        return np.stack([np.asarray(ch[c].pixels, dtype=np.float64) for c in "RGB"], axis=-1)


def write_exr(path, arrays, names):
    """float32 channels, ZIP, atomically (temp file, then rename)."""
    import OpenEXR
    channels = {n: np.ascontiguousarray(a, dtype=np.float32) for n, a in zip(names, arrays)}
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    tmp = path + ".tmp.exr"
    with OpenEXR.File(header, channels) as f:
        f.write(tmp)
    os.replace(tmp, path)


def render_batches(script, spp_per_batch, seeds, workdir):
    """Build the exported scene and render one image per seed; returns (K, H, W, 3)."""
    import bpy
    runpy.run_path(script)
    scene = bpy.context.scene
    scene.cycles.samples = spp_per_batch
    scene.render.threads_mode = "FIXED"
    scene.render.threads = THREADS
    images = []
    for k, seed in enumerate(seeds):
        scene.cycles.seed = seed
        scene.render.filepath = os.path.join(workdir, f"batch{k}.exr")
        bpy.ops.render.render(write_still=True)
        images.append(read_exr_rgb(scene.render.filepath))
    return np.stack(images)


def exporter_version_of(script):
    with open(script) as f:
        return json.loads(f.read().split("r'''", 1)[1].split("'''", 1)[0])["exporter_version"]


def render_reference(name, scene_dir, seeds):
    """Render one reference (BATCHES batches, mean and variance of the mean); its manifest entry."""
    scene_path = os.path.join(scene_dir, name + ".json")
    script = export_script(scene_path)
    exporter_version = exporter_version_of(script)
    t0 = time.time()
    with tempfile.TemporaryDirectory() as work:
        b = render_batches(script, SPP // BATCHES, seeds, work)
    seconds = time.time() - t0
    remove_script(script)
    mean = b.mean(axis=0)
    var = b.var(axis=0, ddof=1) / BATCHES
    exr = os.path.join(OUT, name + ".exr")
    write_exr(exr, [mean[..., i] for i in range(3)] + [var[..., i] for i in range(3)],
              ["R", "G", "B", "R.var", "G.var", "B.var"])
    print(f"{name}: {mean.shape[1]}x{mean.shape[0]} {SPP} spp in {seconds:.1f} s", flush=True)
    return exporter_version, {
        "scene": "data/scenes/" + name + ".json", "scene_sha256": sha256(scene_path),
        "exr": "data/cycles/" + name + ".exr", "exr_sha256": sha256(exr),
        "width": int(mean.shape[1]), "height": int(mean.shape[0]),
        "render_seconds": round(seconds, 2), "loadavg": open("/proc/loadavg").read().split()[0]}


def replicate_seeds(set_index, variant_index, k):
    """Distinct seeds for every replicate of every variant of every set."""
    return [batch_seed(REPLICATE_SEED + 64 * set_index + variant_index, i) for i in range(k)]


def render_replicate_set(set_index, name, spec, scene_dir, out_root, spp=None):
    """Render the K replicates of the scene and of each twin into out_root/NAME/; the manifest
    entry (paths relative to the repo when out_root is in it)."""
    import bpy
    spp = spp or spec["spp"]
    scene_path = os.path.join(scene_dir, spec["scene"] + ".json")
    with open(scene_path) as f:
        scene_json = json.load(f)
    out_dir = os.path.join(out_root, name)
    os.makedirs(out_dir, exist_ok=True)
    variants = [("correct", "none", None, None)] + [tuple(t) + (None,) * (4 - len(t))
                                                    for t in spec["twins"]]
    entry = {"scene": os.path.relpath(scene_path, REPO), "scene_sha256": sha256(scene_path),
             "spp": spp, "replicates": spec["replicates"], "threads": THREADS,
             "blender_version": bpy.app.version_string, "variants": {}}
    for v, (variant, change, edit, export_edit) in enumerate(variants):
        seeds = replicate_seeds(set_index, v, spec["replicates"])
        with tempfile.TemporaryDirectory() as work:
            path = scene_path
            if edit is not None:
                twin = json.loads(json.dumps(scene_json))
                edit(twin)
                path = os.path.join(work, "twin.json")
                with open(path, "w") as f:
                    json.dump(twin, f)
            script = export_script(path)
            if export_edit is not None:
                edit_export(script, export_edit)
            entry["exporter_version"] = exporter_version_of(script)
            t0 = time.time()
            images = render_batches(script, spp, seeds, work)
            seconds = time.time() - t0
            remove_script(script)
        files = []
        for k, img in enumerate(images):
            exr = os.path.join(out_dir, f"{variant}_{k}.exr")
            write_exr(exr, [img[..., i] for i in range(3)], ["R", "G", "B"])
            files.append({"exr": os.path.relpath(exr, REPO), "exr_sha256": sha256(exr)})
        entry["width"], entry["height"] = int(images.shape[2]), int(images.shape[1])
        entry["variants"][variant] = {
            "change": change, "seeds": seeds, "files": files, "render_seconds": round(seconds, 2),
            "loadavg": open("/proc/loadavg").read().split()[0]}
        print(f"{name}/{variant}: {spec['replicates']} x {spp} spp in {seconds:.1f} s", flush=True)
    return entry


def main(names):
    import bpy
    os.makedirs(OUT, exist_ok=True)
    scene_dir = os.path.join(REPO, "data", "scenes")
    scenes = sorted(f[: -len(".json")] for f in os.listdir(scene_dir)
                    if f.startswith("cycles_") and f.endswith(".json")
                    and not f.startswith(REPLICATE_PREFIX))
    sets = list(REPLICATE_SETS)
    if names:
        unknown = sorted(set(names) - set(scenes) - set(sets))
        if unknown:
            sys.exit(f"render_refs.py: no data/scenes/{unknown[0]}.json and no replicate set "
                     f"{unknown[0]} (sets: {', '.join(sets)})")
        scenes = [n for n in names if n in scenes]
        sets = [n for n in names if n in REPLICATE_SETS]
    manifest_path = os.path.join(OUT, "manifest.json")
    manifest = {"references": {}}
    if os.path.exists(manifest_path):
        with open(manifest_path) as f:
            manifest = json.load(f)
    seeds = [batch_seed(SEED, k) for k in range(BATCHES)]
    if scenes:
        manifest.update({
            "blender_version": bpy.app.version_string, "renderer": "Cycles CPU", "spp": SPP,
            "batches": BATCHES, "seeds": seeds, "threads": THREADS,
            "sampling_pattern": "Blender's default, AUTOMATIC (the exporter does not set it)",
            "channels": "R,G,B = mean; R.var,G.var,B.var = variance of the mean (batch spread)",
            "film": "box filter 1 px, no denoising, no adaptive sampling, no clamping, max_bounces 0, "
                    "Standard view transform, exposure 0, float32 EXR"})
    for name in scenes:
        version, manifest["references"][name] = render_reference(name, scene_dir, seeds)
        manifest["exporter_version"] = version
    ladder_out = os.environ.get("CYCLES_REPLICATE_OUT")
    if ladder_out:
        # The spp ladder of papers/cycles-conventions.md: other spp, elsewhere, no manifest.
        spp = int(os.environ.get("CYCLES_REPLICATE_SPP", "0")) or None
        for name in sets:
            index = list(REPLICATE_SETS).index(name)
            render_replicate_set(index, name, REPLICATE_SETS[name], scene_dir, ladder_out, spp)
        return
    replicates = manifest.setdefault("replicates", {})
    for name in sets:
        index = list(REPLICATE_SETS).index(name)
        replicates[name] = render_replicate_set(index, name, REPLICATE_SETS[name], scene_dir,
                                                os.path.join(OUT, "replicates"))
    tmp = manifest_path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(manifest, f, indent=2, sort_keys=True)
        f.write("\n")
    os.replace(tmp, manifest_path)


if __name__ == "__main__":
    main(sys.argv[1:])
