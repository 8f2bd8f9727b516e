#!/usr/bin/env python3
"""Side-by-side speed: camsim vs Mitsuba 3 (scalar_rgb, llvm_ad_rgb) on the same scene, same run.

    validation/bench/bench_mitsuba.sh [SCENE] [--spp N] [--threads T]

1. Throughput: camsim (`camsim render --stats`, release build) and Mitsuba `scalar_rgb` and
   `llvm_ad_rgb` on the scene exported by `camsim export mitsuba`: same resolution, spp and thread
   count; each warmed up once (llvm: kernel compiled and cached) before the timed run. Prints
   camera samples/s and the ratios.
2. Time to equal error: RMSE against a reference image vs wall time, for camsim's Owen-scrambled
   Sobol and each Mitsuba sampler (independent, stratified, multijitter, ldsampler) on llvm_ad_rgb.
   The reference is `camsim oracle` when the scene is in the exact (layered) class; otherwise a
   16x-spp camsim render with the independent sampler and another seed (said so in the output),
   whose own MSE (its mean variance channel) is subtracted from every MSE. Each curve is fitted as RMSE = a·t^(−b) in
   log-log, and the time to reach the target RMSE (Mitsuba's best at its largest spp) is compared.
   camsim's independent sampler gets a curve too, to show what the Sobol sampler buys.
3. CPU-seconds throughput beside wall clock, for a shared machine: samples / (user + sys CPU s)
   × threads. camsim: the child process's rusage (includes scene parsing and the EXR/PNG write);
   Mitsuba: this process's CPU time over the render call.
"""
import argparse
import json
import math
import os
import re
import resource
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "mitsuba"))
import common  # noqa: E402


def read_rgb(path):
    """R, G, B of any EXR (camsim's, Mitsuba's), by channel name, as an (H, W, 3) array."""
    import mitsuba as mi
    import numpy as np
    bmp = mi.Bitmap(path)
    names = [f.name for f in bmp.struct_()]
    arr = np.array(bmp, dtype=np.float64).reshape(bmp.height(), bmp.width(), len(names))
    return np.stack([arr[..., names.index(c)] for c in ("R", "G", "B")], axis=-1)


def var_mean(path):
    """Mean over pixels and channels of an EXR's R.var, G.var, B.var (variance of the mean)."""
    import mitsuba as mi
    import numpy as np
    bmp = mi.Bitmap(path)
    names = [f.name for f in bmp.struct_()]
    arr = np.array(bmp, dtype=np.float64).reshape(bmp.height(), bmp.width(), len(names))
    return np.mean([arr[..., names.index(c + ".var")].mean() for c in ("R", "G", "B")])


def camsim_render(scene, spp, threads, sampler, out, seed=1):
    cmd = [common.camsim_binary(), "render", scene, "--out", out, "--spp", str(spp), "--threads",
           str(threads), "--sampler", sampler, "--seed", str(seed), "--quiet", "--stats"]
    t0 = time.perf_counter()
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    res = subprocess.run(cmd, check=True, capture_output=True, text=True)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    wall = time.perf_counter() - t0
    global LAST_CPU_S
    LAST_CPU_S = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    m = re.search(r"in ([0-9.]+) s", res.stdout)
    return (float(m.group(1)) if m else wall), wall


def mitsuba_render(mod, spp, sampler="independent", seed=1):
    import mitsuba as mi
    d = common.set_spp_seed(mod.scene_dict(), spp, seed)
    d["sensor"]["sampler"]["type"] = sampler
    scene = mi.load_dict(d)
    import numpy as np
    t0 = time.perf_counter()
    c0 = time.process_time()
    img = mi.render(scene, spp=spp, seed=seed)
    arr = np.array(img, dtype=np.float64)  # forces evaluation on llvm
    global LAST_CPU_S
    LAST_CPU_S = time.process_time() - c0
    return time.perf_counter() - t0, arr[..., :3]


LAST_CPU_S = float("nan")  # CPU seconds (user + sys) of the last timed render


