"""The package and the `camsim` CLI agree: same numbers, same samples, same verdicts."""
from __future__ import annotations

import json
import subprocess
from pathlib import Path
from typing import (TYPE_CHECKING, Any, Callable, Dict, List, Mapping, Optional, Sequence, Tuple,
                    TypedDict, Union)

import numpy as np
import numpy.typing as npt
import pytest

import camsim
from conftest import scene_path

if TYPE_CHECKING:
    from camsim._native import _Accumulator, _Rays, _Statistic, _UnprovenPixels

OCCLUSION = scene_path("oracle_occlusion")


def run(cli: str, *args: object, ok: Tuple[int, ...] = (0,)) -> subprocess.CompletedProcess[str]:
    p = subprocess.run([cli, *map(str, args)], capture_output=True, text=True)
    assert p.returncode in ok, (args, p.returncode, p.stderr)
    return p


def test_coc_json_keys_and_values(cli: str) -> None:
    out = run(cli, "coc", "--focal-length-mm", 50, "--f-number", 2, "--focus-distance-m", 2,
              "--depth-m", 4, "--json").stdout
    assert camsim.coc(focal_length_mm=50, f_number=2, focus_distance_m=2, depth_m=4) == \
        json.loads(out)


def test_aperture_samples_are_the_cli_samples(cli: str) -> None:
    out = run(cli, "sample", "aperture", "--shape", "polygon", "--blades", 6, "--method",
              "rejection", "--n", 500, "--seed", 1).stdout
    cli_pts = np.loadtxt(out.splitlines()[1:], delimiter=",")
    pts = camsim.sample_aperture(shape="polygon", blades=6, method="rejection", n=500, seed=1)
    assert np.array_equal(cli_pts, pts)  # shortest round-trip decimals: bitwise


def test_shutter_samples_are_the_cli_samples(cli: str) -> None:
    out = run(cli, "sample", "shutter", "--curve", "triangle", "--open-s", 0, "--close-s", 0.01,
              "--n", 500, "--seed", 1).stdout
    cli_t = np.array([float(x) for x in out.split()[1:]])
    t = camsim.sample_shutter(curve="triangle", open_s=0.0, close_s=0.01, n=500, seed=1)
    assert np.array_equal(cli_t, t)


@pytest.mark.parametrize("sqrt", [True, False])
def test_check_samples_gives_the_cli_verdict(cli: str, tmp_path: Path, sqrt: bool) -> None:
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
    # One serialisation, flat ("verdict": "pass", not nested): key for key, bit for bit.
    assert res.to_dict() == cli_out and isinstance(cli_out["verdict"], str)


def test_render_is_the_cli_render(cli: str, tmp_path: Path) -> None:
    exr = tmp_path / "render.exr"
    run(cli, "render", OCCLUSION, "--out", exr, "--spp", 16, "--seed", 3, "--quiet")
    ch = camsim.read_exr(exr)
    from_file = np.stack([ch[c] for c in "RGB"], axis=-1)
    assert np.array_equal(from_file, camsim.render(OCCLUSION, spp=16, seed=3).rgb)


# check-image, check-image --replicates and compare: the CLI's --json document and the package's
# result are the same serialisation of the same library request (camsim::ops), so they must be
# equal key for key. Each flag below is the keyword's spelling (`--pit-seed` = `pit_seed`), and
# every keyword is covered, every default (the empty case) and the error for every bad value.

SPP = 64


def flag(field: str) -> str:
    return "--" + field.replace("_", "-")


def cli_args(kwargs: Mapping[str, object]) -> List[object]:
    """Keywords as flags; True is a bare switch, fit=False is --no-fit."""
    out: List[object] = []
    for k, v in kwargs.items():
        if k == "fit":
            out += [] if v else ["--no-fit"]
        elif isinstance(v, (list, tuple)):
            out += [flag(k), ",".join(map(str, v))]
        else:
            out += [flag(k), v]
    return out


