"""Aperture and shutter samplers and their judges, with a power twin per judge."""
from __future__ import annotations

import math
from typing import TYPE_CHECKING, List, Tuple, TypedDict

import numpy as np
import pytest

import camsim

if TYPE_CHECKING:
    from camsim._native import _Method, _Shape


def test_sample_aperture_shape_dtype_and_reproducibility() -> None:
    pts = camsim.sample_aperture(shape="polygon", blades=6, method="rejection", n=1000, seed=1)
    assert pts.shape == (1000, 2) and pts.dtype == np.float64
    again = camsim.sample_aperture(shape="polygon", blades=6, method="rejection", n=1000, seed=1)
    assert np.array_equal(pts, again)
    other = camsim.sample_aperture(shape="polygon", blades=6, method="rejection", n=1000, seed=2)
    assert not np.array_equal(pts, other)
    # Sample i depends on (seed, i) only: a prefix of a longer run is the shorter run.
    longer = camsim.sample_aperture(shape="polygon", blades=6, method="rejection", n=1500, seed=1)
    assert np.array_equal(longer[:1000], pts)


class Aperture(TypedDict, total=False):
    """The aperture keywords of sample_aperture and check_samples."""
    shape: _Shape
    blades: int
    rotation_deg: float
    roundness: float
    squeeze: float
    vertices: List[Tuple[float, float]]


SAMPLERS: List[Tuple[Aperture, _Method]] = [
    (Aperture(shape="polygon", blades=6), "rejection"),
    (Aperture(shape="polygon", blades=6), "fan"),
    (Aperture(shape="polygon", blades=5, rotation_deg=15.0, roundness=0.5), "fan"),
    (Aperture(shape="circle"), "concentric"),
    (Aperture(shape="circle", squeeze=1.5), "polar"),
    (Aperture(shape="convex", vertices=[(1, 0), (0, 1), (-1, 0), (0, -0.5)]), "rejection"),
]


@pytest.mark.parametrize("kwargs, method", SAMPLERS)
def test_correct_samplers_pass_the_chi2_test(kwargs: Aperture, method: _Method) -> None:
    pts = camsim.sample_aperture(method=method, n=100_000, seed=1, **kwargs)
    res = camsim.check_samples(pts, **kwargs)
    assert res.passed, res
    assert res.verdict == "pass"
    assert 0 < res.dof and 1e-4 <= res.p_value <= 1.0 and res.statistic > 0


def test_power_twin_r_equals_u_disk_from_numpy_is_rejected() -> None:
    # The classic mistake: r = u instead of r = sqrt(u) crowds the centre.
    rng = np.random.default_rng(1)
    u, v = rng.random(100_000), rng.random(100_000)
    r, theta = u, 2 * math.pi * v
    pts = np.stack([r * np.cos(theta), r * np.sin(theta)], axis=1)
    res = camsim.check_samples(pts, shape="circle")
    assert not res.passed
    assert res.verdict == "rejected" and res.p_value < 1e-4
    # The same numpy code with sqrt passes: the twin differs only in the mistake.
    r = np.sqrt(u)
    good = np.stack([r * np.cos(theta), r * np.sin(theta)], axis=1)
    assert camsim.check_samples(good, shape="circle").passed


def test_cli_power_twin_polar_linear_is_rejected() -> None:
    pts = camsim.sample_aperture(shape="circle", method="polar-linear", n=100_000, seed=1)
    assert not camsim.check_samples(pts, shape="circle").passed


def test_points_outside_the_aperture_fail_hard() -> None:
    pts = camsim.sample_aperture(shape="circle", method="concentric", n=10_000, seed=3)
    pts[17] = (0.99, 0.99)
    res = camsim.check_samples(pts, shape="circle")
    assert not res.passed and res.verdict == "outside_domain"
    assert res.outside_count == 1 and res.first_outside == [0.99, 0.99]


@pytest.mark.parametrize("blades", range(3, 13))
def test_rejection_acceptance_rate_matches_the_rust_test(blades: int) -> None:
    # tests/aperture_gof.rs: acceptance = (n/2π)·sin(2π/n) exactly; measured within 5σ.
    analytic = blades / (2 * math.pi) * math.sin(2 * math.pi / blades)
    assert camsim.acceptance_rate(shape="polygon", blades=blades) == pytest.approx(analytic,
                                                                                  rel=1e-14)
    n = 100_000
    _, tries = camsim.sample_aperture(shape="polygon", blades=blades, method="rejection", n=n,
                                      seed=800 + blades, return_tries=True)
    sigma = math.sqrt(analytic * (1 - analytic) / tries)
    assert abs(n / tries - analytic) < 5 * sigma