def fit_time_to(rmse_target, points):
    """points: [(time, rmse)]; log-log least squares; returns the time at rmse_target."""
    xs = [math.log(t) for t, _ in points]
    ys = [math.log(e) for _, e in points]
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    a = my - b * mx
    return math.exp((math.log(rmse_target) - a) / b), b


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scene", nargs="?", default=os.path.join(common.REPO, "data", "scenes", "bench_dof.json"))
    ap.add_argument("--spp", type=int, default=64, help="spp of the throughput runs (issue: 1024)")
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--error-spp", default="4,16,64", help="spp ladder for the error curves")
    args = ap.parse_args()
    import drjit as dr
    import mitsuba as mi
    import numpy as np
    ladder = [int(s) for s in args.error_spp.split(",")]
    with open(args.scene) as f:
        w, h = json.load(f)["camera"]["resolution_px"]
    samples = w * h * args.spp
    try:
        load = os.getloadavg()
    except OSError:
        load = (float("nan"),) * 3
    print(f"scene {args.scene}: {w}x{h}, {args.spp} spp, {args.threads} threads; "
          f"{os.cpu_count()} cores, load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f}")
    tmp = tempfile.mkdtemp()
    out = os.path.join(tmp, "camsim.exr")
    # --- throughput ---
    camsim_render(args.scene, max(1, args.spp // 8), args.threads, "independent", out)  # warm-up
    results = {}
    cpu_rate = {}
    for sampler in ("independent", "sobol"):
        t, wall = camsim_render(args.scene, args.spp, args.threads, sampler, out)
        results[f"camsim {sampler}"] = samples / t
        cpu_rate[f"camsim {sampler}"] = samples / LAST_CPU_S * args.threads
    dr.set_thread_count(args.threads)
    for variant in ("scalar_rgb", "llvm_ad_rgb"):
        mi.set_variant(variant)
        mod = common.export_dict_module(args.scene)
        mitsuba_render(mod, max(1, args.spp // 8))  # warm-up (llvm: compiles and caches kernels)
        t, _ = mitsuba_render(mod, args.spp)
        results[f"mitsuba {variant}"] = samples / t
        cpu_rate[f"mitsuba {variant}"] = samples / LAST_CPU_S * args.threads
    for k, v in results.items():
        print(f"  {k:28s} {v / 1e6:8.2f} M camera samples/s wall; "
              f"{cpu_rate[k] / 1e6:8.2f} M/s CPU-based (samples / CPU s x {args.threads})")
    llvm = results["mitsuba llvm_ad_rgb"]
    for k in ("camsim independent", "camsim sobol"):
        print(f"  ratio {k} / mitsuba llvm_ad_rgb = {results[k] / llvm:.2f} wall, "
              f"{cpu_rate[k] / cpu_rate['mitsuba llvm_ad_rgb']:.2f} CPU-based (target ≥ 2)")
    print(f"  ratio camsim independent / mitsuba scalar_rgb = {results['camsim independent'] / results['mitsuba scalar_rgb']:.2f}")
    # --- reference image ---
    ref_path = os.path.join(tmp, "exact.exr")
    res = subprocess.run([common.camsim_binary(), "oracle", args.scene, "--out", ref_path],
                         capture_output=True, text=True)
    ref_mse = 0.0
    if res.returncode == 0:
        ref_kind = "camsim oracle (exact)"
    else:
        # Independent sampler and another seed, so no renderer under test shares its samples; its
        # own mean-squared error (mean variance channel) is subtracted from every MSE below.
        ref_spp = 16 * max(ladder)
        camsim_render(args.scene, ref_spp, args.threads, "independent", ref_path, seed=987654321)
        ref_mse = float(var_mean(ref_path))
        ref_kind = (f"camsim independent at {ref_spp} spp, seed 987654321, its MSE {ref_mse:.3g} subtracted "
                    f"(no exact oracle for this scene: "
                    f"{res.stderr.strip().splitlines()[-1] if res.stderr.strip() else res.returncode})")
    ref = read_rgb(ref_path)

    def rmse(img):
        return math.sqrt(max(float(((img - ref) ** 2).mean()) - ref_mse, 1e-30))

    print(f"time to equal error; reference: {ref_kind}")
    curves = {}
    for sampler in ("sobol", "independent"):
        pts = []
        for spp in ladder:
            t, _ = camsim_render(args.scene, spp, args.threads, sampler, out)
            e = rmse(read_rgb(out))
            pts.append((t, e))
        curves[f"camsim {sampler}"] = pts
    mi.set_variant("llvm_ad_rgb")
    mod = common.export_dict_module(args.scene)
    for sampler in ("independent", "stratified", "multijitter", "ldsampler"):
        pts = []
        for spp in ladder:
            mitsuba_render(mod, spp, sampler)  # warm-up for this spp
            t, img = mitsuba_render(mod, spp, sampler, seed=2)
            pts.append((t, rmse(img)))
        curves[f"mitsuba llvm {sampler}"] = pts
    for k, pts in curves.items():
        print(f"  {k:28s} " + "  ".join(f"{t:.3f}s:{e:.5f}" for t, e in pts))
    mitsuba_keys = [k for k in curves if k.startswith("mitsuba")]
    target = min(curves[k][-1][1] for k in mitsuba_keys)
    times = {k: fit_time_to(target, v) for k, v in curves.items()}
    best = min(mitsuba_keys, key=lambda k: times[k][0])
    for k, (t, b) in times.items():
        print(f"  {k:28s} time to RMSE {target:.5f}: {t:.4f} s (slope {b:.2f})")
    print(f"  ratio time-to-error {best} / camsim sobol = {times[best][0] / times['camsim sobol'][0]:.2f} (target ≥ 4)")


if __name__ == "__main__":
    main()
