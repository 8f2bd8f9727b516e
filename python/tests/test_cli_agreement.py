"""The package and the `camsim` CLI agree: same numbers, same samples, same verdicts."""
import json
import os
import re
import subprocess

import numpy as np
import pytest

import camsim
from conftest import scene_path

OCCLUSION = scene_path("oracle_occlusion")


def run(cli, *args, ok=(0,)):
    p = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    assert p.returncode in ok, (args, p.returncode, p.stderr)
    return p


def test_coc_json_keys_and_values(cli):
    out = run(cli, "coc", "--focal-length-mm", 50, "--f-number", 2, "--focus-distance-m", 2,
              "--depth-m", 4, "--json").stdout
    assert camsim.coc(focal_length_mm=50, f_number=2, focus_distance_m=2, depth_m=4) == \
        json.loads(out)


def test_aperture_samples_are_the_cli_samples(cli):
    out = run(cli, "sample", "aperture", "--shape", "polygon", "--blades", 6, "--method",
              "rejection", "--n", 500, "--seed", 1).stdout
    cli_pts = np.loadtxt(out.splitlines()[1:], delimiter=",")
    pts = camsim.sample_aperture(shape="polygon", blades=6, method="rejection", n=500, seed=1)
    assert np.array_equal(cli_pts, pts)  # shortest round-trip decimals: bitwise


def test_shutter_samples_are_the_cli_samples(cli):
    out = run(cli, "sample", "shutter", "--curve", "triangle", "--open-s", 0, "--close-s", 0.01,
              "--n", 500, "--seed", 1).stdout
    cli_t = np.array([float(x) for x in out.split()[1:]])
    t = camsim.sample_shutter(curve="triangle", open_s=0.0, close_s=0.01, n=500, seed=1)
    assert np.array_equal(cli_t, t)


@pytest.mark.parametrize("sqrt", [True, False])
def test_check_samples_gives_the_cli_verdict(cli, tmp_path, sqrt):
    rng = np.random.default_rng(5)
    u, v = rng.random(50_000), rng.random(50_000)
    r = np.sqrt(u) if sqrt else u
    pts = np.stack([r * np.cos(2 * np.pi * v), r * np.sin(2 * np.pi * v)], axis=1)
    path = tmp_path / "pts.csv"
    np.savetxt(path, pts, delimiter=",", header="x,y", comments="", fmt="%.17g")
    p = run(cli, "check-samples", "aperture", "--shape", "circle", path, "--json", ok=(0, 1))
    cli_out = json.loads(p.stdout)
    res = camsim.check_samples(pts, shape="circle")
    assert (p.returncode == 0) == res.passed == sqrt
    assert cli_out["statistic"] == res.statistic and cli_out["p_value"] == res.p_value


def parse_check_image(text):
    below, pixels = re.search(r"(\d+) of (\d+) pixels below", text).groups()
    frac = 1.0 - int(below) / int(pixels)
    p = float(re.search(r"global p-value \([^)]*\): (\S+)", text).group(1))
    return re.search(r"verdict: (PASS|FAIL)", text).group(1), frac, p


@pytest.mark.parametrize("scale, spp, verdict", [(1.0, 256, "PASS"), (1.05, 1024, "FAIL")])
def test_check_image_gives_the_cli_verdict_on_the_same_pixels(cli, tmp_path, scale, spp, verdict):
    d = json.load(open(OCCLUSION))
    d["camera"]["f_number"] /= scale
    rendered = tmp_path / "rendered.json"
    rendered.write_text(json.dumps(d))
    exr = tmp_path / "render.exr"
    run(cli, "render", rendered, "--out", exr, "--spp", spp, "--seed", 3, "--quiet")
    # The package renders the same pixels (bitwise) and reads the CLI's EXR the same way.
    channels = camsim.read_exr(exr)
    from_file = np.stack([channels[c] for c in "RGB"], axis=-1)
    in_memory = camsim.render(camsim.Scene.from_dict(d), spp=spp, seed=3).rgb
    assert np.array_equal(from_file, in_memory)
    p = run(cli, "check-image", OCCLUSION, exr, "--spp", spp, "--no-fit", ok=(0, 1))
    cli_verdict, cli_frac, cli_p = parse_check_image(p.stdout)
    # The CLI reads the accumulator the render recorded in its header (camsim sums in f64); an
    # array carries no header, so Python is told.
    res = camsim.check_image(camsim.load_scene(OCCLUSION), from_file, spp=spp, accumulator="f64")
    assert cli_verdict == res.verdict == verdict
    assert (p.returncode == 0) == res.passed
    assert cli_frac == pytest.approx(res.pass_fraction, abs=5e-7)
    assert cli_p == pytest.approx(res.p_value, rel=1e-3, abs=1e-300)


def test_export_mitsuba_dict_is_the_cli_module(cli, tmp_path):
    out = tmp_path / "scene_mi.py"
    run(cli, "export", "mitsuba", scene_path("mitsuba_dof_layers"), "--format", "dict", "--out",
        out)
    src = out.read_text().replace("import mitsuba as mi", "")
    namespace = {}
    exec(compile(src, str(out), "exec"), namespace)

    class _Mi:  # the module's `T = mi.ScalarTransform4f`, without Mitsuba
        ScalarTransform4f = staticmethod(lambda m: ("T", m))

    namespace["mi"] = _Mi
    from_cli = namespace["scene_dict"]()
    ours = camsim.export_mitsuba(camsim.load_scene(scene_path("mitsuba_dof_layers")),
                                 transform=lambda m: ("T", m))
    assert ours == from_cli
