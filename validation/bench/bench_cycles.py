#!/usr/bin/env python3
"""Side-by-side speed: camsim vs Blender 5.0.1 Cycles (CPU) on the same scene, same run.

    validation/bench/bench_cycles.sh [SCENE] [--spp N] [--threads T] [--error-spp 4,16,64]

1. Throughput: camsim (`camsim render --stats`, release build; independent and Sobol samplers) and
   Cycles on the scene exported by `camsim export cycles --format bpy`: same resolution, spp and
   thread count (Cycles `threads_mode FIXED`), each warmed up once. Cycles' time is the wall time
   of `bpy.ops.render.render` (scene sync, BVH build and the EXR write included, as camsim's
   includes parsing and its EXR write). Prints camera samples/s, the ratio, and CPU-second rates.
2. Time to equal error: RMSE against a reference vs wall time over an spp ladder, for camsim's
   samplers and Cycles' default (Tabulated Sobol) pattern. The reference is `camsim oracle` when
   the scene is layered; otherwise a 16×-spp camsim independent render (another seed) whose own
   MSE is subtracted. Curves are fitted as RMSE = a·t^(−b); the target is Cycles' RMSE at its
   largest spp.
Every figure is printed with /proc/loadavg: the machine may be shared.
"""
import argparse
import json
import math
import os
import re
import resource
import runpy
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "cycles"))
import render_refs as rr  # noqa: E402  (camsim_binary, read_exr_rgb)