def cli_json(cli: str, *args: object) -> Dict[str, Any]:
    p = run(cli, *args, "--json", ok=(0, 1))
    doc: Dict[str, Any] = json.loads(p.stdout)
    assert (p.returncode == 0) == doc["passed"], p.stdout
    return doc


def close(a: object, b: object, rel: float) -> bool:
    """Equal structure; numbers within `rel` (bit for bit at 0)."""
    if isinstance(b, dict):
        assert isinstance(a, dict) and a.keys() == b.keys(), (a, b)
        return all(close(a[k], b[k], rel) for k in b)
    if isinstance(b, list):
        assert isinstance(a, list) and len(a) == len(b), (a, b)
        return all(close(x, y, rel) for x, y in zip(a, b))
    if isinstance(b, float) and rel > 0:
        return a == pytest.approx(b, rel=rel, abs=1e-300)
    return a == b


def same_result(cli_doc: Dict[str, Any], res: camsim.ImageCheck, rel: float = 0.0) -> None:
    ours = res.to_dict()
    z = ours.pop("z")
    assert z.shape == (ours["height"], ours["width"], 3)
    assert close(ours, cli_doc, rel), (ours, cli_doc)


def same_error(cli: str, cli_argv: Sequence[object], call: Callable[[], object], field: str,
               positional: bool = False) -> None:
    """The CLI exits 2 with the package's message, the field spelled as its flag."""
    with pytest.raises(ValueError) as info:
        call()
    message = str(info.value)
    assert message.startswith(field + " must be "), message
    p = run(cli, *cli_argv, ok=(2,))
    expected = message if positional else flag(field) + message[len(field):]
    assert expected in p.stderr, (expected, p.stderr)


@pytest.fixture(scope="module")
def files(tmp_path_factory: pytest.TempPathFactory, cli: str) -> Dict[str, Path]:
    """oracle_occlusion at 16x12 px (the CoC fit's cost is per pixel); a camsim render of it
    (records its f64 accumulator), a second seed, the oracle's mean (records none), its stored
    oracle, and an oracle of another scene of another size."""
    d = tmp_path_factory.mktemp("agree")
    paths = {}
    for name, size in (("scene", [16, 12]), ("other_scene", [8, 6])):
        scene = json.load(open(OCCLUSION))
        scene["camera"]["resolution_px"] = size
        paths[name] = d / (name + ".json")
        paths[name].write_text(json.dumps(scene))
    f = {"render": d / "render.exr", "render2": d / "render2.exr", "oracle": d / "oracle.exr",
         "other": d / "other_oracle.exr", **paths}
    s = f["scene"]
    run(cli, "render", s, "--out", f["render"], "--spp", SPP, "--seed", 3, "--quiet")
    run(cli, "render", s, "--out", f["render2"], "--spp", SPP, "--seed", 4, "--quiet")
    run(cli, "oracle", s, "--out", f["oracle"], "--tolerance", 1e-6)
    run(cli, "oracle", f["other_scene"], "--out", f["other"], "--tolerance", 1e-4)
    return f


def rgb_of(path: Path) -> npt.NDArray[np.float32]:
    ch = camsim.read_exr(path)
    return np.stack([ch[c] for c in "RGB"], axis=-1)


class CheckImageKw(TypedDict, total=False):
    """check_image's keywords but spp (each is a flag of `camsim check-image`)."""
    alpha: float
    fit: bool
    tolerance: float
    accumulator: _Accumulator
    rays: _Rays
    pit_seed: int
    unproven_pixels: _UnprovenPixels


class BadCheckImageKw(TypedDict, total=False):
    """Values both the package and the CLI refuse (out of range, or names neither knows)."""
    spp: int
    alpha: float
    tolerance: float
    accumulator: str
    rays: str
    unproven_pixels: str


