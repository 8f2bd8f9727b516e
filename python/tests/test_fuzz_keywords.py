"""Seeded fuzzing of every public function's keywords (issue 22 B). Each execution takes a valid
call and applies one to three mutations: a keyword's value replaced by a hostile one (0, -1, NaN,
inf, 1e308, 2**64, "", None, wrong types, empty and NaN arrays, missing paths and folders), a
keyword deleted, or an unknown keyword added. Every call must return or raise a ValueError or
TypeError (camsim's documented errors, which name the argument); never camsim.InternalError (a
caught Rust panic), PyO3's PanicException or another exception. CAMSIM_FUZZ_EXECS scales the run
up (the long campaign, validation/fuzz/results.md); the default takes about a second."""
import json
import math
import os
import random
from typing import Any, Callable, Dict, List, Tuple

import numpy as np
import pytest

import camsim
from conftest import lens_path, scene_path

LENS = lens_path("dgauss.50mm.dat")

# A call: (the function, its positional arguments, its keywords).
Call = Tuple[Callable[..., object], List[Any], Dict[str, Any]]


def tiny_scene() -> camsim.Scene:
    """oracle_occlusion at 8 x 6 px: every call stays cheap whatever the mutations."""
    with open(scene_path("oracle_occlusion")) as f:
        d = json.load(f)
    d["camera"]["resolution_px"] = [8, 6]
    return camsim.Scene.from_dict(d)


def calls() -> Dict[str, Call]:
    scene = tiny_scene()
    rgb = np.full((6, 8, 3), 0.5)
    expected = camsim.oracle(scene, tolerance=1e-2)
    points = np.random.default_rng(1).uniform(-0.5, 0.5, (64, 2))
    lens = camsim.ThinLens(focal_length_mm=50, f_number=2, focus_distance_m=2)
    return {
        "coc": (camsim.coc, [], dict(focal_length_mm=50, f_number=2, focus_distance_m=2,
                                     depth_m=3, sensor_width_mm=36, width_px=64,
                                     coc_limit_mm=0.03, framing="physical")),
        "ThinLens": (camsim.ThinLens, [], dict(focal_length_mm=50, f_number=2,
                                               focus_distance_m=2)),
        "ThinLens.dof_limits_m": (lens.dof_limits_m, [], dict(coc_limit_mm=0.03)),
        "ThinLens.coc_diameter_mm": (lens.coc_diameter_mm, [], dict(depth_m=3.0)),
        "lens_info": (camsim.lens_info, [LENS], dict(focus_distance_m=2.0)),
        "sample_aperture": (camsim.sample_aperture, [], dict(shape="polygon", blades=6,
                                                             rotation_deg=10.0, n=16, seed=1)),
        "acceptance_rate": (camsim.acceptance_rate, [], dict(shape="polygon", blades=6,
                                                             roundness=0.5, squeeze=1.0)),
        "check_samples": (camsim.check_samples, [points], dict(shape="circle", resolution=4,
                                                               alpha=1e-3, tests=1)),
        "sample_shutter": (camsim.sample_shutter, [], dict(curve="trapezoid", open_s=0.0,
                                                           close_s=1.0, rise=0.2, fall=0.2,
                                                           n=16, seed=1)),
        "check_shutter_samples": (camsim.check_shutter_samples, [np.linspace(0.01, 0.99, 64)],
                                  dict(curve="box", open_s=0.0, close_s=1.0, alpha=1e-3)),
        "load_scene": (camsim.load_scene, [scene_path("oracle_occlusion")], {}),
        "read_exr": (camsim.read_exr, [os.path.join(os.path.dirname(LENS), "missing.exr")], {}),
        "export_mitsuba": (camsim.export_mitsuba, [scene], {}),
        "project": (camsim.project, [scene, [(0.0, 0.0, 1.0)]], {}),
        "render": (camsim.render, [scene], dict(spp=1, seed=1, threads=1, sampler="sobol")),
        "oracle": (camsim.oracle, [scene], dict(tolerance=1e-2)),
        "check_image": (camsim.check_image, [scene, rgb], dict(spp=4, alpha=1e-4,
                                                               expected=expected)),
        "diagnose": (camsim.diagnose, [scene, rgb], dict(spp=4, only=["aperture_scale"])),
        "compare": (camsim.compare, [rgb, rgb], dict(spp_a=4, spp_b=4, alpha=1e-4)),
        "SequentialJudge": (camsim.SequentialJudge, [scene], dict(alpha=1e-4, max_spp=64,
                                                                 expected=expected)),
    }


