"""camsim.lens_info: the request of `camsim lens info --json`, with Optiland's numbers."""

import pytest

import camsim
from conftest import lens_path


def test_lens_info_gives_the_cardinal_points_in_mm() -> None:
    info = camsim.lens_info(lens_path("dgauss.50mm.dat"))
    # Optiland 0.6.3 (validation/lenses/optiland.json).
    assert info["efl_mm"] == pytest.approx(50.358166958, abs=1e-8)
    assert info["bfd_mm"] == pytest.approx(36.105905239, abs=1e-8)
    assert info["entrance_pupil_diameter_mm"] == pytest.approx(24.805104354, abs=1e-8)
    assert info["exit_pupil_z_mm"] == pytest.approx(14.268643261, abs=1e-8)
    assert info["working_f_number"] == info["f_number"]
    near = camsim.lens_info(lens_path("dgauss.50mm.dat"), focus_distance_m=1.0)
    assert near["film_z_mm"] > info["film_z_mm"]


def test_lens_info_refuses_bad_input_with_value_error() -> None:
    with pytest.raises(ValueError, match="focus_distance_m must be"):
        camsim.lens_info(lens_path("dgauss.50mm.dat"), focus_distance_m=0.01)
    with pytest.raises(ValueError, match="cannot read lens file"):
        camsim.lens_info(lens_path("no-such.dat"))