def loadavg():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def camsim_render(scene, spp, threads, sampler, out, seed=1):
    cmd = [rr.camsim_binary(), "render", scene, "--out", out, "--spp", str(spp), "--threads",
           str(threads), "--sampler", sampler, "--seed", str(seed), "--quiet", "--stats"]
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    res = subprocess.run(cmd, check=True, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    m = re.search(r"in ([0-9.]+) s", res.stdout)
    return (float(m.group(1)) if m else wall), cpu


def var_mean(path):
    import OpenEXR
    with OpenEXR.File(path) as f:
        ch = f.channels()
        return float(np.mean([np.asarray(ch[c + ".var"].pixels).mean() for c in "RGB"]))


class Cycles:
    def __init__(self, scene_path, threads, workdir):
        import bpy
        self.bpy = bpy
        script = rr.export_script(scene_path)
        runpy.run_path(script)
        os.unlink(script)
        self.scene = bpy.context.scene
        self.scene.render.threads_mode = "FIXED"
        self.scene.render.threads = threads
        self.out = os.path.join(workdir, "cycles.exr")

    def render(self, spp, seed=1):
        """(wall s, CPU s, image)."""
        self.scene.cycles.samples = spp
        self.scene.cycles.seed = seed
        self.scene.render.filepath = self.out
        c0 = time.process_time()
        t0 = time.perf_counter()
        self.bpy.ops.render.render(write_still=True)
        wall = time.perf_counter() - t0
        cpu = time.process_time() - c0
        return wall, cpu, rr.read_exr_rgb(self.out)


def cycles_throughput(args):
    """Cycles alone at --spp: one warm-up, then the median of 3 (wall and CPU s of
    `bpy.ops.render.render`, which includes scene sync, BVH build and the EXR write)."""
    import bpy
    with open(args.scene) as f:
        w, h = json.load(f)["camera"]["resolution_px"]
    tmp = tempfile.mkdtemp()
    cy = Cycles(args.scene, args.threads, tmp)
    cy.render(max(1, args.spp // 8))
    runs = [cy.render(args.spp)[:2] for _ in range(3)]
    wall = sorted(r[0] for r in runs)[1]
    cpu = sorted(r[1] for r in runs)[1]
    samples = w * h * args.spp
    return {"wall_s": wall, "cpu_s": cpu, "runs": runs, "samples_per_s": samples / wall,
            "samples_per_cpu_s_x_threads": samples / cpu * args.threads, "load": loadavg(),
            "blender": bpy.app.version_string}


def fit_time_to(target, points):
    xs = [math.log(t) for t, _ in points]
    ys = [math.log(e) for _, e in points]
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    a = my - b * mx
    return math.exp((math.log(target) - a) / b), b


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene", nargs="?",
                    default=os.path.join(rr.REPO, "data", "scenes", "bench_dof.json"))
    ap.add_argument("--spp", type=int, default=256, help="spp of the throughput runs")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--error-spp", default="4,16,64")
    ap.add_argument("--throughput-json", action="store_true",
                    help="only time Cycles at --spp (warm-up, then median of 3) and print one JSON object "
                         "(bench_suite.py's Cycles column)")
    args = ap.parse_args()
    import bpy
    if args.throughput_json:
        print(json.dumps(cycles_throughput(args)))
        return
    ladder = [int(s) for s in args.error_spp.split(",")]
    with open(args.scene) as f:
        w, h = json.load(f)["camera"]["resolution_px"]
    samples = w * h * args.spp
    print(f"scene {args.scene}: {w}x{h}, {args.spp} spp, {args.threads} threads; Blender "
          f"{bpy.app.version_string}; {os.cpu_count()} cores; load {loadavg()}")
    tmp = tempfile.mkdtemp()
    out = os.path.join(tmp, "camsim.exr")
    cy = Cycles(args.scene, args.threads, tmp)
    # --- throughput ---
    camsim_render(args.scene, max(1, args.spp // 8), args.threads, "independent", out)
    cy.render(max(1, args.spp // 8))
    rates = {}
    for sampler in ("independent", "sobol"):
        t, cpu = camsim_render(args.scene, args.spp, args.threads, sampler, out)
        rates[f"camsim {sampler}"] = (samples / t, samples / cpu * args.threads, loadavg())
    t, cpu, _ = cy.render(args.spp)
    rates["cycles cpu"] = (samples / t, samples / cpu * args.threads, loadavg())
    for k, (wall, cpu, load) in rates.items():
        print(f"  {k:20s} {wall / 1e6:8.3f} M camera samples/s wall; {cpu / 1e6:8.3f} M/s "
              f"CPU-based (samples / CPU s × {args.threads}); load {load}")
    for k in ("camsim independent", "camsim sobol"):
        print(f"  ratio {k} / cycles = {rates[k][0] / rates['cycles cpu'][0]:.2f} wall, "
              f"{rates[k][1] / rates['cycles cpu'][1]:.2f} CPU-based")
    # --- time to equal error ---
    ref_path = os.path.join(tmp, "ref.exr")
    res = subprocess.run([rr.camsim_binary(), "oracle", args.scene, "--out", ref_path],
                         capture_output=True, text=True)
    ref_mse = 0.0
    if res.returncode == 0:
        kind = "camsim oracle (exact)"
    else:
        ref_spp = 16 * max(ladder)
        camsim_render(args.scene, ref_spp, args.threads, "independent", ref_path, seed=987654321)
        ref_mse = var_mean(ref_path)
        kind = f"camsim independent {ref_spp} spp (seed 987654321), its MSE {ref_mse:.3g} subtracted"
    ref = rr.read_exr_rgb(ref_path)

    def rmse(img):
        return math.sqrt(max(float(((img - ref) ** 2).mean()) - ref_mse, 1e-30))

    print(f"time to equal error; reference: {kind}; load {loadavg()}")
    curves = {}
    for sampler in ("sobol", "independent"):
        pts = []
        for spp in ladder:
            t, _ = camsim_render(args.scene, spp, args.threads, sampler, out, seed=2)
            pts.append((t, rmse(rr.read_exr_rgb(out))))
        curves[f"camsim {sampler}"] = pts
    pts = []
    for spp in ladder:
        t, _, img = cy.render(spp, seed=2)
        pts.append((t, rmse(img)))
    curves["cycles cpu"] = pts
    for k, p in curves.items():
        print(f"  {k:20s} " + "  ".join(f"{t:.3f}s:{e:.5f}" for t, e in p))
    target = curves["cycles cpu"][-1][1]
    times = {k: fit_time_to(target, p) for k, p in curves.items()}
    for k, (t, b) in times.items():
        print(f"  {k:20s} time to RMSE {target:.5f}: {t:.4f} s (slope {b:.2f})")
    for k in ("camsim sobol", "camsim independent"):
        print(f"  ratio time-to-error cycles / {k} = {times['cycles cpu'][0] / times[k][0]:.2f}; "
              f"load {loadavg()}")


if __name__ == "__main__":
    main()
