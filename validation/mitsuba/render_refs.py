#!/usr/bin/env python3
"""Render camsim's stored Mitsuba 3 reference images (run ONCE; results go to data/mitsuba/).

For every data/scenes/mitsuba_*.json: export with `camsim export mitsuba`, render BATCHES independent
Mitsuba renders (seeds SEED+k) at SPP/BATCHES each, and store
  data/mitsuba/NAME.exr  channels R, G, B (mean over all SPP samples) and R.var, G.var, B.var
                         (variance of that mean, from the spread of the batch means: s²/BATCHES).
Mitsuba's `moment` integrator is not used: in the rgb variants it stores second moments of XYZ,
not of RGB. Writes data/mitsuba/manifest.json with versions, spp, seeds and sha256 of every file.

Usage: validation/mitsuba/regenerate.sh   (creates a venv, pip installs, runs this)
"""
import json
import os
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
import common  # noqa: E402

VARIANT = "scalar_rgb"
SPP = 4096
BATCHES = 32
SEED = 20261214
OUT = os.path.join(common.REPO, "data", "mitsuba")


def render_scene(scene_path):
    import mitsuba as mi
    import numpy as np
    mod = common.export_dict_module(scene_path)
    per = SPP // BATCHES
    batches = []
    for k in range(BATCHES):
        d = common.set_spp_seed(mod.scene_dict(), per, common.batch_seed(SEED, k))
        batches.append(np.array(mi.render(mi.load_dict(d)), dtype=np.float64))
    b = np.stack(batches)  # (K, H, W, 3)
    mean = b.mean(axis=0)
    var_of_mean = b.var(axis=0, ddof=1) / BATCHES
    return mean, var_of_mean, mod.EXPORTER_VERSION


def main():
    import mitsuba as mi
    mi.set_variant(VARIANT)
    os.makedirs(OUT, exist_ok=True)
    scenes = sorted(f for f in os.listdir(os.path.join(common.REPO, "data", "scenes"))
                    if f.startswith("mitsuba_") and f.endswith(".json"))
    manifest = {"mitsuba_version": mi.__version__, "variant": VARIANT, "spp": SPP,
                "batches": BATCHES, "seeds": [common.batch_seed(SEED, k) for k in range(BATCHES)], "sampler": "independent",
                "rfilter": "box", "integrator": "path max_depth=1",
                "channels": "R,G,B = mean; R.var,G.var,B.var = variance of the mean (batch spread)",
                "references": {}}
    for name in scenes:
        scene_path = os.path.join(common.REPO, "data", "scenes", name)
        t0 = time.time()
        mean, var, exporter_version = render_scene(scene_path)
        stem = name[: -len(".json")]
        exr = os.path.join(OUT, stem + ".exr")
        common.write_exr(exr, [mean[..., 0], mean[..., 1], mean[..., 2], var[..., 0], var[..., 1],
                               var[..., 2]], ["R", "G", "B", "R.var", "G.var", "B.var"])
        manifest["exporter_version"] = exporter_version
        manifest["references"][stem] = {
            "scene": "data/scenes/" + name, "scene_sha256": common.sha256(scene_path),
            "exr": "data/mitsuba/" + stem + ".exr", "exr_sha256": common.sha256(exr),
            "width": int(mean.shape[1]), "height": int(mean.shape[0]),
            "render_seconds": round(time.time() - t0, 2)}
        print(f"{stem}: {mean.shape[1]}x{mean.shape[0]} {SPP} spp in {time.time() - t0:.1f} s", flush=True)
    tmp = os.path.join(OUT, "manifest.json.tmp")
    with open(tmp, "w") as f:
        json.dump(manifest, f, indent=2, sort_keys=True)
        f.write("\n")
    os.replace(tmp, os.path.join(OUT, "manifest.json"))


if __name__ == "__main__":
    main()
