"""Scenes, render, oracle, check_image and compare: verdicts, the 5 %-aperture twin, errors,
threads and the GIL."""
import json
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Dict

import numpy as np
import pytest

import camsim
from conftest import scene_path

OCCLUSION = scene_path("oracle_occlusion")  # 32x24 px, as the Rust twin in tests/oracle_renderer.rs


def scene_dict(name: str = "oracle_occlusion") -> Dict[str, Any]:
    """A scene file as JSON (to edit before Scene.from_dict)."""
    with open(scene_path(name)) as f:
        d: Dict[str, Any] = json.load(f)
    return d


def aperture_scaled(scale: float, name: str = "oracle_occlusion") -> camsim.Scene:
    """The scene with its aperture diameter × scale (f-number ÷ scale): CoC × scale."""
    d = scene_dict(name)
    d["camera"]["f_number"] = d["camera"]["f_number"] / scale
    return camsim.Scene.from_dict(d)


@pytest.fixture(scope="module")
def scene() -> camsim.Scene:
    return camsim.load_scene(OCCLUSION)


@pytest.fixture(scope="module")
def expected(scene: camsim.Scene) -> camsim.Expected:
    return camsim.oracle(scene, tolerance=1e-5)


def test_scene_constructors_agree(scene: camsim.Scene) -> None:
    text = open(OCCLUSION).read()
    assert camsim.Scene.from_json(text).to_dict() == scene.to_dict()
    assert camsim.Scene.from_dict(json.loads(text)).to_dict() == scene.to_dict()
    assert scene.resolution_px == (32, 24) and scene.is_layered
    assert "32x24 px" in repr(scene)


def test_scene_errors_name_the_json_path() -> None:
    d = scene_dict()
    d["objects"][0]["center_m"] = [0, 0]
    with pytest.raises(ValueError, match=r"objects\[0\]\.center_m"):
        camsim.Scene.from_dict(d)
    d = scene_dict()
    d["objects"][0]["center"] = d["objects"][0].pop("center_m")
    with pytest.raises(ValueError, match="renamed it `center_m`"):
        camsim.Scene.from_dict(d)
    with pytest.raises(ValueError, match="cannot read scene"):
        camsim.load_scene("/nonexistent/scene.json")
    with pytest.raises(TypeError):
        camsim.Scene.from_dict("not a dict")  # type: ignore[arg-type]  # on purpose
    with pytest.raises(TypeError):
        camsim.Scene.from_json(42)  # type: ignore[arg-type]  # on purpose


def test_render_planes(scene: camsim.Scene) -> None:
    img = camsim.render(scene, spp=16, seed=1)
    assert img.rgb.shape == (24, 32, 3) and img.rgb.dtype == np.float32
    assert img.variance.shape == (24, 32, 3)
    assert img.z.shape == (24, 32) and img.coc_px.shape == (24, 32)
    assert img.motion.shape == (24, 32, 2)
    assert img.spp == 16 and img.seed == 1 and img.sampler == "independent"
    assert "rgb=array(24x32x3, float32)" in repr(img)


def test_render_is_bitwise_reproducible_whatever_the_thread_count(scene: camsim.Scene) -> None:
    one = camsim.render(scene, spp=32, seed=9, threads=1)
    two = camsim.render(scene, spp=32, seed=9, threads=2)
    assert np.array_equal(one.rgb, two.rgb) and np.array_equal(one.variance, two.variance)


def test_oracle_planes(expected: camsim.Expected) -> None:
    assert expected.mean.shape == (24, 32, 3) and expected.mean.dtype == np.float64
    assert expected.variance_1spp.shape == (24, 32, 3)
    assert (expected.variance_1spp >= 0).all()
    assert expected.tolerance == 1e-5 and expected.resolution_px == (32, 24)
    assert set(expected.to_dict()) >= {"mean", "variance_1spp", "central4_1spp"}
    assert "camsim.Expected(32x24 px" in repr(expected)


