"""camsim.SequentialJudge (papers/sequential-judge.md): camsim's own independent 16-spp passes of
a correct scene are not rejected, a gross aperture twin (+50 %) fails within a few passes, running means
carry the same evidence as own passes, and bad keywords raise ValueError naming them."""
import json

import numpy as np
import pytest

import camsim
from conftest import scene_path


def small(aperture_scale: float = 1.0) -> camsim.Scene:
    with open(scene_path("oracle_polygon_near")) as f:
        d = json.load(f)
    d["camera"]["resolution_px"] = [8, 6]
    d["camera"]["f_number"] /= aperture_scale
    return camsim.Scene.from_dict(d)


def test_correct_passes_continue_and_a_gross_twin_fails() -> None:
    scene = small()
    judge = camsim.SequentialJudge(scene, alpha=1e-4, accumulator="f64")
    for k in range(4):
        v = judge.update(camsim.render(scene, spp=16, seed=10 + k).rgb, 16)
        assert v.status != "fail", v
    assert v.passes == 4 and v.spp == 64 and judge.spp == 64
    assert {d["name"] for d in v.directions} >= {"aperture radius", "focus distance"}
    twin = camsim.SequentialJudge(scene, alpha=1e-4, accumulator="f64")
    for k in range(8):
        v = twin.update(camsim.render(small(1.5), spp=16, seed=30 + k).rgb, 16)
        if v.status == "fail":
            break
    assert v.status == "fail" and v.failed_at_spp is not None and v.failed_at_spp <= 128 and not v


def test_running_means_match_own_passes() -> None:
    scene = small()
    own = camsim.SequentialJudge(scene, accumulator="f64")
    running = camsim.SequentialJudge(scene, accumulator="f64", pass_mean="running")
    total = np.zeros((6, 8, 3))
    for k in range(1, 4):
        rgb = camsim.render(scene, spp=16, seed=k).rgb.astype(np.float64)
        total += rgb
        a = own.update(rgb, 16)
        b = running.update(total / k, 16 * k)
        assert abs(a.log10_e - b.log10_e) < 0.05
    with pytest.raises(ValueError, match="spp"):
        running.update(total / 3, 48)


def test_bad_keywords_name_the_field() -> None:
    scene = small()
    with pytest.raises(ValueError, match="pass_mean"):
        camsim.SequentialJudge(scene, pass_mean="mean")  # type: ignore[arg-type]  # on purpose
    with pytest.raises(ValueError, match="detect_steps"):
        camsim.SequentialJudge(scene, detect_steps=0.0)
    with pytest.raises(ValueError, match="unproven_pixels"):
        camsim.SequentialJudge(scene, unproven_pixels="maybe")  # type: ignore[arg-type]  # on purpose
    judge = camsim.SequentialJudge(scene)
    with pytest.raises(ValueError, match="rgb|image"):
        judge.update(np.zeros((2, 2, 3)), 16)