# (keywords, whether the image is the camsim render): the render records accumulator "f64",
# which the CLI reads from its header and an array cannot carry, so Python is told it. The CoC
# fit (on by default) costs ~20 oracle evaluations, so only the defaults case runs it.
CHECK_IMAGE_CASES: List[Tuple[CheckImageKw, bool]] = [
    ({}, False),  # every default, on an image that records no accumulator
    ({"fit": False}, True),
    ({"fit": False, "alpha": 1e-3}, True),
    ({"fit": False, "tolerance": 1e-4}, True),
    ({"fit": False, "accumulator": "kahan"}, True),
    ({"fit": False, "rays": "f64"}, True),
    ({"fit": False, "pit_seed": 7}, True),
    ({"fit": False, "unproven_pixels": "skip"}, True),
    ({"fit": False, "unproven_pixels": "refuse"}, True),
]


@pytest.mark.parametrize("kwargs, render", CHECK_IMAGE_CASES)
def test_check_image_json_is_the_package_result(cli: str, files: Dict[str, Path],
                                                kwargs: CheckImageKw, render: bool) -> None:
    image = files["render"] if render else files["oracle"]
    doc = cli_json(cli, "check-image", files["scene"], image, "--spp", SPP, *cli_args(kwargs))
    py_kwargs = kwargs.copy()
    if render:
        py_kwargs.setdefault("accumulator", "f64")
    scene = camsim.load_scene(str(files["scene"]))
    res = camsim.check_image(scene, rgb_of(image), spp=SPP, **py_kwargs)
    same_result(doc, res)
    assert doc["accumulator"] == py_kwargs.get("accumulator", "unknown")
    assert (doc["coc_fit"] is None) == (kwargs.get("fit") is False)


def test_check_image_against_a_stored_oracle_is_the_package_result(cli: str,
                                                                   files: Dict[str, Path]) -> None:
    doc = cli_json(cli, "check-image", files["scene"], files["render"], "--spp", SPP, "--no-fit",
                   "--expected", files["oracle"])
    scene = camsim.load_scene(str(files["scene"]))
    res = camsim.check_image(scene, rgb_of(files["render"]), spp=SPP, accumulator="f64",
                             fit=False, expected=camsim.oracle(scene, tolerance=1e-6))
    # The EXR stores the oracle's probabilities to 48 bits, the package holds them in f64: the
    # statistics agree to ~1e-9 (measured), not bit for bit. The stored error bounds are rounded
    # up (so a stored bound stays a bound): the CLI's oracle resolution is a little larger.
    stored, held = doc.pop("oracle_resolution"), res.to_dict()["oracle_resolution"]
    assert held <= stored <= 1.01 * held, (stored, held)
    doc["oracle_resolution"] = held
    same_result(doc, res, rel=1e-7)
    assert doc["passed"] == res.passed


def test_replicates_json_is_the_package_result(cli: str, files: Dict[str, Path]) -> None:
    doc = cli_json(cli, "check-image", files["scene"], files["render"], files["render2"], "--spp",
                   SPP, "--replicates", "--accumulator", "f64", "--rays", "f64", "--alpha", 1e-3)
    res = camsim.check_image(str(files["scene"]), [rgb_of(files["render"]),
                                                   rgb_of(files["render2"])],
                             spp=SPP, accumulator="f64", rays="f64", alpha=1e-3)
    assert res.to_dict() == doc


