#!/usr/bin/env python3
"""OpenCV as the peer of camsim's lens distortion (issue 25 B).

Run from the repository root (a fresh machine needs python3 and cargo):

    python3 validation/distortion/compare_opencv.py

It makes a venv (/tmp/venv-camsim-opencv, or $VENV) with opencv-python-headless and numpy,
re-runs itself there, and writes
- validation/distortion/opencv_points.json: per coefficient set, the camsim scene, OpenCV's K,
  distCoeffs, rvec/tvec, and OpenCV's numbers: cv2.projectPoints (cv2.fisheye.projectPoints) of a
  grid of world points, cv2.undistortPoints (cv2.fisheye.undistortPoints) of a grid of pixels;
- validation/distortion/results.md: the agreement table, from
  `cargo run --example distortion_opencv` (camsim's side, the same code `cargo test --test
  distortion_opencv` runs on the stored JSON).

Conventions (papers/lens-distortion.md §1): OpenCV's camera frame is camsim's camera space with y
negated (x right, y down, z forward): R = [right; -image_up; forward], t = -R·position.
K = [[f_px, 0, W/2], [0, f_px, H/2], [0, 0, 1]], f_px = d / pitch; pixel coordinates are camsim's
continuous film coordinates (OpenCV's pixel-centre convention would put the principal point at
W/2 - 1/2, a shift that cancels in every comparison here).
"""
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "validation" / "distortion"
VENV = Path(os.environ.get("VENV", "/tmp/venv-camsim-opencv"))
PINS = ["opencv-python-headless==5.1.0.95", "numpy==2.4.6"]


def ensure_venv():
    if os.environ.get("CAMSIM_OPENCV_VENV") == "1":
        return
    py = VENV / "bin" / "python"
    if not py.exists():
        subprocess.run([sys.executable, "-m", "venv", str(VENV)], check=True)
        subprocess.run([str(py), "-m", "pip", "install", "-q", *PINS], check=True)
    env = dict(os.environ, CAMSIM_OPENCV_VENV="1")
    sys.exit(subprocess.run([str(py), __file__, *sys.argv[1:]], env=env).returncode)


# (name, model, coefficients, focal_length_mm, framing, pose)
SETS = [
    ("barrel", "brown_conrady", dict(k1=-0.28, k2=0.07, p1=0.0008, p2=-0.0012), 24.0, "focal_length", "front"),
    ("pincushion", "brown_conrady", dict(k1=0.12, k2=0.03, k3=0.005, p1=-0.002, p2=0.001), 35.0, "physical", "tilted"),
    ("rational", "brown_conrady",
     dict(k1=-0.18, k2=0.05, k3=-0.005, k4=0.08, k5=-0.01, k6=0.002, p1=0.0005, p2=0.0007), 24.0, "physical", "tilted"),
    ("tangential", "brown_conrady", dict(k1=0.05, p1=0.01, p2=-0.008), 50.0, "focal_length", "tilted"),
    ("mustache", "brown_conrady", dict(k1=-0.2, k2=0.3, k3=-0.15), 28.0, "focal_length", "front"),
    ("fisheye", "fisheye", dict(k1=0.08, k2=-0.02, k3=0.003, k4=-0.0004), 16.0, "focal_length", "front"),
    ("fisheye_tilted", "fisheye", dict(k1=-0.03, k2=0.01, k3=-0.002, k4=0.0001), 18.0, "physical", "tilted"),
]
POSES = {
    "front": dict(position_m=[0.0, 0.0, 0.0], look_at_m=[0.0, 0.0, 1.0], up=[0.0, 1.0, 0.0]),
    "tilted": dict(position_m=[0.1, -0.05, -0.2], look_at_m=[0.3, 0.1, 2.0], up=[0.05, 1.0, 0.0]),
}
W, H, SENSOR_MM, FOCUS_M = 640, 426, 36.0, 3.0


def frame(pose):
    import numpy as np

    p, look, up = (np.array(pose[k], float) for k in ("position_m", "look_at_m", "up"))
    fwd = (look - p) / np.linalg.norm(look - p)
    right = np.cross(fwd, up)
    right /= np.linalg.norm(right)
    return p, right, np.cross(right, fwd), fwd


