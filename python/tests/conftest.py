"""Shared fixtures: the repository's scene files and the camsim CLI binary (for agreement tests)."""
import os
import shutil
from typing import Optional

import pytest

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
SCENES = os.path.join(REPO, "data", "scenes")


def lens_path(name: str) -> str:
    """A prescription in data/lenses/."""
    return os.path.join(REPO, "data", "lenses", name)


def scene_path(name: str) -> str:
    return os.path.join(SCENES, name + ".json")


def cli_binary() -> Optional[str]:
    """$CAMSIM, else target/{debug,release}/camsim, else `camsim` on PATH; None if none exists."""
    env = os.environ.get("CAMSIM")
    if env:
        return env
    for profile in ("debug", "release"):
        path = os.path.join(REPO, "target", profile, "camsim")
        if os.path.exists(path):
            return path
    return shutil.which("camsim")


@pytest.fixture(scope="session")
def cli() -> str:
    """The camsim CLI. CI sets CAMSIM (so these tests must run there); elsewhere they are skipped
    when no binary has been built (`cargo build`)."""
    path = cli_binary()
    if path is None:
        if os.environ.get("CI"):
            pytest.fail("CI=true but no camsim binary: set CAMSIM or run cargo build first")
        pytest.skip("no camsim CLI binary (cargo build, or set CAMSIM)")
    return path
