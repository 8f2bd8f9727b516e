#!/usr/bin/env python3
"""Check that `camsim export mitsuba --format xml` and `--format dict` describe the same scene:
render both at 16 spp with one seed and require bit-identical images. Usage: xml_vs_dict.py [SCENE...]
(default: every data/scenes/mitsuba_*.json). Exit 1 on a difference."""
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(__file__))
import common  # noqa: E402


def main():
    import mitsuba as mi
    import numpy as np
    mi.set_variant("scalar_rgb")
    scenes = sys.argv[1:] or sorted(
        os.path.join(common.REPO, "data", "scenes", f)
        for f in os.listdir(os.path.join(common.REPO, "data", "scenes"))
        if f.startswith("mitsuba_") and f.endswith(".json"))
    bad = 0
    for s in scenes:
        xml = tempfile.NamedTemporaryFile(suffix=".xml", delete=False).name
        subprocess.run([common.camsim_binary(), "export", "mitsuba", s, "--format", "xml", "--out", xml], check=True)
        a = np.array(mi.render(mi.load_dict(common.export_dict_module(s).scene_dict()), spp=16, seed=3))
        b = np.array(mi.render(mi.load_file(xml), spp=16, seed=3))
        os.unlink(xml)
        diff = float(np.abs(a - b).max())
        print(f"{os.path.basename(s)}: max |dict − xml| = {diff}")
        bad += diff != 0.0
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