def main():
    import cv2
    import numpy as np

    sets = []
    for name, model, coeffs, f_mm, framing, pose_name in SETS:
        pose = POSES[pose_name]
        f = f_mm * 1e-3
        d = f if framing == "focal_length" else f * FOCUS_M / (FOCUS_M - f)
        f_px = d / (SENSOR_MM * 1e-3 / W)
        K = np.array([[f_px, 0, W / 2], [0, f_px, H / 2], [0, 0, 1.0]])
        pos, right, image_up, fwd = frame(pose)
        R = np.stack([right, -image_up, fwd])
        rvec, _ = cv2.Rodrigues(R)
        tvec = -R @ pos
        # World points from an ideal grid (within 1.15x the image's half-diagonal) at two depths,
        # plus two behind the camera.
        half_diag = np.hypot(W / 2, H / 2) / f_px
        lim = 1.15 * half_diag
        if model == "fisheye":
            lim = min(lim, np.tan(1.2))
        xs, ys = np.linspace(-lim, lim, 9) * 0.8, np.linspace(-lim, lim, 7) * 0.55
        cam_pts = [np.array([x * z, y * z, z]) for z in (1.5, 4.0) for x in xs for y in ys]
        cam_pts += [np.array([0.1, 0.0, -1.0]), np.array([0.0, 0.2, -0.5])]
        world = np.array([pos + R.T @ c for c in cam_pts])
        in_front = np.array([c[2] > 0 for c in cam_pts])
        if model == "fisheye":
            D = np.array([coeffs.get(k, 0.0) for k in ("k1", "k2", "k3", "k4")])
            proj, _ = cv2.fisheye.projectPoints(world[in_front].reshape(1, -1, 3), rvec, tvec, K, D)
        else:
            D = np.array([coeffs.get(k, 0.0) for k in ("k1", "k2", "p1", "p2", "k3", "k4", "k5", "k6")])
            proj, _ = cv2.projectPoints(world[in_front], rvec, tvec, K, D)
        proj = proj.reshape(-1, 2)
        projected, k = [], 0
        for front in in_front:
            projected.append(proj[k].tolist() if front else None)
            k += front
        # Pixels to undistort: a grid over the image (the fisheye's within 1.2 rad of the centre).
        us, vs = np.linspace(0.5, W - 0.5, 11), np.linspace(0.5, H - 0.5, 9)
        pix = np.array([[u, v] for u in us for v in vs])
        if model == "fisheye":
            pix = pix[np.hypot(pix[:, 0] - W / 2, pix[:, 1] - H / 2) / f_px < 1.2]
        crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 1000, 1e-14)
        src = pix.reshape(-1, 1, 2)
        if model == "fisheye":
            und = cv2.fisheye.undistortPoints(src, K, D, R=np.eye(3), P=K, criteria=crit)
        else:
            und = cv2.undistortPoints(src, K, D, R=np.eye(3), P=K, criteria=crit)
        und = und.reshape(-1, 2)
        # OpenCV's own round trip (its undistortion reprojected by its projection), for the table.
        ideal = np.stack([(und[:, 0] - W / 2) / f_px, (und[:, 1] - H / 2) / f_px, np.ones(len(und))], 1)
        if model == "fisheye":
            back, _ = cv2.fisheye.projectPoints(ideal.reshape(1, -1, 3), np.zeros(3), np.zeros(3), K, D)
        else:
            back, _ = cv2.projectPoints(ideal, np.zeros(3), np.zeros(3), K, D)
        roundtrip = float(np.abs(back.reshape(-1, 2) - pix).max())
        # Every pixel must be imaged by the model (inside the first fold's image): else OpenCV's
        # answer is not an inverse and the set is a bad test.
        assert roundtrip < 1e-6, f"{name}: OpenCV's round trip misses by {roundtrip} px"
        scene = {
            "version": 2,
            "camera": {
                "resolution_px": [W, H],
                "sensor_width_mm": SENSOR_MM,
                "focal_length_mm": f_mm,
                "f_number": 4.0,
                "focus_distance_m": FOCUS_M,
                "framing": framing,
                **pose,
                "distortion": {"type": model, **coeffs},
            },
        }
        sets.append({
            "name": name,
            "scene": scene,
            "camera_matrix": K.tolist(),
            "dist_coeffs": D.tolist(),
            "rvec": rvec.ravel().tolist(),
            "tvec": tvec.tolist(),
            "points_m": world.tolist(),
            "opencv_projected_px": projected,
            "distorted_px": pix.tolist(),
            "opencv_undistorted_px": und.tolist(),
            "opencv_roundtrip_max_px": roundtrip,
        })
    doc = {
        "source": "validation/distortion/compare_opencv.py",
        "opencv": cv2.__version__,
        "numpy": np.__version__,
        "functions": ["cv2.projectPoints", "cv2.undistortPoints (criteria COUNT|EPS, 1000, 1e-14)",
                      "cv2.fisheye.projectPoints", "cv2.fisheye.undistortPoints (same criteria)"],
        "sets": sets,
    }
    path = OUT / "opencv_points.json"
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(doc, indent=1) + "\n")
    os.replace(tmp, path)
    table = subprocess.run(
        ["cargo", "run", "--locked", "-q", "--example", "distortion_opencv", "--", str(path)],
        cwd=ROOT, check=True, capture_output=True, text=True).stdout
    res = OUT / "results.md"
    tmp = res.with_suffix(".md.tmp")
    tmp.write_text(
        "# camsim vs OpenCV: lens distortion (issue 25 B)\n\n"
        "Regenerated by `python3 validation/distortion/compare_opencv.py` (OpenCV "
        f"{cv2.__version__}, numpy {np.__version__}); the stored numbers are `opencv_points.json`, "
        "pinned by `cargo test --locked --test integration distortion_opencv::`. Bound: 1e-6 px.\n\n"
        "- forward: camsim's chief-ray projection (`Camera::film_from_camera`, what `camsim "
        "project` prints) against `projectPoints` of world points (camera pose through rvec/tvec);\n"
        "- inverse: camsim's Newton inverse (`Camera::ideal_film_px`) against `undistortPoints` "
        "(P = K) of a pixel grid;\n"
        "- outside: points camsim calls outside (behind the lens or off the image) where OpenCV's "
        "pixel is also off the image or the point is behind the camera (must equal the count);\n"
        "- OpenCV round trip: its undistortion re-projected by its projection (its own accuracy).\n\n"
        + table)
    os.replace(tmp, res)
    print(table)


if __name__ == "__main__":
    ensure_venv()
    main()