def hostile(rnd: random.Random) -> Any:
    folder = os.path.dirname(LENS)
    values: List[Any] = [
        0, -1, 1, math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, 2**64, -2**63 - 1, 2**32,
        16385, "", "x", "nan", None, True, [], {}, (1.0,), [math.nan, 1.0], object(),
        np.zeros(0), np.full((2, 2), math.nan), np.zeros((6, 8, 3), dtype=np.int64),
        np.float32(1.0), folder, os.path.join(folder, "missing.json"),
    ]
    return values[rnd.randrange(len(values))]


def mutate(call: Call, rnd: random.Random) -> Call:
    f, args, kw = call[0], list(call[1]), dict(call[2])
    for _ in range(rnd.randint(1, 3)):
        kind = rnd.randrange(5)
        if kind == 0 and args:
            args[rnd.randrange(len(args))] = hostile(rnd)
        elif kind == 1 and kw:
            del kw[rnd.choice(sorted(kw))]
        elif kind == 2:
            kw["no_such_keyword"] = hostile(rnd)
        elif kw:
            kw[rnd.choice(sorted(kw))] = hostile(rnd)
    return f, args, kw


# camsim's documented refusals; InternalError (a caught panic) is deliberately not among them.
ALLOWED = (ValueError, TypeError)


def test_mutated_keywords_raise_only_documented_errors() -> None:
    execs = int(os.environ.get("CAMSIM_FUZZ_EXECS", "400"))
    table = calls()
    names = sorted(table)
    rnd = random.Random(22)
    accepted, refused = 0, 0
    bad: list[str] = []
    for k in range(execs):
        if k and k % 10000 == 0:  # a campaign cut short still has its numbers
            print(f"fuzz python: {k} execs, {accepted} accepted, {refused} refused, {len(bad)} bad",
                  flush=True)
        name = names[k % len(names)]
        f, args, kw = mutate(table[name], rnd)
        try:
            f(*args, **kw)
            accepted += 1
        except ALLOWED as e:
            refused += 1
            assert str(e), f"{name}: empty message for {kw}"
        except BaseException as e:  # noqa: B036 -- a PanicException is a BaseException
            if isinstance(e, KeyboardInterrupt):
                raise
            bad.append(f"{name}(*{args!r:.80}, **{kw!r:.200}) -> {type(e).__name__}: {e}")
    print(f"fuzz python: {execs} execs, {accepted} accepted, {refused} refused, {len(bad)} bad")
    assert not bad, f"{len(bad)} undocumented errors, first: " + "\n".join(bad[:5])
    assert accepted > 0 and refused > 0


@pytest.mark.parametrize("name", ["render", "oracle", "check_image"])
def test_the_base_calls_are_valid(name: str) -> None:
    """Power twin: the unmutated calls run, so each refusal above is the mutation's doing."""
    f, args, kw = calls()[name]
    f(*args, **kw)


def test_an_integer_outside_its_rust_type_is_a_value_error_naming_it() -> None:
    """Found by the fuzzer: PyO3 raised a bare OverflowError naming no argument."""
    scene = tiny_scene()
    with pytest.raises(ValueError, match=r"spp = 18446744073709551616"):
        camsim.render(scene, spp=2**64)
    with pytest.raises(ValueError, match=r"blades = -1"):
        camsim.sample_aperture(shape="polygon", blades=-1, n=4, seed=1)
    with pytest.raises(ValueError, match=r"width_px = 18446744073709551616"):
        camsim.coc(focal_length_mm=50, f_number=2, focus_distance_m=2, depth_m=3, width_px=2**64)
