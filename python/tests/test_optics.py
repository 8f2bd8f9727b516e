"""ThinLens and coc(): the Rust tests' values, the CLI's keys, and the errors."""
import math
from typing import Dict

import pytest

import camsim


def thin_lens_coc_mm(f_mm: float, n: float, s1_m: float, s2_m: float) -> float:
    # c = A·f·(S2 − S1)/(S2·(S1 − f)), all in mm (papers/thin-lens-coc.md).
    a = f_mm / n
    s1, s2 = s1_m * 1e3, s2_m * 1e3
    return a * f_mm * (s2 - s1) / (s2 * (s1 - f_mm))


def test_coc_of_the_issue_example() -> None:
    lens = camsim.ThinLens(focal_length_mm=50, f_number=2.0, focus_distance_m=2.0)
    c = lens.coc_diameter_mm(depth_m=4.0)
    assert c == pytest.approx(0.32051282051282054, rel=1e-12)
    assert c == pytest.approx(thin_lens_coc_mm(50, 2, 2, 4), rel=1e-12)


@pytest.mark.parametrize("depth_m", [0.5, 1.0, 1.9, 2.0, 3.0, 100.0])
def test_signed_coc_sign_and_magnitude(depth_m: float) -> None:
    lens = camsim.ThinLens(focal_length_mm=50, aperture_diameter_mm=25, focus_distance_m=2.0)
    signed = lens.signed_coc_mm(depth_m)
    assert abs(signed) == pytest.approx(lens.coc_diameter_mm(depth_m), rel=1e-15)
    assert signed == pytest.approx(thin_lens_coc_mm(50, 2, 2, depth_m), rel=1e-12, abs=1e-15)
    assert math.copysign(1, signed) == (1 if depth_m >= 2.0 else -1) or signed == 0


def test_lens_accessors_and_repr() -> None:
    lens = camsim.ThinLens(focal_length_mm=50, f_number=2.0, focus_distance_m=2.0)
    assert lens.aperture_diameter_mm == pytest.approx(25.0)
    assert lens.image_distance_mm == pytest.approx(50 * 2000 / 1950, rel=1e-12)
    d = lens.to_dict()
    assert d["focal_length_mm"] == pytest.approx(50) and d["focus_distance_m"] == 2.0
    assert "ThinLens(focal_length_mm=50" in repr(lens)
    near, far = lens.dof_limits_m(coc_limit_mm=0.03)
    assert near < 2.0 < far
    assert lens.hyperfocal_m() == pytest.approx(lens.hyperfocal_m(coc_limit_mm=0.03))


def test_coc_dict_matches_the_lens() -> None:
    d = camsim.coc(focal_length_mm=50, f_number=2, focus_distance_m=2, depth_m=4)
    lens = camsim.ThinLens(focal_length_mm=50, f_number=2, focus_distance_m=2)
    assert d["coc_diameter_mm"] == pytest.approx(lens.coc_diameter_mm(4.0), rel=1e-15)
    assert d["side"] == "behind focus"
    assert d["hyperfocal_m"] == pytest.approx(lens.hyperfocal_m(), rel=1e-15)
    assert d["framing"] == "physical"
    # 36 mm over 1920 px under physical framing: c_px = c_mm · 1920/36 · f/v.
    assert d["coc_diameter_px"] > 0


def test_far_limit_beyond_hyperfocal_is_none_in_the_dict_and_inf_on_the_lens() -> None:
    d = camsim.coc(focal_length_mm=50, f_number=16, focus_distance_m=10, depth_m=4)
    assert d["dof_far_m"] is None
    lens = camsim.ThinLens(focal_length_mm=50, f_number=16, focus_distance_m=10)
    assert math.isinf(lens.dof_limits_m()[1])


@pytest.mark.parametrize(
    "kwargs, words",
    [
        (dict(focal_length_mm=-50, f_number=2, focus_distance_m=2), "focal_length_mm"),
        (dict(focal_length_mm=50, f_number=0, focus_distance_m=2), "f_number"),
        (dict(focal_length_mm=50, f_number=2, focus_distance_m=float("nan")), "focus_distance_m"),
        (dict(focal_length_mm=50, f_number=2, focus_distance_m=0.04), "exceed the focal length"),
    ],
)
def test_bad_lens_values_raise_value_error_naming_the_argument(kwargs: Dict[str, float],
                                                              words: str) -> None:
    with pytest.raises(ValueError, match=words):
        camsim.ThinLens(**kwargs)


def test_bad_lens_types_raise_type_error() -> None:
    with pytest.raises(TypeError):
        camsim.ThinLens(focal_length_mm="50",  # type: ignore[arg-type]  # on purpose
                        f_number=2, focus_distance_m=2)
    with pytest.raises(TypeError, match="exactly one"):
        camsim.ThinLens(focal_length_mm=50, f_number=2, aperture_diameter_mm=25,
                        focus_distance_m=2)
    with pytest.raises(TypeError):
        camsim.ThinLens(50, 2, 2)  # type: ignore[call-arg]  # keyword-only, as the CLI's flags


def test_depth_must_be_positive() -> None:
    lens = camsim.ThinLens(focal_length_mm=50, f_number=2, focus_distance_m=2)
    with pytest.raises(ValueError, match="depth_m must be a finite number > 0"):
        lens.coc_diameter_mm(depth_m=0.0)


def test_coc_accepts_the_contract_spelling_focus_m() -> None:
    a = camsim.coc(focal_length_mm=50, f_number=2, focus_m=2, depth_m=4)
    b = camsim.coc(focal_length_mm=50, f_number=2, focus_distance_m=2, depth_m=4)
    assert a == b
    assert abs(a["coc_diameter_mm"] - 0.3205) < 1e-3


def test_coc_errors_use_the_cli_wording() -> None:
    with pytest.raises(TypeError, match="not both"):
        camsim.coc(focal_length_mm=50, f_number=2, focus_m=2, focus_distance_m=2, depth_m=4)
    with pytest.raises(TypeError, match="focus_distance_m"):
        camsim.coc(focal_length_mm=50, f_number=2, depth_m=4)
    with pytest.raises(ValueError, match="width_px must be an integer ≥ 1"):
        camsim.coc(focal_length_mm=50, f_number=2, focus_distance_m=2, depth_m=4, width_px=0)
    with pytest.raises(ValueError, match="framing"):
        camsim.coc(focal_length_mm=50, f_number=2, focus_distance_m=2, depth_m=4,
                   framing="x")  # type: ignore[arg-type]  # on purpose
    # An integer outside its Rust type is a ValueError naming the argument (was PyO3's bare
    # OverflowError, which named none).
    with pytest.raises(ValueError, match="width_px"):
        camsim.coc(focal_length_mm=50, f_number=2, focus_distance_m=2, depth_m=4, width_px=-1)
