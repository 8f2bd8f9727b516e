"""Shared helpers for camsim's Mitsuba 3 validation scripts (render_refs.py, coc_table.py, bench).

Scenes always go through camsim's own exporter (`camsim export mitsuba`), so these scripts test the
exporter as well as Mitsuba.
"""
import hashlib
import importlib.util
import os
import subprocess
import sys
import tempfile

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def camsim_binary():
    """The camsim binary: $CAMSIM, else target/release or target/debug (built if missing)."""
    env = os.environ.get("CAMSIM")
    if env:
        return env
    for profile in ("release", "debug"):
        path = os.path.join(REPO, "target", profile, "camsim")
        if os.path.exists(path):
            return path
    subprocess.run(["cargo", "build", "--quiet"], cwd=REPO, check=True)
    return os.path.join(REPO, "target", "debug", "camsim")


def export_dict_module(scene_path):
    """Run `camsim export mitsuba SCENE --format dict` and import the generated module."""
    # A fresh path in a fresh folder: camsim replaces only files it wrote, not an empty temp file.
    folder = tempfile.mkdtemp(prefix="camsim_export")
    out = os.path.join(folder, "scene.py")
    subprocess.run([camsim_binary(), "export", "mitsuba", scene_path, "--format", "dict", "--out", out],
                   check=True)
    spec = importlib.util.spec_from_file_location("camsim_export_%d" % abs(hash(scene_path)), out)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    os.unlink(out)
    os.rmdir(folder)
    return mod


def batch_seed(base, k):
    """Seed of batch k: hashed far apart. Mitsuba's scalar renderer seeds each image block from the
    sampler seed plus the block index, so consecutive seeds (base + k) would reuse one another's
    random streams in neighbouring blocks and correlate the batches."""
    return (base * 1000003 + (k + 1) * 2654435761) % (1 << 31)


def set_spp_seed(scene_dict, spp, seed):
    sampler = scene_dict["sensor"]["sampler"]
    sampler["sample_count"] = int(spp)
    sampler["seed"] = int(seed)
    return scene_dict


def sha256(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def write_exr(path, channels, names):
    """Write float32 channels (list of HxW arrays) as one EXR via Mitsuba's Bitmap, atomically."""
    import mitsuba as mi
    import numpy as np
    data = np.stack([np.asarray(c, dtype=np.float32) for c in channels], axis=-1)
    bmp = mi.Bitmap(data, channel_names=names)
    tmp = path + ".tmp.exr"
    bmp.write(tmp)
    os.replace(tmp, path)