def test_camsim_render_passes_its_own_oracle(scene: camsim.Scene,
                                            expected: camsim.Expected) -> None:
    img = camsim.render(scene, spp=256, seed=3)
    res = camsim.check_image(scene, img.rgb, spp=256)
    assert res.passed, res
    assert res.verdict == "PASS" and res.pass_fraction >= 0.9975 and res.p_value >= 1e-4
    assert res.z.shape == (24, 32, 3) and len(res.worst) == 10
    # The CoC fit is on by default (as the CLI without --no-fit): a right lens fits at 1.
    assert res.coc_fit is not None and res.noise_mismatch is None
    assert res.coc_scale is None or res.coc_scale == pytest.approx(1.0, abs=0.02)
    assert res.accumulator == "unknown" and res.rays == "f32" and res.spp == 256
    # Reusing a precomputed oracle gives the same statistics.
    again = camsim.check_image(scene, img.rgb, spp=256, expected=expected)
    assert again.passed and again.pass_fraction == pytest.approx(res.pass_fraction, abs=1e-3)


def test_power_twin_aperture_5_percent_too_large_is_rejected(scene: camsim.Scene) -> None:
    # As tests/oracle_renderer.rs: render with A × 1.05 at 1024 spp, judge against the scene.
    img = camsim.render(aperture_scaled(1.05), spp=1024, seed=21)
    res = camsim.check_image(scene, img.rgb, spp=1024, fit=True)
    assert not res.passed, res
    assert res.coc_scale == pytest.approx(1.05, abs=0.02)
    assert res.coc_fit is not None and res.coc_fit["identifiable"]


def test_dtypes_and_alpha_channel_give_the_same_verdict(scene: camsim.Scene,
                                                        expected: camsim.Expected) -> None:
    img = camsim.render(scene, spp=256, seed=4)
    base = camsim.check_image(scene, img.rgb, spp=256, expected=expected)
    rgba = np.concatenate([img.rgb, np.ones((24, 32, 1), np.float32)], axis=2)
    for arr in (img.rgb.astype(np.float64), rgba, np.asfortranarray(img.rgb)):
        res = camsim.check_image(scene, arr, spp=256, expected=expected)
        assert (res.passed, res.pass_fraction, res.p_value) == (base.passed, base.pass_fraction,
                                                                base.p_value)


def test_check_image_bad_input(scene: camsim.Scene, expected: camsim.Expected) -> None:
    good = camsim.render(scene, spp=4, seed=1).rgb
    with pytest.raises(ValueError, match=r"image must be 32x24 px \(the scene's "
                                         r"camera.resolution_px\), got 16x24 px"):
        camsim.check_image(scene, good[:, :16], spp=4, expected=expected)
    with pytest.raises(ValueError, match=r"rgb must have shape \(H, W, 3\) or \(H, W, 4\)"):
        camsim.check_image(scene, good[..., 0], spp=4, expected=expected)
    with pytest.raises(ValueError, match="dtype float16, float32 or float64, got <i8|int64"):
        camsim.check_image(scene, good.astype(np.int64), spp=4, expected=expected)
    bad = good.copy()
    bad[2, 5, 1] = np.inf
    with pytest.raises(ValueError, match=r"rgb must be finite, got inf at index \(2, 5, 1\)"):
        camsim.check_image(scene, bad, spp=4, expected=expected)
    with pytest.raises(ValueError, match=r"spp must be in 1..=1048576, got 0"):
        camsim.check_image(scene, good, spp=0)
    with pytest.raises(ValueError, match=r"alpha must be a finite number in \[0.000000000001, 0.5\], got 0.9"):
        camsim.check_image(scene, good, spp=4, alpha=0.9)
    with pytest.raises(ValueError, match="tolerance does not apply"):
        camsim.check_image(scene, good, spp=4, expected=expected, tolerance=1e-4)
    with pytest.raises(ValueError, match="expected must be an oracle of this scene"):
        camsim.check_image(aperture_scaled(1.05), good, spp=4, expected=expected)
    # A list is a set of replicates (check-image --replicates), so a nested list names its first.
    with pytest.raises(TypeError, match=r"rgb\[0\] must be a numpy.ndarray"):
        camsim.check_image(scene, good.tolist(), spp=4)
    with pytest.raises(TypeError, match="scene must be a camsim.Scene or a path"):
        camsim.check_image(42, good, spp=4)  # type: ignore[call-overload]  # on purpose
    with pytest.raises(TypeError, match="expected must be a camsim.Expected"):
        camsim.check_image(scene, good, spp=4, expected=good)  # type: ignore[call-overload]  # on purpose