def test_check_image_errors_are_the_packages(cli: str, files: Dict[str, Path]) -> None:
    s = files["scene"]
    scene = camsim.load_scene(str(s))
    good = rgb_of(files["oracle"])
    small = rgb_of(files["other"])
    other = camsim.oracle(camsim.load_scene(str(files["other_scene"])), tolerance=1e-4)
    stored = camsim.oracle(scene, tolerance=1e-6)
    cases: List[Tuple[BadCheckImageKw, str]] = [
        ({"spp": 0}, "spp"),
        ({"spp": 1048577}, "spp"),
        ({"alpha": 0.9}, "alpha"),
        ({"alpha": 1e-13}, "alpha"),
        ({"alpha": float("nan")}, "alpha"),
        ({"tolerance": 0.1}, "tolerance"),
        ({"tolerance": 1e-10}, "tolerance"),
        ({"accumulator": "f16"}, "accumulator"),
        ({"rays": "f16"}, "rays"),
        ({"unproven_pixels": "maybe"}, "unproven_pixels"),
    ]
    for kwargs, field in cases:
        kw: BadCheckImageKw = {"spp": SPP, **kwargs}
        argv = ["check-image", s, files["oracle"], *cli_args(kw)]
        # (the bad values are the test: mypy refuses them, as it should)
        same_error(cli, argv, lambda: camsim.check_image(scene, good, **kw),  # type: ignore[call-overload]
                   field)
    # A stored oracle of another scene, a tolerance beside a stored oracle, an image of the wrong
    # size (a positional argument: the CLI names the file before the message).
    same_error(cli, ["check-image", s, files["oracle"], "--spp", SPP, "--expected",
                     files["other"]],
               lambda: camsim.check_image(scene, good, spp=SPP, expected=other), "expected")
    same_error(cli, ["check-image", s, files["oracle"], "--spp", SPP, "--expected",
                     files["oracle"], "--tolerance", 1e-4],
               lambda: camsim.check_image(scene, good, spp=SPP, expected=stored, tolerance=1e-4),
               "tolerance")
    same_error(cli, ["check-image", s, files["other"], "--spp", SPP],
               lambda: camsim.check_image(scene, small, spp=SPP), "image", positional=True)


def compare_inputs(path: Path) -> Tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
    ch = camsim.read_exr(path)
    rgb = np.stack([ch[c] for c in "RGB"], axis=-1)
    var = np.stack([ch[c + ".var1spp"] for c in "RGB"], axis=-1)
    return rgb, var


class CompareKw(TypedDict, total=False):
    """compare's keywords but the images, spp and variances (each a flag of `camsim compare`)."""
    alpha: float
    statistic: _Statistic
    sample_max: Union[float, List[float]]
    scene: Optional[str]  # None in COMPARE_CASES: the test's scene file
    batches_a: int
    batches_b: int


class BadCompareKw(TypedDict, total=False):
    """Values both the package and the CLI refuse."""
    spp_a: int
    spp_b: int
    alpha: float
    statistic: str
    sample_max: Union[float, List[float]]
    batches_a: int
    batches_b: int


COMPARE_CASES: List[CompareKw] = [
    {"scene": None},  # every default but the bound (the scene's, as the CLI's --scene)
    {"sample_max": 10.0},
    {"sample_max": [1.0, 2.0, 3.0]},
    {"scene": None, "alpha": 1e-3},
    {"scene": None, "statistic": "bounded", "batches_a": 8, "batches_b": 16},
    {"statistic": "normal"},
]


@pytest.mark.parametrize("kwargs", COMPARE_CASES)
def test_compare_json_is_the_package_result(cli: str, files: Dict[str, Path],
                                            kwargs: CompareKw) -> None:
    kwargs = kwargs.copy()
    if "scene" in kwargs:
        kwargs["scene"] = str(files["scene"])
    # An oracle EXR (mean and one-sample variance) as two renders at different spp: its
    # R.var1spp channels are what the CLI reads, and what var_a/var_b are to the package.
    a = files["oracle"]
    spp = ["--spp-a", 256, "--spp-b", SPP]
    doc = cli_json(cli, "compare", a, a, *spp, *cli_args(kwargs))
    rgb, var = compare_inputs(a)
    res = camsim.compare(rgb, rgb, spp_a=256, spp_b=SPP, var_a=var, var_b=var, **kwargs)
    same_result(doc, res)
    assert doc["statistic"] == kwargs.get("statistic", "bounded")


