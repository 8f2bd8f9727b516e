"""The cost of `camsim.check_image` in-process against `camsim check-image` on the same image.

    python python/bench/check_image_overhead.py [SCENE.json] [--spp N] [--repeat K] [--cli PATH]

Renders the scene once with the CLI (`camsim render --out render.exr`), then times, median of K:
- `cli`: `camsim check-image SCENE render.exr --spp N --no-fit` (a process: start, read the scene
  and the EXR, integrate the oracle, judge, print);
- `python`: `camsim.check_image(scene_path, rgb, spp=N)` on the EXR's pixels (`camsim.read_exr`):
  the same work in-process (scene load, oracle, judge) plus the numpy conversion;
- `python, expected=`: the judge alone, with the oracle computed once (`camsim.oracle`).
The machine load (/proc/loadavg) is printed with the figures: timings taken under load are noisy.
"""
import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import camsim

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))


def cpu_s():
    """CPU seconds (user + system) of this process's threads and its finished children."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def timed(f, repeat):
    """Median wall and CPU seconds of `f()` over `repeat` calls, and its last result. CPU time
    is far less sensitive than wall time to other jobs on a shared machine."""
    wall, cpu = [], []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), cpu_s()
        out = f()
        wall.append(time.perf_counter() - t0)
        cpu.append(cpu_s() - c0)
    return statistics.median(wall), statistics.median(cpu), out


def loadavg():
    try:
        return open("/proc/loadavg").read().split()[0]
    except OSError:
        return "?"


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("scene", nargs="?",
                    default=os.path.join(REPO, "data", "scenes", "oracle_occlusion.json"))
    ap.add_argument("--spp", type=int, default=256)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--cli", default=os.environ.get("CAMSIM",
                                                    os.path.join(REPO, "target", "release",
                                                                 "camsim")))
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        exr = os.path.join(tmp, "render.exr")
        subprocess.run([args.cli, "render", args.scene, "--out", exr, "--spp", str(args.spp),
                        "--quiet"], check=True)
        channels = camsim.read_exr(exr)
        rgb = np.stack([channels[c] for c in "RGB"], axis=-1)
        cmd = [args.cli, "check-image", args.scene, exr, "--spp", str(args.spp), "--no-fit"]
        print("load before: %s" % loadavg())
        t_cli, c_cli, p = timed(lambda: subprocess.run(cmd, capture_output=True, text=True),
                                args.repeat)
        t_py, c_py, res = timed(lambda: camsim.check_image(args.scene, rgb, spp=args.spp),
                                args.repeat)
        scene = camsim.load_scene(args.scene)
        expected = camsim.oracle(scene, tolerance=1e-5)
        t_judge, c_judge, res2 = timed(lambda: camsim.check_image(scene, rgb, spp=args.spp,
                                                         expected=expected), args.repeat)
        cli_verdict = "PASS" if p.returncode == 0 else "FAIL"
        w, h = scene.resolution_px
        print("load after:  %s" % loadavg())
        print("scene %s, %dx%d px, %d spp, median of %d" % (os.path.basename(args.scene), w, h,
                                                            args.spp, args.repeat))
        print("%-30s %10s %10s  verdict" % ("", "wall ms", "CPU ms"))
        print("%-30s %10.1f %10.1f  %s" % ("cli check-image --no-fit", 1e3 * t_cli, 1e3 * c_cli,
                                           cli_verdict))
        print("%-30s %10.1f %10.1f  %s" % ("python check_image", 1e3 * t_py, 1e3 * c_py,
                                           res.verdict))
        print("%-30s %10.1f %10.1f  %s" % ("python check_image(expected=)", 1e3 * t_judge,
                                           1e3 * c_judge, res2.verdict))
        print("overhead of the in-process call vs the CLI: wall %+.1f ms, CPU %+.1f ms"
              % (1e3 * (t_py - t_cli), 1e3 * (c_py - c_cli)))
        return 0 if res.verdict == cli_verdict == res2.verdict else 1


if __name__ == "__main__":
    sys.exit(main())
