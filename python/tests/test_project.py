"""`camsim.project` (issue 25 E): the chief-ray film position with distortion, as the CLI gives it."""
import json
import subprocess
from pathlib import Path

import pytest

import camsim

SCENE = {
    "camera": {
        "resolution_px": [320, 200], "sensor_width_mm": 36.0, "focal_length_mm": 24.0,
        "f_number": 4.0, "focus_distance_m": 3.0,
        "distortion": {"type": "brown_conrady", "k1": -0.2, "k2": 0.05, "p1": 0.001},
    }
}
POINTS = [(0.0, 0.0, 2.0), (0.5, -0.3, 3.0), (0.0, 0.0, -1.0), (50.0, 0.0, 1.0)]


def test_project_agrees_with_the_cli(cli: str, tmp_path: Path) -> None:
    path = tmp_path / "scene.json"
    path.write_text(json.dumps(SCENE))
    arg = ";".join(",".join(map(str, p)) for p in POINTS)
    out = subprocess.run([cli, "project", str(path), "--points-m", arg, "--json"],
                         capture_output=True, text=True, check=True).stdout
    cli_px = [p["film_px"] for p in json.loads(out)["points"]]
    py_px = camsim.project(camsim.Scene.from_dict(SCENE), POINTS)
    assert [list(p) if p != "outside" else p for p in py_px] == cli_px
    assert py_px[0] == pytest.approx((160.0, 100.0), abs=1e-12)
    assert py_px[2] == "outside" and py_px[3] == "outside"


def test_bad_points_name_the_keyword() -> None:
    with pytest.raises(ValueError, match="points_m"):
        camsim.project(camsim.Scene.from_dict(SCENE), [])
    with pytest.raises(ValueError, match="points_m"):
        camsim.project(camsim.Scene.from_dict(SCENE), [(0.0, float("nan"), 1.0)])


def test_per_channel_positions_follow_the_lateral_magnification(cli: str, tmp_path: Path) -> None:
    camera = {k: v for k, v in SCENE["camera"].items() if k != "distortion"}
    camera["chromatic"] = {"lateral_magnification": [1.02, 1.0, 0.98]}
    chromatic = {"camera": camera}
    scene = camsim.Scene.from_dict(chromatic)
    rgb = camsim.project(scene, POINTS[:2], per_channel=True)
    design = camsim.project(scene, POINTS[:2])
    for (r, g, b), d in zip(rgb, design):
        assert g == d
        for m, p in ((1.02, r), (0.98, b)):
            assert p != "outside" and d != "outside"
            assert p == pytest.approx((160.0 + m * (d[0] - 160.0), 100.0 + m * (d[1] - 100.0)),
                                      abs=1e-9)
    path = tmp_path / "chromatic.json"
    path.write_text(json.dumps(chromatic))
    arg = ";".join(",".join(map(str, p)) for p in POINTS[:2])
    out = subprocess.run([cli, "project", str(path), "--points-m", arg, "--json"],
                         capture_output=True, text=True, check=True).stdout
    cli_rgb = [p["film_px_rgb"] for p in json.loads(out)["points"]]
    assert [[list(q) for q in t] for t in rgb] == cli_rgb
    assert camsim.project(camsim.Scene.from_dict(SCENE), POINTS[:1], per_channel=True)[0] == (
        design[0], design[0], design[0])