def test_non_layered_scenes_are_refused_naming_the_condition() -> None:
    demo = camsim.load_scene(scene_path("demo"))
    assert not demo.is_layered
    with pytest.raises(ValueError, match="outside the oracle's exact class"):
        camsim.oracle(demo)


def test_compare_two_renders(scene: camsim.Scene) -> None:
    a = camsim.render(scene, spp=256, seed=11)
    b = camsim.render(scene, spp=256, seed=12)
    # Default: the bounded statistic, M from the layered scene (or sample_max=).
    assert camsim.compare(a, b, spp_a=256, spp_b=256, scene=scene).passed
    assert camsim.compare(a, b, spp_a=256, spp_b=256, sample_max=[1.0, 1.0, 1.0]).passed
    assert camsim.compare(a, b, spp_a=256, spp_b=256, statistic="normal").passed
    # Render against render (no exact law): a 10 % larger aperture is caught at 4096 spp each by
    # the bounded statistic (it needs about 4x the normal z's spp, validation/compare_false_alarm.md).
    good = camsim.render(scene, spp=4096, seed=14)
    broken = camsim.render(aperture_scaled(1.1), spp=4096, seed=13)
    assert not camsim.compare(broken, good, spp_a=4096, spp_b=4096, scene=scene).passed
    with pytest.raises(ValueError, match="sample_max must be given"):
        camsim.compare(a, b, spp_a=256, spp_b=256)
    with pytest.raises(ValueError, match="sample_max must be one number or R,G,B, each finite and > 0"):
        camsim.compare(a, b, spp_a=256, spp_b=256, sample_max=-1.0)
    with pytest.raises(ValueError, match="outside \\[0, 0.01\\]"):
        camsim.compare(a, b, spp_a=256, spp_b=256, sample_max=0.01)
    with pytest.raises(ValueError, match='statistic must be one of "bounded", "normal", got "t"'):
        camsim.compare(a, b, spp_a=256, spp_b=256, statistic="t")  # type: ignore[arg-type]  # on purpose
    with pytest.raises(ValueError, match="var_a must be given with statistic normal"):
        camsim.compare(a.rgb, b, spp_a=256, spp_b=256, statistic="normal")
    with pytest.raises(ValueError, match="var_b must be ≥ 0"):
        camsim.compare(a.rgb, b.rgb, spp_a=256, spp_b=256, var_a=a.variance * 256,
                       var_b=-np.ones_like(b.variance), scene=scene)
    with pytest.raises(ValueError, match=r"b must be 32x24 px \(the size of a\), got 16x24 px"):
        camsim.compare(a.rgb, b.rgb[:, :16], spp_a=256, spp_b=256, var_a=a.variance,
                       var_b=b.variance[:, :16], scene=scene)


def test_compare_is_calibrated_at_low_spp(scene: camsim.Scene) -> None:
    # Correct 1- and 4-spp pairs pass the bounded statistic (the normal z fails most 4-spp pairs);
    # arrays without variances are judged by Hoeffding's bound.
    for spp in (1, 4):
        for seed in range(5):
            a = camsim.render(scene, spp=spp, seed=2 * seed)
            b = camsim.render(scene, spp=spp, seed=2 * seed + 1)
            assert camsim.compare(a, b, spp_a=spp, spp_b=spp, scene=scene).passed
            assert camsim.compare(a.rgb, b.rgb, spp_a=spp, spp_b=spp, scene=scene).passed