def test_check_samples_bad_input() -> None:
    good = camsim.sample_aperture(shape="circle", method="polar", n=100, seed=1)
    with pytest.raises(TypeError, match="points must be a numpy.ndarray"):
        camsim.check_samples(good.tolist(), shape="circle")
    with pytest.raises(ValueError, match=r"points must have shape \(n, 2\)"):
        camsim.check_samples(np.zeros((10, 3)), shape="circle")
    with pytest.raises(ValueError, match="dtype float16, float32 or float64"):
        camsim.check_samples(np.zeros((10, 2), dtype=np.int64), shape="circle")
    bad = good.copy()
    bad[3, 1] = np.nan
    with pytest.raises(ValueError, match=r"points must be finite, got NaN at index \(3, 1\)"):
        camsim.check_samples(bad, shape="circle")
    with pytest.raises(ValueError, match=r"blades must be an integer in \[3, 1024\], got 2"):
        camsim.check_samples(good, shape="polygon", blades=2)
    with pytest.raises(ValueError, match="blades does not apply"):
        camsim.check_samples(good, shape="circle", blades=6)
    with pytest.raises(ValueError, match="resolution must be an odd integer"):
        camsim.check_samples(good, shape="circle", resolution=30)
    with pytest.raises(ValueError, match="shape must be"):
        camsim.check_samples(good, shape="hexagon")  # type: ignore[arg-type]  # on purpose
    with pytest.raises(TypeError):
        camsim.check_samples(good, shape="polygon", blades="six")  # type: ignore[arg-type]  # on purpose


def test_sample_aperture_bad_input() -> None:
    with pytest.raises(ValueError, match="does not apply to a circle"):
        camsim.sample_aperture(shape="circle", method="fan", n=10, seed=1)
    with pytest.raises(ValueError, match=r"n must be an integer in \[1, "):
        camsim.sample_aperture(shape="circle", method="polar", n=0, seed=1)
    with pytest.raises(ValueError, match="method must be one of"):
        camsim.sample_aperture(  # type: ignore[call-overload]  # on purpose
            shape="circle", method="spiral", n=10, seed=1)
    with pytest.raises(ValueError, match="squeeze"):
        camsim.sample_aperture(shape="circle", method="polar", squeeze=0.0, n=10, seed=1)


def test_result_repr_and_to_dict() -> None:
    pts = camsim.sample_aperture(shape="circle", method="concentric", n=5000, seed=1)
    res = camsim.check_samples(pts, shape="circle", resolution=11)
    d = res.to_dict()
    assert d["passed"] is True and d["verdict"] == "pass" and d["resolution"] == 11
    assert repr(res).startswith("camsim.SampleCheck(passed=True, verdict='pass'")


def test_sample_shutter_and_its_check() -> None:
    t = camsim.sample_shutter(curve="triangle", open_s=0.0, close_s=0.01, n=100_000, seed=1)
    assert t.shape == (100_000,) and t.dtype == np.float64
    assert t.min() >= 0.0 and t.max() <= 0.01
    res = camsim.check_shutter_samples(t, curve="triangle", open_s=0.0, close_s=0.01)
    assert res.passed, res
    assert res.curve == "triangle" and res.n == 100_000 and res.outside_support == 0


def test_power_twin_box_times_judged_as_triangle_are_rejected() -> None:
    t = np.random.default_rng(2).uniform(0.0, 0.01, 100_000)
    assert camsim.check_shutter_samples(t, curve="box", open_s=0.0, close_s=0.01).passed
    res = camsim.check_shutter_samples(t, curve="triangle", open_s=0.0, close_s=0.01)
    assert not res.passed and res.p_value < 1e-4


def test_shutter_times_outside_the_interval_fail_hard() -> None:
    t = camsim.sample_shutter(curve="box", open_s=0.0, close_s=1.0, n=10_000, seed=4)
    t[5] = 1.5
    res = camsim.check_shutter_samples(t, curve="box", open_s=0.0, close_s=1.0)
    assert not res.passed and res.outside_support == 1


def test_rolling_shutter_row_and_curves() -> None:
    t = camsim.sample_shutter(curve="trapezoid", rise=0.2, fall=0.3, open_s=0.0, close_s=0.02,
                              readout_s=0.01, rows=100, row=99, n=20_000, seed=5)
    assert t.min() >= 0.01 and t.max() <= 0.03
    assert camsim.check_shutter_samples(t, curve="trapezoid", rise=0.2, fall=0.3, open_s=0.0,
                                        close_s=0.02, readout_s=0.01, rows=100, row=99).passed
    t = camsim.sample_shutter(curve="tabulated", values=[0, 1, 1, 0.5], open_s=1.0, close_s=2.0,
                              n=20_000, seed=6)
    assert camsim.check_shutter_samples(t, curve="tabulated", values=[0, 1, 1, 0.5], open_s=1.0,
                                        close_s=2.0).passed


def test_shutter_bad_input() -> None:
    with pytest.raises(ValueError, match="open_s/close_s"):
        camsim.sample_shutter(open_s=1.0, close_s=0.0, n=10)
    with pytest.raises(ValueError, match="peak"):
        camsim.sample_shutter(curve="triangle", peak=2.0, open_s=0.0, close_s=1.0, n=10)
    with pytest.raises(ValueError, match="go together"):
        camsim.sample_shutter(open_s=0.0, close_s=1.0, readout_s=0.1, n=10)
    with pytest.raises(ValueError, match=r"times must have shape \(n,\) with n ≥ 2"):
        camsim.check_shutter_samples(np.zeros((3, 2)), open_s=0.0, close_s=1.0)
    with pytest.raises(TypeError):
        camsim.check_shutter_samples([0.1, 0.2],  # type: ignore[arg-type]  # on purpose
                                     open_s=0.0, close_s=1.0)
    with pytest.raises(ValueError, match="finite"):
        camsim.check_shutter_samples(np.array([0.1, np.inf]), open_s=0.0, close_s=1.0)
