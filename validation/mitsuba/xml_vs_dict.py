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


def export_xml(scene, folder):
    """`camsim export mitsuba SCENE --format xml` into a path that does not exist yet, in `folder`
    (camsim writes it atomically: a temp file beside it, renamed into place). A pre-created temp
    file would be refused: camsim replaces only files it wrote."""
    xml = os.path.join(folder, os.path.splitext(os.path.basename(scene))[0] + ".xml")
    subprocess.run([common.camsim_binary(), "export", "mitsuba", scene, "--format", "xml", "--out", xml],
                   check=True)
    return xml


def main():
    import mitsuba as mi
    import numpy as np
    mi.set_variant("scalar_rgb")
    scenes = sys.argv[1:] or sorted(
        os.path.join(common.REPO, "data", "scenes", f)
        for f in os.listdir(os.path.join(common.REPO, "data", "scenes"))
        if f.startswith("mitsuba_") and f.endswith(".json"))
    bad = 0
    with tempfile.TemporaryDirectory(prefix="camsim_xml_vs_dict") as folder:
        for s in scenes:
            a = np.array(mi.render(mi.load_dict(common.export_dict_module(s).scene_dict()), spp=16, seed=3))
            b = np.array(mi.render(mi.load_file(export_xml(s, folder)), spp=16, seed=3))
            diff = float(np.abs(a - b).max())
            print(f"{os.path.basename(s)}: max |dict − xml| = {diff}")
            bad += diff != 0.0
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