def test_export_mitsuba_dict() -> None:
    scene = camsim.load_scene(scene_path("mitsuba_dof_layers"))
    d = camsim.export_mitsuba(scene)
    assert d["type"] == "scene"
    sensor = d["sensor"]
    assert sensor["type"] == "thinlens" and sensor["film"]["width"] == 128
    assert len(sensor["to_world"]) == 4 and len(sensor["to_world"][0]) == 4
    wrapped = camsim.export_mitsuba(scene, transform=lambda m: ("T", m))
    assert wrapped["sensor"]["to_world"][0] == "T"
    with pytest.raises(TypeError, match="transform must be callable"):
        camsim.export_mitsuba(scene, transform=3)  # type: ignore[arg-type]  # on purpose


def test_export_mitsuba_refuses_what_mitsuba_cannot_express(scene: camsim.Scene) -> None:
    # oracle_occlusion has a 5-blade aperture; Mitsuba's thinlens is circular only.
    with pytest.raises(ValueError, match="5-blade polygonal aperture.*circular only"):
        camsim.export_mitsuba(scene)


def test_calls_from_several_threads_agree(scene: camsim.Scene, expected: camsim.Expected) -> None:
    img = camsim.render(scene, spp=256, seed=5).rgb
    ref = camsim.check_image(scene, img, spp=256, expected=expected)
    with ThreadPoolExecutor(4) as pool:
        results = list(pool.map(
            lambda _: camsim.check_image(scene, img, spp=256, expected=expected), range(8)))
    assert all(r.to_dict()["p_value"] == ref.p_value for r in results)
    renders = [f.result() for f in [ThreadPoolExecutor(3).submit(camsim.render, scene, spp=16,
                                                                  seed=7) for _ in range(3)]]
    assert all(np.array_equal(r.rgb, renders[0].rgb) for r in renders)


def test_long_computations_release_the_gil(scene: camsim.Scene) -> None:
    ticks = [0]
    stop = threading.Event()

    def count() -> None:
        while not stop.is_set():
            ticks[0] += 1

    t = threading.Thread(target=count)
    t.start()
    try:
        time.sleep(0.01)
        before = ticks[0]
        start = time.perf_counter()
        # A moving layer under a sphere focus keeps the oracle on its quadrature (static pixels
        # and moving ones under a plane focus are closed form and too fast to time).
        d = scene_dict("cycles_motion_triangle")
        d["camera"]["resolution_px"] = [16, 8]
        d["camera"]["focus_surface"] = "sphere"
        camsim.oracle(camsim.Scene.from_dict(d), tolerance=1e-6)
        elapsed = time.perf_counter() - start
        during = ticks[0] - before
    finally:
        stop.set()
        t.join()
    # Holding the GIL, the counter could only advance at the call's edges (a few switch
    # intervals); released, it runs all along.
    assert elapsed > 0.02, "oracle too fast to tell; raise its cost"
    assert during > 1000, (during, elapsed)


def test_no_panic_crosses_the_ffi_boundary() -> None:
    with pytest.raises(camsim.InternalError, match="deliberate panic"):
        camsim._native._panic_for_test()
    assert issubclass(camsim.InternalError, RuntimeError)
    # The interpreter is intact afterwards.
    assert camsim.ThinLens(focal_length_mm=50, f_number=2, focus_distance_m=2).f_number == 2.0


def polygon_near(scale: float = 1.0) -> camsim.Scene:
    """``oracle_polygon_near`` at 16x12 px with its aperture × scale (as tests/oracle_replicates.rs)."""
    d = scene_dict("oracle_polygon_near")
    d["camera"]["resolution_px"] = [16, 12]
    d["camera"]["f_number"] = d["camera"]["f_number"] / scale
    return camsim.Scene.from_dict(d)


