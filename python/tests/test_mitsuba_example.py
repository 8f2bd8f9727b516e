"""The Mitsuba 3 client (examples/python/mitsuba_check_image.py) in-process: skipped only when
mitsuba is not installed (CI installs it)."""
import importlib.util
import os

import pytest

mi = pytest.importorskip("mitsuba", reason="mitsuba 3 is not installed (pip install mitsuba==3.9.1)")

EXAMPLE = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "python",
                       "mitsuba_check_image.py")


@pytest.fixture(scope="module")
def example():
    spec = importlib.util.spec_from_file_location("mitsuba_check_image", EXAMPLE)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_mitsuba_render_passes_check_image(example, capsys):
    assert example.main(["--width-px", "64", "--spp", "64"]) == 0
    out = capsys.readouterr().out
    assert "verdict      PASS" in out


def test_power_twin_mitsuba_with_a_5_percent_wider_aperture_fails(example, capsys):
    assert example.main(["--width-px", "64", "--spp", "256", "--aperture-scale", "1.05"]) == 1
    out = capsys.readouterr().out
    assert "verdict      FAIL" in out
