#!/usr/bin/env python3
"""The Cycles export round trip (issue 22 A), every step through camsim's CLI:

  camsim export cycles SCENE --format bpy   ->  Blender 5.0.1 Cycles renders the exported script
  camsim oracle SCENE                       ->  the exact expected image
  camsim check-image --replicates --expected oracle.exr SCENE render_*.exr

for the correct export and for twins whose *exported file* is wrong (the description's
`aperture_fstop` edited after export, as an exporter bug would write it; the scene is unchanged,
so the oracle is the correct scene's). The correct export must pass, the twins must fail.

Cycles samples with a low-discrepancy pattern, so the images are K independent replicates (one
seed each) judged with `--replicates`, valid for any unbiased sampler (papers/replicate-judge.md).

Stores the renders in data/cycles/roundtrip/NAME/VARIANT_K.exr (R, G, B float32, ZIP, row 0 at
the top) with data/cycles/roundtrip/manifest.json (seeds, spp, sha256s, Blender version, render
times), and the verdicts (exit code and `--json` of each check-image) in
validation/cycles/roundtrip.json. The Rust test `cycles_roundtrip` (crates/camsim-cli/tests)
re-judges the stored renders with the CLI.

Usage: validation/cycles/roundtrip.sh   (creates the venv, builds camsim, runs this)
       CYCLES_THREADS (default 1) sets Blender's threads.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import render_refs as rr  # noqa: E402  (the exporter call, the script edit, the batch renderer)

rr.THREADS = int(os.environ.get("CYCLES_THREADS", "1"))
SCENE = "cycles_pentagon_bokeh"
SPP = 256
REPLICATES = 8
SEED = 20261225
OUT = os.path.join(rr.REPO, "data", "cycles", "roundtrip")
VERDICTS = os.path.join(HERE, "roundtrip.json")


def scale_fstop(factor):
    """The exported f-stop divided by `factor`: the aperture diameter × factor."""
    def edit(desc):
        desc["camera"]["aperture_fstop"] = desc["camera"]["aperture_fstop"] / factor
    return edit


# (variant, what is wrong in the exported file, edit of the exported description, must pass)
VARIANTS = [
    ("correct", "nothing", None, True),
    ("fstop_over_1.10", "aperture_fstop / 1.10 (aperture diameter x 1.10)", scale_fstop(1.10), False),
    ("fstop_over_1.03", "aperture_fstop / 1.03 (aperture diameter x 1.03)", scale_fstop(1.03), False),
]


def camsim(*args):
    return subprocess.run([rr.camsim_binary(), *args], capture_output=True, text=True)


def render_variant(index, variant, edit, scene_path, out_dir, final_dir):
    seeds = [rr.batch_seed(SEED + 64 * index, k) for k in range(REPLICATES)]
    script = rr.export_script(scene_path)
    exporter_version = rr.exporter_version_of(script)
    if edit is not None:
        rr.edit_export(script, edit)
    t0 = time.time()
    with tempfile.TemporaryDirectory() as work:
        images = rr.render_batches(script, SPP, seeds, work)
    seconds = time.time() - t0
    rr.remove_script(script)
    files = []
    for k, img in enumerate(images):
        name = f"{variant}_{k}.exr"
        exr = os.path.join(out_dir, name)
        rr.write_exr(exr, [img[..., i] for i in range(3)], ["R", "G", "B"])
        files.append({"exr": os.path.relpath(os.path.join(final_dir, name), rr.REPO),
                      "exr_sha256": rr.sha256(exr)})
    print(f"{variant}: {REPLICATES} x {SPP} spp in {seconds:.1f} s", flush=True)
    return {"seeds": seeds, "files": files, "exporter_version": exporter_version,
            "render_seconds": round(seconds, 2),
            "loadavg": open("/proc/loadavg").read().split()[0]}


def judge(scene_path, oracle, files):
    r = camsim("check-image", "--replicates", "--spp", str(SPP), "--expected", oracle,
               "--json", scene_path, *[os.path.join(rr.REPO, f["exr"]) for f in files])
    if r.returncode not in (0, 1):
        sys.exit(f"check-image failed (exit {r.returncode}): {r.stderr}")
    return r.returncode, json.loads(r.stdout)


def write_json(path, value):
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(value, f, indent=2, sort_keys=True)
        f.write("\n")
    os.replace(tmp, path)


def main():
    import bpy
    scene_path = os.path.join(rr.REPO, "data", "scenes", SCENE + ".json")
    # Render into a staging folder and swap it in whole: a run cut off midway leaves the
    # committed renders and their manifest as they were.
    staging = OUT + ".new"
    shutil.rmtree(staging, ignore_errors=True)
    out_dir = os.path.join(staging, SCENE)
    os.makedirs(out_dir)
    manifest = {"scene": os.path.relpath(scene_path, rr.REPO), "scene_sha256": rr.sha256(scene_path),
                "spp": SPP, "replicates": REPLICATES, "threads": rr.THREADS,
                "blender_version": bpy.app.version_string, "variants": {}}
    for i, (variant, change, edit, _) in enumerate(VARIANTS):
        entry = render_variant(i, variant, edit, scene_path, out_dir, os.path.join(OUT, SCENE))
        manifest["variants"][variant] = {"change_in_export": change, **entry}
    write_json(os.path.join(staging, "manifest.json"), manifest)
    old = OUT + ".old"
    shutil.rmtree(old, ignore_errors=True)
    if os.path.exists(OUT):
        os.replace(OUT, old)
    os.replace(staging, OUT)
    shutil.rmtree(old, ignore_errors=True)

    verdicts = {"scene": manifest["scene"], "spp": SPP, "replicates": REPLICATES, "variants": {}}
    failures = []
    with tempfile.TemporaryDirectory() as work:
        oracle = os.path.join(work, "oracle.exr")
        r = camsim("oracle", scene_path, "--out", oracle)
        if r.returncode != 0:
            sys.exit(f"camsim oracle failed: {r.stderr}")
        for variant, change, _, must_pass in VARIANTS:
            code, report = judge(scene_path, oracle, manifest["variants"][variant]["files"])
            verdicts["variants"][variant] = {"change_in_export": change, "must_pass": must_pass,
                                             "exit_code": code, "check_image": report}
            print(f"{variant}: check-image exit {code} ({'PASS' if code == 0 else 'FAIL'})",
                  flush=True)
            if (code == 0) != must_pass:
                failures.append(variant)
    write_json(VERDICTS, verdicts)
    if failures:
        sys.exit(f"roundtrip.py: unexpected verdict for {', '.join(failures)}")


if __name__ == "__main__":
    main()
