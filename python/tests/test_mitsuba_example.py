"""The Mitsuba 3 clients (examples/python/mitsuba_check_image.py, mitsuba_sequential.py)
in-process: skipped only when mitsuba is not installed (CI installs it)."""
import importlib.util
import os
from types import ModuleType

import pytest

mi = pytest.importorskip("mitsuba", reason="mitsuba 3 is not installed (pip install mitsuba==3.9.1)")

REPO = os.path.join(os.path.dirname(__file__), "..", "..")
EXAMPLE = os.path.join(REPO, "examples", "python", "mitsuba_check_image.py")
# One defocused checkerboard behind focus, circular aperture, 32x24 px: a cheap oracle.
SCENE = os.path.join(REPO, "data", "scenes", "oracle_circle_far.json")


@pytest.fixture(scope="module")
def example() -> ModuleType:
    spec = importlib.util.spec_from_file_location("mitsuba_check_image", EXAMPLE)
    assert spec is not None and spec.loader is not None, EXAMPLE
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_mitsuba_render_passes_check_image(example: ModuleType,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    assert example.main([SCENE, "--spp", "256"]) == 0
    out = capsys.readouterr().out
    assert "verdict      PASS" in out


def test_power_twin_mitsuba_with_a_5_percent_wider_aperture_fails(
        example: ModuleType, capsys: pytest.CaptureFixture[str]) -> None:
    # (--fit never: the CoC fit costs ~20 oracle evaluations; test_images.py tests it.)
    assert example.main([SCENE, "--spp", "1024", "--aperture-scale", "1.05", "--fit", "never"]) == 1
    out = capsys.readouterr().out
    assert "verdict      FAIL" in out


SEQUENTIAL = os.path.join(REPO, "examples", "python", "mitsuba_sequential.py")


@pytest.fixture(scope="module")
def sequential() -> ModuleType:
    spec = importlib.util.spec_from_file_location("mitsuba_sequential", SEQUENTIAL)
    assert spec is not None and spec.loader is not None, SEQUENTIAL
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_mitsuba_passes_are_not_rejected_by_the_sequential_judge(
        sequential: ModuleType, capsys: pytest.CaptureFixture[str]) -> None:
    assert sequential.main([SCENE, "--pass-spp", "32", "--max-passes", "8"]) in (0, 3)
    assert "verdict      FAIL" not in capsys.readouterr().out


def test_mitsuba_passes_with_a_5_percent_wider_aperture_fail_early(
        sequential: ModuleType, capsys: pytest.CaptureFixture[str]) -> None:
    assert sequential.main([SCENE, "--pass-spp", "32", "--max-passes", "16",
                            "--aperture-scale", "1.05"]) == 1
    assert "verdict      FAIL" in capsys.readouterr().out