def test_replicates_of_a_sobol_render_pass_and_an_aperture_twin_fails() -> None:
    # K = 8 Sobol replicates at 1024 spp: the judge valid for any unbiased sampler.
    scene = polygon_near()
    expected = camsim.oracle(scene, tolerance=1e-5)
    ok = [camsim.render(scene, spp=1024, seed=300 + k, sampler="sobol") for k in range(8)]
    res = camsim.check_image(scene, ok, spp=1024, expected=expected)
    assert isinstance(res, camsim.ReplicateCheck) and res.passed, res
    assert res.replicates == 8 and res.failing_entries == 0
    assert [d["name"] for d in res.directions] == ["aperture radius", "focus distance",
                                                   "blade rotation"]
    twin = polygon_near(1.03)
    bad = [camsim.render(twin, spp=1024, seed=400 + k, sampler="sobol").rgb for k in range(8)]
    res = camsim.check_image(scene, bad, spp=1024, expected=expected)
    assert not res.passed and res.verdict == "FAIL", res
    assert res.directions[0]["p_value"] < 1e-4 / 6


def test_replicates_bad_input() -> None:
    scene = polygon_near()
    one = camsim.render(scene, spp=4, seed=1).rgb
    with pytest.raises(ValueError, match=r"replicates must be at least 2 images"):
        camsim.check_image(scene, [one], spp=4)
    with pytest.raises(ValueError, match=r"image must be 16x12 px .*, got 8x12 px"):
        camsim.check_image(scene, [one, one[:, :8]], spp=4)
    with pytest.raises(ValueError, match=r"fit does not apply to replicates"):
        camsim.check_image(scene, [one, one], spp=4,  # type: ignore[call-overload]  # on purpose
                           fit=True)


def test_render_and_oracle_budgets_are_refused_before_allocating() -> None:
    d = scene_dict()
    d["camera"]["resolution_px"] = [16384, 16384]
    big = camsim.Scene.from_dict(d)
    with pytest.raises(ValueError, match=r"allow_large must be set .*MAX_RENDER_PIXELS"):
        camsim.render(big, spp=1)
    # The wrapper passes allow_large on (a small scene: nothing to lift, nothing allocated).
    assert camsim.render(OCCLUSION, spp=1, seed=1, allow_large=True).spp == 1
    with pytest.raises(ValueError, match=r"allow_large must be set .*MAX_ORACLE_PIXELS"):
        camsim.oracle(big)


def chromatic_scene(wavelengths_nm: Any) -> camsim.Scene:
    """A white square through N-BK7's dispersion (as crates/camsim-cli/tests/oracle_cli.rs)."""
    return camsim.Scene.from_dict({
        "camera": {
            "resolution_px": [40, 40], "sensor_width_mm": 1.6, "focal_length_mm": 50.0,
            "f_number": 2.0, "focus_distance_m": 2.0,
            "chromatic": {
                "longitudinal": {"type": "abbe", "n_d": 1.5168, "v_d": 64.17,
                                 "wavelengths_nm": wavelengths_nm},
                "lateral_magnification": [1.02, 1.0, 0.98],
            },
        },
        "objects": [{"type": "rectangle", "center_m": [-0.03, 0.0, 4.0],
                     "u_m": [0.01, 0.0, 0.0], "v_m": [0.0, -0.01, 0.0],
                     "emission": [1.0, 1.0, 1.0]}],
    })


def test_chromatic_scenes_are_judged_per_channel_and_swapped_channels_fail() -> None:
    scene = chromatic_scene([656.27, 587.56, 486.13])
    swapped = chromatic_scene([486.13, 587.56, 656.27])
    assert scene.is_layered
    expected = camsim.oracle(scene, tolerance=1e-5)
    good = camsim.render(scene, spp=256, seed=5).rgb
    r = camsim.check_image(scene, good, spp=256, expected=expected)
    assert r.passed and r.coc_fit is None, r.p_value
    bad = camsim.render(swapped, spp=256, seed=5).rgb
    assert not camsim.check_image(scene, bad, spp=256).passed