def test_compare_accumulators_are_what_the_cli_reads(cli: str, files: Dict[str, Path]) -> None:
    """Two camsim renders record accumulator "f64"; the CLI reads it from each EXR, the package is
    given it as accumulator_a / accumulator_b (None: unknown, the loosest)."""
    a, b = files["render"], files["render2"]
    doc = cli_json(cli, "compare", a, b, "--spp-a", SPP, "--spp-b", SPP, "--scene", files["scene"])
    sides: List[Tuple[npt.NDArray[np.float32], Optional[npt.NDArray[np.float64]]]] = []
    for path in (a, b):
        ch = camsim.read_exr(path)
        rgb = np.stack([ch[c] for c in "RGB"], axis=-1)
        var = (np.stack([ch[c + ".var"] for c in "RGB"], axis=-1).astype(np.float64) * SPP
               if "R.var" in ch else None)
        sides.append((rgb, var))
    (ra, va), (rb, vb) = sides
    scene = str(files["scene"])

    def compare(a: _Accumulator, b: _Accumulator) -> camsim.ImageCheck:
        return camsim.compare(ra, rb, spp_a=SPP, spp_b=SPP, var_a=va, var_b=vb, scene=scene,
                              accumulator_a=a, accumulator_b=b)

    same_result(doc, compare("f64", "f64"), rel=1e-9)
    with pytest.raises(ValueError, match="accumulator_a must be "):
        compare("f16", "f64")  # type: ignore[arg-type]  # on purpose
    with pytest.raises(ValueError, match="accumulator_b must be "):
        compare("f64", "f16")  # type: ignore[arg-type]  # on purpose


def test_compare_errors_are_the_packages(cli: str, files: Dict[str, Path]) -> None:
    a = files["oracle"]
    rgb, var = compare_inputs(a)
    small, small_var = compare_inputs(files["other"])
    cases: List[Tuple[BadCompareKw, str]] = [
        ({"spp_a": 0}, "spp_a"),
        ({"spp_b": 1048577}, "spp_b"),
        ({"alpha": 0.9}, "alpha"),
        ({"statistic": "t"}, "statistic"),
        ({"batches_a": 1, "sample_max": 1.0}, "batches_a"),
        ({"batches_b": 1048577, "sample_max": 1.0}, "batches_b"),
        ({"sample_max": 0.0}, "sample_max"),
        ({"sample_max": [1.0, 2.0]}, "sample_max"),
        ({"sample_max": 1e-3}, "sample_max"),  # below the images' means
        ({}, "sample_max"),  # no bound: neither sample_max nor a scene
    ]
    for kwargs, field in cases:
        kw: BadCompareKw = {"spp_a": 16, "spp_b": 16, **kwargs}
        argv = ["compare", a, a, *cli_args(kw)]
        # (the bad values are the test: mypy refuses them, as it should)
        same_error(cli, argv, lambda: camsim.compare(rgb, rgb, var_a=var, var_b=var, **kw),  # type: ignore[arg-type]
                   field)
    same_error(cli, ["compare", a, files["other"], "--spp-a", 16, "--spp-b", 16, "--statistic",
                     "normal"],
               lambda: camsim.compare(rgb, small, spp_a=16, spp_b=16, var_a=var, var_b=small_var,
                                      statistic="normal"), "b", positional=True)


def test_export_mitsuba_dict_is_the_cli_module(cli: str, tmp_path: Path) -> None:
    out = tmp_path / "scene_mi.py"
    run(cli, "export", "mitsuba", scene_path("mitsuba_dof_layers"), "--format", "dict", "--out",
        out)
    src = out.read_text().replace("import mitsuba as mi", "")
    namespace: Dict[str, Any] = {}
    exec(compile(src, str(out), "exec"), namespace)

    class _Mi:  # the module's `T = mi.ScalarTransform4f`, without Mitsuba
        ScalarTransform4f = staticmethod(lambda m: ("T", m))

    namespace["mi"] = _Mi
    from_cli = namespace["scene_dict"]()
    ours = camsim.export_mitsuba(camsim.load_scene(scene_path("mitsuba_dof_layers")),
                                 transform=lambda m: ("T", m))
    assert ours == from_cli
