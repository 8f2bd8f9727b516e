"""Every entry point maps a Rust panic to camsim.InternalError (issue 22): each is armed to panic
once inside its guard (`_arm_panic_for_test`, the `_panic_for_test` pattern) and must raise
InternalError, a RuntimeError, never PyO3's PanicException (a BaseException that `except
Exception` misses). The list of guarded names must cover every public callable of the module."""
import inspect
import json
from typing import Callable, Dict, Set, TypedDict

import numpy as np
import numpy.typing as npt
import pytest

import camsim
from camsim import _native as N
from conftest import lens_path, scene_path

LENS = lens_path("dgauss.50mm.dat")

OCCLUSION = scene_path("oracle_occlusion")


class Objs(TypedDict):
    """What the calls below need, built once."""
    text: str
    scene: N.Scene
    lens: N.ThinLens
    expected: N.Expected
    rgb: npt.NDArray[np.float64]


@pytest.fixture(scope="module")
def objs() -> Objs:
    with open(OCCLUSION) as f:
        text = f.read()
    scene = N.load_scene(OCCLUSION)
    return {
        "text": text,
        "scene": scene,
        "lens": N.ThinLens(focal_length_mm=50, f_number=2, focus_distance_m=2),
        "expected": N.oracle(scene, tolerance=1e-2),
        "rgb": np.zeros((24, 32, 3)),
    }


CALLS: Dict[str, Callable[[Objs], object]] = {
    "ThinLens.__new__": lambda o: N.ThinLens(focal_length_mm=50, f_number=2, focus_distance_m=2),
    "ThinLens.focal_length_mm": lambda o: o["lens"].focal_length_mm,
    "ThinLens.f_number": lambda o: o["lens"].f_number,
    "ThinLens.aperture_diameter_mm": lambda o: o["lens"].aperture_diameter_mm,
    "ThinLens.focus_distance_m": lambda o: o["lens"].focus_distance_m,
    "ThinLens.image_distance_mm": lambda o: o["lens"].image_distance_mm,
    "ThinLens.magnification": lambda o: o["lens"].magnification,
    "ThinLens.coc_diameter_mm": lambda o: o["lens"].coc_diameter_mm(3.0),
    "ThinLens.signed_coc_mm": lambda o: o["lens"].signed_coc_mm(3.0),
    "ThinLens.hyperfocal_m": lambda o: o["lens"].hyperfocal_m(),
    "ThinLens.dof_limits_m": lambda o: o["lens"].dof_limits_m(),
    "ThinLens.to_dict": lambda o: o["lens"].to_dict(),
    "lens_info": lambda o: N.lens_info(LENS),
    "coc": lambda o: N.coc(focal_length_mm=50, f_number=2, focus_distance_m=2, depth_m=3),
    "sample_aperture": lambda o: N.sample_aperture(shape="circle", n=4, seed=1),
    "acceptance_rate": lambda o: N.acceptance_rate(shape="polygon", blades=6),
    "check_samples": lambda o: N.check_samples(np.zeros((8, 2)), shape="circle"),
    "sample_shutter": lambda o: N.sample_shutter(open_s=0.0, close_s=1.0, n=4),
    "check_shutter_samples": lambda o: N.check_shutter_samples(
        np.full(8, 0.5), open_s=0.0, close_s=1.0),
    "Scene.from_json": lambda o: N.Scene.from_json(o["text"]),
    "Scene.from_dict": lambda o: N.Scene.from_dict(json.loads(o["text"])),
    "Scene.resolution_px": lambda o: o["scene"].resolution_px,
    "Scene.is_layered": lambda o: o["scene"].is_layered,
    "Scene.to_json": lambda o: o["scene"].to_json(),
    "Scene.to_dict": lambda o: o["scene"].to_dict(),
    "load_scene": lambda o: N.load_scene(OCCLUSION),
    "export_mitsuba": lambda o: N.export_mitsuba(o["scene"]),
    "render": lambda o: N.render(o["scene"], spp=1),
    "Expected.mean": lambda o: o["expected"].mean,
    "Expected.variance_1spp": lambda o: o["expected"].variance_1spp,
    "Expected.central4_1spp": lambda o: o["expected"].central4_1spp,
    "Expected.tolerance": lambda o: o["expected"].tolerance,
    "Expected.unconverged_pixels": lambda o: o["expected"].unconverged_pixels,
    "Expected.resolution_px": lambda o: o["expected"].resolution_px,
    "Expected.to_dict": lambda o: o["expected"].to_dict(),
    "oracle": lambda o: N.oracle(o["scene"], tolerance=1e-2),
    "check_image": lambda o: N.check_image(o["scene"], o["rgb"], spp=4),
    "check_replicates": lambda o: N.check_replicates(o["scene"], [o["rgb"], o["rgb"]], spp=4),
    "SequentialJudge.__new__": lambda o: N.SequentialJudge(o["scene"], expected=o["expected"]),
    "SequentialJudge.update": lambda o: N.SequentialJudge(
        o["scene"], expected=o["expected"]).update(o["rgb"], 4),
    "SequentialJudge.spp": lambda o: N.SequentialJudge(o["scene"], expected=o["expected"]).spp,
    "compare": lambda o: N.compare(o["rgb"], o["rgb"], spp_a=4, spp_b=4),
    "read_exr": lambda o: N.read_exr("/nonexistent.exr"),
    "project": lambda o: N.project(o["scene"], [(0.0, 0.0, 1.0)]),
    "diagnose": lambda o: N.diagnose(o["scene"], o["rgb"], spp=4, only=["aperture_scale"]),
}


def unarmed(call: Callable[[Objs], object], objs: Objs) -> None:
    """Call without a panic armed: any ordinary error (a ValueError for the dummy arguments) is
    fine, an InternalError is not."""
    try:
        call(objs)
    except camsim.InternalError:
        raise
    except Exception:
        pass


@pytest.mark.parametrize("name", sorted(CALLS))
def test_a_panic_in_the_entry_point_is_an_internal_error(name: str, objs: Objs) -> None:
    call = CALLS[name]
    unarmed(call, objs)  # the twin: the guard itself raises nothing
    N._arm_panic_for_test(name)
    with pytest.raises(camsim.InternalError, match=f"deliberate panic in {name}"):
        call(objs)
    unarmed(call, objs)  # disarmed after one panic; the interpreter is intact


def test_every_public_callable_is_guarded() -> None:
    guarded = set(N._entry_points())
    assert guarded == set(CALLS), guarded ^ set(CALLS)
    exposed: Set[str] = set()
    for name, obj in vars(N).items():
        if name.startswith("_"):
            continue
        if inspect.isclass(obj):
            if issubclass(obj, BaseException):
                continue
            # Constructors (`ThinLens.__new__`) are dunders, listed in CALLS by hand.
            exposed |= {f"{name}.{m}" for m in vars(obj) if not m.startswith("_")}
        elif callable(obj):
            exposed.add(name)
    assert exposed <= guarded, exposed - guarded


def test_arming_an_unknown_name_is_refused() -> None:
    with pytest.raises(ValueError, match="no entry point"):
        N._arm_panic_for_test("ThinLens.no_such_method")
