#!/usr/bin/env python3
"""The benchmark suite, side by side: camsim vs Mitsuba 3.9.1 llvm_ad_rgb on every scene of
data/scenes/bench/, in one run.

    validation/bench/bench_mitsuba.sh --suite [--spp 256] [--threads 2] [--ladder 16,64,256,1024]
                                      [--scaling [--scaling-terms lights,oracle_outcomes,...]]
                                      [--out validation/bench/suite]

Run by any python, it first makes sure of Mitsuba: validation/mitsuba/install.sh installs
libllvm19 (apt-get) and the pinned venv (VENV, default .venv-mitsuba) when missing and prints
DRJIT_LIBLLVM_PATH; without Mitsuba in its own python the script re-executes under the venv's.

Per scene (the load average is printed with every figure, since the machine may be shared):
1. Throughput at --spp: camsim (independent and Sobol) render-only, the sample loop alone as
   `camsim bench` times it (median of 3; wall and process CPU), with each fixed cost beside it
   (scene parse, set-up and BVH, aux chief rays, EXR/PNG/sidecar writes, process start-up), and
   whole-process (`camsim render` from exec to exit); Mitsuba llvm_ad_rgb (independent; warmed up
   once so its kernels are compiled and cached; the timed call is `mi.render` plus reading the
   image back, median of 3), and Mitsuba's whole process too (a fresh python: import, scene load,
   `mi.render`, EXR write; median of 3), so both whole-process figures stand side by side. With --cycles-python (a venv with bpy 5.0.1), rows Mitsuba cannot
   express get Blender Cycles CPU instead (`bench_cycles.py --throughput-json`: the wall and CPU
   time of `bpy.ops.render.render`, median of 3, scene sync, BVH and EXR write included). Rows Mitsuba cannot express (camsim's
   exporter refuses: polygonal aperture, motion, SDF, lights on diffuse surfaces) are camsim-only,
   and the refusal is printed.
2. Time to equal error on every layered scene (`camsim oracle` succeeds): RMSE against the exact
   oracle image at each spp of --ladder, for camsim Sobol and independent and for each Mitsuba
   sampler (independent, stratified, multijitter, ldsampler). The common target is the RMSE that
   camsim Sobol reaches at the largest spp; each curve's time to reach it comes from a log-log
   least-squares fit of its last three points (interpolation for camsim, extrapolation for a
   sampler that never gets there). All points are kept in the results, with the ratio of
   camsim's mean variance channel to the true MSE (1 = an honest variance channel).
3. --scaling: render time against resolution, spp, object count and threads (1, 2), the sample
   loop's CPU per sample against the number of point and of rectangle lights, the oracle's time
   against image size and layer count, and the oracle's and the judge's (check-image with and
   without the CoC fit) against the outcomes a pixel can reach, each with a fitted model
   (--scaling-terms picks some).

Outputs: `OUT/results.json` (every figure, with the load at the time), `OUT/results.md` (the same
as tables: `bench_suite.py --markdown OUT/results.json` reprints them) and PNG plots in OUT.
"""
import argparse
import copy
import importlib.util
import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "mitsuba"))
sys.path.insert(0, HERE)
import common  # noqa: E402
from bench_mitsuba import read_rgb, var_mean  # noqa: E402

SUITE = os.path.join(common.REPO, "data", "scenes", "bench")
MITSUBA_SAMPLERS = ("independent", "stratified", "multijitter", "ldsampler")


def ensure_mitsuba_env():
    """Run with Mitsuba importable and DRJIT_LIBLLVM_PATH set. Otherwise
    validation/mitsuba/install.sh installs libllvm19 when it is missing and, if this interpreter
    has no Mitsuba, the venv (VENV, default .venv-mitsuba), under whose python the script then
    re-executes itself."""
    have = importlib.util.find_spec("mitsuba") is not None
    if have and os.environ.get("DRJIT_LIBLLVM_PATH"):
        return
    env = dict(os.environ, VENV=sys.prefix) if have else os.environ
    out = subprocess.run([os.path.join(HERE, "..", "mitsuba", "install.sh"), "--bench"], check=True,
                         capture_output=True, text=True, env=env).stdout
    found = dict(line.split("=", 1) for line in out.splitlines() if "=" in line)
    os.environ.setdefault("DRJIT_LIBLLVM_PATH", found["DRJIT_LIBLLVM_PATH"])
    if not have:
        python = os.path.join(found["VENV"], "bin", "python")
        os.execv(python, [python, os.path.abspath(__file__)] + sys.argv[1:])


def load():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def cpu_children():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def camsim(args, check=True, timeout=None, binary=None):
    """Run camsim (or `binary`); returns (CompletedProcess, wall s, CPU s)."""
    t0, c0 = time.perf_counter(), cpu_children()
    res = subprocess.run([binary or common.camsim_binary()] + args, capture_output=True, text=True,
                         timeout=timeout)
    wall, cpu = time.perf_counter() - t0, cpu_children() - c0
    if check and res.returncode != 0:
        raise RuntimeError(f"camsim {' '.join(args)}: {res.stderr.strip()}")
    return res, wall, cpu


def camsim_render(scene, spp, threads, sampler, out, seed=1):
    """Render; returns dict with render_s (camsim's own timer), wall_s and cpu_s of the process."""
    res, wall, cpu = camsim(["render", scene, "--out", out, "--spp", str(spp), "--threads", str(threads),
                             "--sampler", sampler, "--seed", str(seed), "--quiet", "--stats"])
    render_s = float(res.stdout.split(" in ")[1].split(" s")[0])
    return {"render_s": render_s, "wall_s": wall, "cpu_s": cpu, "load": load()}


def camsim_bench(scene, spp, threads, sampler, repeat=3, seed=1):
    """`camsim bench --json`: the sample loop timed alone (median of `repeat`), each fixed cost apart."""
    res, _, _ = camsim(["bench", scene, "--spp", str(spp), "--threads", str(threads), "--sampler", sampler,
                        "--seed", str(seed), "--repeat", str(repeat), "--json"])
    return json.loads(res.stdout)


def mitsuba_render(mod, spp, sampler="independent", seed=1):
    import mitsuba as mi
    import numpy as np
    d = common.set_spp_seed(mod.scene_dict(), spp, seed)
    d["sensor"]["sampler"]["type"] = sampler
    scene = mi.load_dict(d)
    t0, c0 = time.perf_counter(), time.process_time()
    img = mi.render(scene, spp=spp, seed=seed)
    arr = np.array(img, dtype=np.float64)  # forces evaluation on llvm
    return {"wall_s": time.perf_counter() - t0, "cpu_s": time.process_time() - c0, "load": load()}, arr[..., :3]


MITSUBA_PROCESS = """
import importlib.util, sys
import drjit as dr
import mitsuba as mi
module, spp, threads, out = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
mi.set_variant("llvm_ad_rgb")
dr.set_thread_count(threads)
spec = importlib.util.spec_from_file_location("scene", module)
mod = importlib.util.module_from_spec(spec)
spec.loader.exec_module(mod)
d = mod.scene_dict()
d["sensor"]["sampler"].update({"type": "independent", "sample_count": spp, "seed": 1})
mi.Bitmap(mi.render(mi.load_dict(d), spp=spp, seed=1)).write(out)
"""


def mitsuba_process(scene, args, tmp):
    """Mitsuba's whole process, as `camsim render`'s is timed: a fresh python from exec to exit
    (import, scene load, `mi.render`, the EXR write), kernels from DrJit's disk cache (the
    in-process runs before warmed it); median of 3 by wall time."""
    module = os.path.join(tmp, "mitsuba_scene.py")
    subprocess.run([common.camsim_binary(), "export", "mitsuba", scene, "--format", "dict", "--out", module],
                   check=True, capture_output=True)
    runs = []
    for _ in range(3):
        t0, c0 = time.perf_counter(), cpu_children()
        subprocess.run([sys.executable, "-c", MITSUBA_PROCESS, module, str(args.spp), str(args.threads),
                        os.path.join(tmp, "mitsuba.exr")], check=True, capture_output=True)
        runs.append({"wall_s": time.perf_counter() - t0, "cpu_s": cpu_children() - c0, "load": load()})
    os.unlink(module)
    mid = sorted(runs, key=lambda x: x["wall_s"])[1]
    return {**mid, "runs": runs}


def cycles_throughput(scene, args):
    """Blender Cycles CPU at --spp through bench_cycles.py in the bpy venv (--cycles-python), for
    rows Mitsuba cannot express; None when camsim's Cycles exporter refuses the scene."""
    res = subprocess.run([args.cycles_python, os.path.join(HERE, "bench_cycles.py"), scene, "--spp",
                          str(args.spp), "--threads", str(args.threads), "--throughput-json"],
                         capture_output=True, text=True)
    if res.returncode != 0:
        print(f"  Cycles: not run ({(res.stderr.strip().splitlines() or ['failed'])[-1]})")
        return None
    return json.loads(res.stdout.strip().splitlines()[-1])


def median(xs):
    xs = sorted(xs)
    n = len(xs)
    return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])


def fit_time_to(target, points):
    """Time at which the log-log least-squares line through the last three (time, rmse) points
    reaches `target`, and its slope."""
    pts = points[-3:]
    xs = [math.log(t) for t, _ in pts]
    ys = [math.log(e) for _, e in pts]
    n = len(xs)
    mx, my = sum(xs) / n, sum(ys) / n
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    a = my - b * mx
    return math.exp((math.log(target) - a) / b), b


def fit_power(xs, ys):
    """y = a·x^b by log-log least squares: (a, b)."""
    lx = [math.log(x) for x in xs]
    ly = [math.log(y) for y in ys]
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    b = sum((x - mx) * (y - my) for x, y in zip(lx, ly)) / sum((x - mx) ** 2 for x in lx)
    return math.exp(my - b * mx), b


def fit_affine(xs, ys):
    """y = a + b·x by least squares: (a, b)."""
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    return my - b * mx, b


def mitsuba_module(scene):
    """The exported Mitsuba dict module, or the exporter's refusal as a string."""
    try:
        return common.export_dict_module(scene), None
    except subprocess.CalledProcessError:
        with tempfile.TemporaryDirectory(prefix="camsim_refusal") as folder:
            res = subprocess.run([common.camsim_binary(), "export", "mitsuba", scene, "--format", "dict",
                                  "--out", os.path.join(folder, "scene.py")], capture_output=True, text=True)
        return None, (res.stderr.strip().splitlines() or ["refused"])[-1]


def scene_size(path):
    with open(path) as f:
        w, h = json.load(f)["camera"]["resolution_px"]
    return w, h


def throughput(scene, args, tmp, mod, agree=False):
    """Samples/s of camsim (render-only: the sample loop of `camsim bench`, median of 3; and the
    whole `camsim render` process) and of Mitsuba (`mi.render` and the read-back, median of 3),
    each wall and CPU-based (samples / CPU s x threads)."""
    w, h = scene_size(scene)
    samples = w * h * args.spp
    out = {k: os.path.join(tmp, f"t_{k}.exr") for k in ("independent", "sobol")}
    camsim_render(scene, max(1, args.spp // 16), args.threads, "independent", out["independent"])  # warm-up (page cache)
    rows = {}
    for sampler in ("independent", "sobol"):
        b = camsim_bench(scene, args.spp, args.threads, sampler)
        r = camsim_render(scene, args.spp, args.threads, sampler, out[sampler])
        m = b["median"]
        r.update({
            "samples_per_s": b["samples_per_s"],
            "samples_per_cpu_s_x_threads": b["samples_per_cpu_s_x_threads"],
            "process_samples_per_s": samples / r["wall_s"],
            "process_samples_per_cpu_s_x_threads": samples / r["cpu_s"] * args.threads,
            "lanes": b["lanes"], "bench_load": b["load"],
            # Fixed costs, wall s: what the whole-process figure adds to the sample loop.
            "fixed_s": {"parse": b["parse_s"], "setup": m["setup_wall_s"], "aux_rays": m["aux_wall_s"],
                        "exr": b["exr_write_s"], "png": b["png_write_s"], "sidecar": b["sidecar_write_s"]},
            "sample_loop_s": m["samples_wall_s"], "sample_loop_cpu_s": m["samples_cpu_s"],
        })
        f = r["fixed_s"]
        # The three files as `camsim render` writes them (the two images encoded at once), when
        # this camsim's bench times that; else one after another.
        writes = b.get("outputs_write_s")
        if writes is not None:
            f["outputs"] = writes
        else:
            writes = f["exr"] + f["png"] + f["sidecar"]
        # Exec, dynamic loading, thread start-up and exit: the process's wall time outside every phase.
        f["start_up_and_rest"] = r["wall_s"] - r["render_s"] - f["parse"] - writes
        rows[f"camsim {sampler}"] = r
    if mod is None and args.cycles_python:
        cy = cycles_throughput(scene, args)
        if cy is not None:
            rows["cycles cpu"] = cy
    if mod is not None:
        mitsuba_render(mod, max(1, args.spp // 16))  # warm-up: compiles and caches the kernels
        timed = [mitsuba_render(mod, args.spp) for _ in range(3)]
        runs = [t[0] for t in timed]
        r = {"wall_s": median([x["wall_s"] for x in runs]), "cpu_s": median([x["cpu_s"] for x in runs]),
             "load": runs[-1]["load"], "runs": runs}
        r["samples_per_s"] = samples / r["wall_s"]
        r["samples_per_cpu_s_x_threads"] = samples / r["cpu_s"] * args.threads
        rows["mitsuba llvm_ad_rgb independent"] = r
        w = mitsuba_process(scene, args, tmp)
        w["samples_per_s"] = samples / w["wall_s"]
        w["samples_per_cpu_s_x_threads"] = samples / w["cpu_s"] * args.threads
        rows["mitsuba llvm_ad_rgb whole process"] = w
        if agree:  # a lit scene: no oracle, so check the two images against each other
            rows["agreement"] = agreement(out["independent"], timed[-1][1],
                                          mitsuba_render(mod, args.spp, seed=2)[1])
    return rows


def agreement(camsim_exr, mitsuba_img, mitsuba_img2):
    """Do camsim (its independent-sampler render, whose R.var is the mean's variance; Sobol's would
    overstate it) and Mitsuba draw the same image? Per-channel means, and the MSE between them
    over the MSE their noise explains (camsim's mean variance channel plus Mitsuba's, from two
    seeds): about 1 when they agree."""
    import numpy as np
    c = read_rgb(camsim_exr)
    var_c = float(var_mean(camsim_exr))
    var_m = float(((mitsuba_img - mitsuba_img2) ** 2).mean()) / 2
    mse = float(((c - mitsuba_img) ** 2).mean())
    return {"camsim_mean_rgb": [float(x) for x in c.mean(axis=(0, 1))],
            "mitsuba_mean_rgb": [float(x) for x in np.asarray(mitsuba_img).mean(axis=(0, 1))],
            "mse": mse, "noise_mse": var_c + var_m, "mse_over_noise": mse / (var_c + var_m)}


def time_to_error(scene, args, tmp, mod, ref):
    def rmse(img):
        return math.sqrt(float(((img - ref) ** 2).mean()))

    out = os.path.join(tmp, "e.exr")
    curves = {}
    for sampler in ("sobol", "independent"):
        pts = []
        for spp in args.ladder:
            r = camsim_render(scene, spp, args.threads, sampler, out, seed=2)
            e = rmse(read_rgb(out))
            # Honesty of the variance channel: its mean over the image against the true MSE of
            # the pixel means (1 = honest; the i.i.d. formula over-states a QMC error).
            pts.append({"spp": spp, "time_s": r["render_s"], "rmse": e, "load": r["load"],
                        "variance_channel_over_mse": float(var_mean(out)) / e ** 2})
        curves[f"camsim {sampler}"] = pts
    if mod is not None:
        for sampler in MITSUBA_SAMPLERS:
            pts = []
            for spp in args.ladder:
                mitsuba_render(mod, spp, sampler)  # warm-up for this spp
                r, img = mitsuba_render(mod, spp, sampler, seed=2)
                pts.append({"spp": spp, "time_s": r["wall_s"], "rmse": rmse(img), "load": r["load"]})
            curves[f"mitsuba llvm {sampler}"] = pts
    target = curves["camsim sobol"][-1]["rmse"]
    fits = {}
    for k, pts in curves.items():
        t, slope = fit_time_to(target, [(p["time_s"], p["rmse"]) for p in pts])
        fits[k] = {"time_to_target_s": t, "slope": slope}
    result = {"target_rmse": target, "curves": curves, "fits": fits}
    mitsuba_keys = [k for k in curves if k.startswith("mitsuba")]
    if mitsuba_keys:
        best = min(mitsuba_keys, key=lambda k: fits[k]["time_to_target_s"])
        result["best_mitsuba"] = best
        result["ratio"] = fits[best]["time_to_target_s"] / fits["camsim sobol"]["time_to_target_s"]
    return result


def print_scene(name, res, args):
    print(f"\n== {name} ({res['width']}x{res['height']}, {args.spp} spp, {args.threads} threads) "
          f"load {load()}")
    if res.get("mitsuba_refused"):
        print(f"  Mitsuba: not expressible ({res['mitsuba_refused']})")
    for k, r in res["throughput"].items():
        if k == "agreement":
            print(f"  camsim vs Mitsuba image: mean RGB {r['camsim_mean_rgb']} vs {r['mitsuba_mean_rgb']}; "
                  f"MSE between them / MSE of their noise = {r['mse_over_noise']:.3f} (1 = the same image)")
            continue
        extra = (f"; whole process {r['process_samples_per_s'] / 1e6:7.2f} M/s wall, "
                 f"{r['process_samples_per_cpu_s_x_threads'] / 1e6:7.2f} M/s CPU-based"
                 if "process_samples_per_s" in r else "")
        what = ("render-only" if k.startswith("camsim") else "bpy.ops.render.render" if k.startswith("cycles")
                else "exec to exit" if k.endswith("whole process") else "mi.render")
        print(f"  {k:34s} {what} {r['samples_per_s'] / 1e6:8.2f} M samples/s wall; "
              f"{r['samples_per_cpu_s_x_threads'] / 1e6:8.2f} M/s CPU-based{extra} [load {r['load']}]")
        if "fixed_s" in r:
            print("    fixed costs, wall s: " + ", ".join(f"{n} {v:.4f}" for n, v in r["fixed_s"].items())
                  + f"; sample loop {r['sample_loop_s']:.4f} ({r['lanes']} lanes)")
    m = res["throughput"].get("mitsuba llvm_ad_rgb independent")
    if m:
        for k in ("camsim independent", "camsim sobol"):
            c = res["throughput"][k]
            print(f"  ratio {k} / mitsuba llvm_ad_rgb: render-only {c['samples_per_s'] / m['samples_per_s']:.2f} wall, "
                  f"{c['samples_per_cpu_s_x_threads'] / m['samples_per_cpu_s_x_threads']:.2f} CPU-based; "
                  f"whole process {c['process_samples_per_s'] / m['samples_per_s']:.2f} wall, "
                  f"{c['process_samples_per_cpu_s_x_threads'] / m['samples_per_cpu_s_x_threads']:.2f} CPU-based "
                  "(target >= 2)")
            mw = res["throughput"].get("mitsuba llvm_ad_rgb whole process")
            if mw:
                print(f"  ratio {k} / mitsuba llvm_ad_rgb, both whole process (exec to exit): "
                      f"{c['process_samples_per_s'] / mw['samples_per_s']:.2f} wall, "
                      f"{c['process_samples_per_cpu_s_x_threads'] / mw['samples_per_cpu_s_x_threads']:.2f} CPU-based")
    cy = res["throughput"].get("cycles cpu")
    if cy:
        c = res["throughput"]["camsim independent"]
        print(f"  ratio camsim independent / cycles cpu (bpy.ops.render.render, sync + BVH + EXR write included): "
              f"render-only {c['samples_per_s'] / cy['samples_per_s']:.2f} wall, "
              f"{c['samples_per_cpu_s_x_threads'] / cy['samples_per_cpu_s_x_threads']:.2f} CPU-based; "
              f"whole process {c['process_samples_per_s'] / cy['samples_per_s']:.2f} wall, "
              f"{c['process_samples_per_cpu_s_x_threads'] / cy['samples_per_cpu_s_x_threads']:.2f} CPU-based")
    if res.get("oracle_refused"):
        print(f"  no time-to-error row: {res['oracle_refused']}")
    if "oracle_s" in res:
        print(f"  oracle: {res['oracle_s']:.2f} s wall, {res['oracle_cpu_s']:.2f} CPU s")
    tte = res.get("time_to_error")
    if tte:
        print(f"  time to RMSE {tte['target_rmse']:.5f} (camsim Sobol at {args.ladder[-1]} spp) vs the exact oracle:")
        for k, pts in tte["curves"].items():
            f = tte["fits"][k]
            print(f"    {k:26s} " + "  ".join(f"{p['spp']}:{p['time_s']:.3f}s:{p['rmse']:.5f}" for p in pts)
                  + f"  -> {f['time_to_target_s']:.3f} s (slope {f['slope']:.2f})")
        for k in ("camsim sobol", "camsim independent"):
            print(f"    {k}: mean variance channel / true MSE = "
                  + "  ".join(f"{p['spp']}:{p['variance_channel_over_mse']:.2f}" for p in tte["curves"][k]))
        if "ratio" in tte:
            print(f"  ratio time-to-error {tte['best_mitsuba']} / camsim sobol = {tte['ratio']:.2f} (target >= 4)")


def with_camera(scene_path, tmp, name, **camera):
    with open(scene_path) as f:
        s = json.load(f)
    s["camera"].update(camera)
    path = os.path.join(tmp, name + ".json")
    with open(path, "w") as f:
        json.dump(s, f)
    return path


def cpu_affine(rows, label):
    """The process CPU s against `label`, affine (robust on a shared machine, unlike render_s)."""
    a, b = fit_affine([r[label] for r in rows], [r["cpu_s"] for r in rows])
    return f"cpu_s = {a:.4f} + {b:.3g} x {label}"


def scale_resolution(args, tmp):
    layers = os.path.join(SUITE, "layers.json")
    rows = []
    for side in (64, 128, 256, 512):
        p = with_camera(layers, tmp, f"res{side}", resolution_px=[side, side * 3 // 4])
        r = camsim_render(p, 64, args.threads, "sobol", os.path.join(tmp, "s.exr"))
        rows.append({"pixels": side * (side * 3 // 4), **r})
    a, b = fit_affine([r["pixels"] for r in rows], [r["render_s"] for r in rows])
    return {"spp": 64, "rows": rows, "model": f"render_s = {a:.4f} + {b * 1e6:.4f} us x pixels",
            "cpu_model": cpu_affine(rows, "pixels")}


def scale_spp(args, tmp):
    rows = []
    for spp in (16, 64, 256, 1024):
        r = camsim_render(os.path.join(SUITE, "layers.json"), spp, args.threads, "sobol", os.path.join(tmp, "s.exr"))
        rows.append({"spp": spp, **r})
    a, b = fit_affine([r["spp"] for r in rows], [r["render_s"] for r in rows])
    return {"rows": rows, "model": f"render_s = {a:.4f} + {b * 1e3:.4f} ms x spp", "cpu_model": cpu_affine(rows, "spp")}


def scale_threads(args, tmp):
    rows = []
    for threads in (1, 2):
        r = camsim_render(os.path.join(SUITE, "layers.json"), 256, threads, "sobol", os.path.join(tmp, "s.exr"))
        rows.append({"threads": threads, **r})
    return {"spp": 256, "rows": rows, "speed_up": rows[0]["render_s"] / rows[1]["render_s"]}


def scale_objects(args, tmp):
    with open(os.path.join(SUITE, "many_spheres.json")) as f:
        many = json.load(f)
    rows = []
    for n in (10, 40, 160, 640, 1280):
        s = copy.deepcopy(many)
        s["objects"] = s["objects"][:n]
        p = os.path.join(tmp, f"many{n}.json")
        with open(p, "w") as f:
            json.dump(s, f)
        r = camsim_render(p, 16, args.threads, "independent", os.path.join(tmp, "s.exr"))
        rows.append({"objects": n, **r})
    a, b = fit_affine([math.log2(r["objects"]) for r in rows], [r["render_s"] for r in rows])
    return {"spp": 16, "rows": rows, "model": f"render_s = {a:.4f} + {b:.4f} x log2(objects)"}


def lit_variant(tmp, name, lights):
    """lambert_spheres with `lights` instead of its own, at 256x256."""
    with open(os.path.join(SUITE, "lambert_spheres.json")) as f:
        s = json.load(f)
    s["lights"] = lights
    p = os.path.join(tmp, name + ".json")
    with open(p, "w") as f:
        json.dump(s, f)
    return p


def on_circle(k, n, y):
    """Point k of n on a circle of radius 2 m about (0, y, 3) (the lit scene's middle)."""
    return [round(2 * math.cos(2 * math.pi * k / n), 6), y, round(3 + 2 * math.sin(2 * math.pi * k / n), 6)]


LIGHT_KINDS = {
    # n point lights on a circle above the scene (the bench scene's intensity / n each).
    "point": lambda k, n: {"type": "point", "intensity": [6.0 / n] * 3, "position_m": on_circle(k, n, 2.0)},
    # n 0.4 m x 0.4 m rectangle lights facing down on the same circle.
    "rectangle": lambda k, n: {"type": "rectangle", "center_m": on_circle(k, n, 1.5), "u_m": [0.4, 0, 0],
                               "v_m": [0, 0, 0.4], "radiance": [4.0 / n] * 3},
}


# src/render/primitives.rs BVH_MIN_PRIMS: from this many bounded primitives (objects, then
# rectangle lights as emitters) rays go through the tree (lit scenes left the packet path there
# before branch speed6).
BVH_MIN_PRIMS = 12


def scale_lights(args, tmp):
    """The sample loop's CPU per camera sample (`camsim bench`: set-up, aux rays and writes apart)
    against the number of lights, per light kind, at 256x256 and 32 spp (2.1 M samples). The
    model is fitted on the rows that stay on the lit packets (fewer than BVH_MIN_PRIMS primitives);
    the others are reported as their ratio to the model."""
    res = {"spp": 32, "pixels": 256 * 256}
    with open(os.path.join(SUITE, "lambert_spheres.json")) as f:
        objects = len(json.load(f)["objects"])
    for kind, light in LIGHT_KINDS.items():
        rows = []
        for n in (1, 2, 4, 8, 16):
            p = lit_variant(tmp, f"lights_{kind}{n}", [light(k, n) for k in range(n)])
            b = camsim_bench(p, 32, args.threads, "sobol")
            m = b["median"]
            samples = 256 * 256 * 32
            prims = objects + (n if kind == "rectangle" else 0)
            rows.append({"lights": n, "primitives": prims, "tree": prims >= BVH_MIN_PRIMS,
                         "sample_loop_s": m["samples_wall_s"], "sample_loop_cpu_s": m["samples_cpu_s"],
                         "cpu_ns_per_sample": m["samples_cpu_s"] / samples * 1e9, "load": b["load"]})
        flat = [r for r in rows if not r["tree"]]
        a, b = fit_affine([r["lights"] for r in flat], [r["cpu_ns_per_sample"] for r in flat])
        for r in rows:
            r["over_model"] = r["cpu_ns_per_sample"] / (a + b * r["lights"])
        res[kind] = {"rows": rows, "model": f"cpu_ns_per_sample = {a:.2f} + {b:.2f} x lights"
                     + (f" (fitted below {BVH_MIN_PRIMS} primitives)" if len(flat) < len(rows) else "")}
    return res


def scale_lit_objects(args, tmp):
    """The sample loop's CPU per camera sample of a lit scene against its object count:
    lambert_spheres (4 objects, a point and a rectangle light) with n more small albedo spheres
    on the floor behind the others, at 256x256 and 32 spp (Sobol). From BVH_MIN_PRIMS bounded
    primitives (the rectangle light among them) the scene has a tree."""
    with open(os.path.join(SUITE, "lambert_spheres.json")) as f:
        base = json.load(f)
    rows = []
    for n in (0, 4, 8, 16, 32):
        s = json.loads(json.dumps(base))
        s["objects"] += [{"type": "sphere", "radius_m": 0.08, "albedo": [0.6, 0.6, 0.3],
                          "center_m": [round(-1.5 + 3.0 * (k % 8) / 7, 6), -0.32, round(4.6 + 0.4 * (k // 8), 6)]}
                         for k in range(n)]
        p = os.path.join(tmp, f"lit_objects{n}.json")
        with open(p, "w") as f:
            json.dump(s, f)
        m = camsim_bench(p, 32, args.threads, "sobol")
        prims = len(s["objects"]) + sum(1 for l in s["lights"] if l["type"] == "rectangle")
        rows.append({"objects": len(s["objects"]), "primitives": prims, "tree": prims >= BVH_MIN_PRIMS,
                     "sample_loop_cpu_s": m["median"]["samples_cpu_s"],
                     "cpu_ns_per_sample": m["median"]["samples_cpu_s"] / (256 * 256 * 32) * 1e9, "load": m["load"]})
    return {"spp": 32, "pixels": 256 * 256, "rows": rows}


def strips_scene(tmp, n):
    """n vertical strips across the view at 0.5–0.5 + n/100 m (each its own grey level, so n + 1
    outcomes with the background; each 5 % wider than its share and 1 cm behind its left neighbour,
    since coplanar layers may not overlap), defocused by a lens focused at 3 m (CoC ≈ 7.5 px):
    each pixel sees several strips."""
    half_w = 0.5 * 18.0 / 50.0  # half the view's width at 0.5 m (36 mm sensor, 50 mm lens)
    width = 2 * half_w / n
    objects = [{"type": "rectangle", "center_m": [round(-half_w + (k + 0.5) * width, 9), 0.0, round(0.5 + 0.01 * k, 9)],
                "u_m": [round(1.05 * width, 9), 0, 0], "v_m": [0, -0.2, 0],
                "emission": [round(0.1 + 0.8 * k / max(n - 1, 1), 6)] * 3} for k in range(n)]
    s = {"version": 2,
         "camera": {"resolution_px": [128, 96], "sensor_width_mm": 36.0, "focal_length_mm": 50.0, "f_number": 2.0,
                    "focus_distance_m": 3.0, "framing": "physical", "focus_surface": "plane",
                    "aperture": {"shape": "circle"}, "position_m": [0, 0, 0], "look_at_m": [0, 0, 1], "up": [0, 1, 0]},
         "background": [0.05, 0.05, 0.08], "objects": objects, "render": {"spp": 64, "seed": 0, "sampler": "independent"}}
    p = os.path.join(tmp, f"strips{n}.json")
    with open(p, "w") as f:
        json.dump(s, f)
    return p


def reachable_per_pixel(oracle_exr):
    """Mean and largest number of outcomes reachable from a pixel (the popcount of the oracle
    file's reach words)."""
    import mitsuba as mi
    import numpy as np
    bmp = mi.Bitmap(oracle_exr)
    names = [f.name for f in bmp.struct_()]
    arr = np.array(bmp, dtype=np.float64).reshape(bmp.height(), bmp.width(), len(names))
    words = [arr[..., i].astype(np.uint32) for i, n in enumerate(names) if n.startswith("reach")]
    count = sum(np.unpackbits(w.view(np.uint8)).reshape(w.shape + (32,)).sum(-1) for w in words)
    return float(count.mean()), int(count.max())


def scale_outcomes(args, tmp):
    """The oracle's and the judge's CPU against the number of outcomes (distinct radiances), at 128x96:
    `camsim oracle`, then `check-image --no-fit` of a 64-spp render against that oracle file (the
    per-entry laws alone) and `check-image` with the CoC fit (its repeated oracle evaluations)."""
    rows = []
    for n in (1, 2, 4, 8, 16, 32):
        scene = strips_scene(tmp, n)
        oracle, img = os.path.join(tmp, f"strips{n}_oracle.exr"), os.path.join(tmp, f"strips{n}.exr")
        _, o_wall, o_cpu = camsim(["oracle", scene, "--out", oracle])
        camsim_render(scene, 64, args.threads, "independent", img)
        _, j_wall, j_cpu = camsim(["check-image", scene, img, "--spp", "64", "--expected", oracle, "--no-fit",
                                   "--json"], check=False)
        _, f_wall, f_cpu = camsim(["check-image", scene, img, "--spp", "64", "--json"], check=False)
        mean, most = reachable_per_pixel(oracle)
        rows.append({"outcomes": n + 1, "reachable_per_pixel": mean, "most_reachable": most,
                     "oracle_wall_s": o_wall, "oracle_cpu_s": o_cpu, "judge_wall_s": j_wall, "judge_cpu_s": j_cpu,
                     "fit_wall_s": f_wall, "fit_cpu_s": f_cpu, "load": load()})
    res = {"pixels": 128 * 96, "rows": rows}
    for what in ("oracle", "judge", "fit"):
        # Exponential in the mean reachable outcomes: the law of a pixel's mean over K outcomes grows
        # with K (an affine fit left residuals of 100 %).
        a, b = fit_affine([r["reachable_per_pixel"] for r in rows], [math.log(r[f"{what}_cpu_s"]) for r in rows])
        res[f"{what}_model"] = (f"{what}_cpu_s = {math.exp(a):.4f} x {math.exp(b):.2f}^(reachable outcomes per pixel)")
    return res


def scale_oracle_pixels(args, tmp):
    rows = []
    for side in (32, 64, 128, 256):
        p = with_camera(os.path.join(SUITE, "layers.json"), tmp, f"ores{side}", resolution_px=[side, side * 3 // 4])
        _, wall, cpu = camsim(["oracle", p, "--out", os.path.join(tmp, "o.exr")])
        rows.append({"pixels": side * (side * 3 // 4), "wall_s": wall, "cpu_s": cpu, "load": load()})
    a, b = fit_power([r["pixels"] for r in rows], [r["cpu_s"] for r in rows])
    return {"layers": 5, "rows": rows, "model": f"cpu_s = {a:.3g} x pixels^{b:.2f}"}


def scale_oracle_layers(args, tmp):
    with open(os.path.join(SUITE, "layers.json")) as f:
        base = json.load(f)
    rows = []
    for n in (1, 2, 3, 4, 5):
        s = copy.deepcopy(base)
        s["objects"] = s["objects"][:n]
        s["camera"]["resolution_px"] = [64, 48]
        p = os.path.join(tmp, f"olayers{n}.json")
        with open(p, "w") as f:
            json.dump(s, f)
        _, wall, cpu = camsim(["oracle", p, "--out", os.path.join(tmp, "o.exr")])
        rows.append({"layers": n, "wall_s": wall, "cpu_s": cpu, "load": load()})
    a, b = fit_affine([r["layers"] for r in rows], [r["cpu_s"] for r in rows])
    return {"pixels": 64 * 48, "rows": rows, "model": f"cpu_s = {a:.3f} + {b:.3f} x layers"}


SCALING_TERMS = {"resolution": scale_resolution, "spp": scale_spp, "threads": scale_threads,
                 "objects": scale_objects, "lights": scale_lights, "lit_objects": scale_lit_objects,
                 "oracle_outcomes": scale_outcomes,
                 "oracle_pixels": scale_oracle_pixels, "oracle_layers": scale_oracle_layers}


def scaling(args, tmp):
    """Cost growth, one term at a time (--scaling-terms; default every one): render time against
    resolution, spp, threads, object count and lights; the oracle's and the judge's against image
    size, layers and outcomes."""
    return {term: SCALING_TERMS[term](args, tmp) for term in args.scaling_terms}


RENDER_TERMS = (("resolution", "pixels"), ("spp", "spp"), ("objects", "objects"), ("threads", "threads"))
ORACLE_TERMS = (("oracle_pixels", "pixels"), ("oracle_layers", "layers"))


def scaling_lines(s):
    """One line per measured term: its points and fitted model."""
    out = []
    for key, label in RENDER_TERMS:
        if key in s:
            d = s[key]
            out.append(f"{key}: " + ", ".join(f"{r[label]}: {r['render_s']:.3f} s (CPU {r['cpu_s']:.2f} s, load {r['load']})"
                                              for r in d["rows"])
                       + (f"; model `{d['model']}`" if "model" in d else f"; speed-up 1→2 threads {d['speed_up']:.2f}")
                       + (f", `{d['cpu_model']}`" if "cpu_model" in d else ""))
    for kind, d in s.get("lights", {}).items():
        if isinstance(d, dict) and "rows" in d:
            out.append(f"lights ({kind}, sample loop CPU ns per camera sample): "
                       + ", ".join(f"{r['lights']}: {r['cpu_ns_per_sample']:.1f}"
                                   + (f" ({r['over_model']:.1f}x the model: BVH)" if r.get("tree") else "")
                                   + f" (load {r['load']})" for r in d["rows"])
                       + f"; model `{d['model']}`")
    d = s.get("lit_objects")
    if d:
        out.append("lit_objects (sample loop CPU ns per camera sample): "
                   + ", ".join(f"{r['objects']}{' (BVH)' if r['tree'] else ''}: {r['cpu_ns_per_sample']:.1f}"
                               f" (load {r['load']})" for r in d["rows"]))
    d = s.get("oracle_outcomes")
    if d:
        out.append("oracle_outcomes (outcomes, reachable per pixel: oracle / judge --no-fit / check-image with fit, CPU s): "
                   + ", ".join(f"{r['outcomes']}, {r['reachable_per_pixel']:.2f} (at most {r.get('most_reachable', '?')}): "
                               f"{r['oracle_cpu_s']:.2f} / "
                               f"{r['judge_cpu_s']:.2f} / {r['fit_cpu_s']:.2f} (load {r['load']})" for r in d["rows"])
                   + "; models " + ", ".join(f"`{d[k]}`" for k in ("oracle_model", "judge_model", "fit_model")))
    for key, label in ORACLE_TERMS:
        if key in s:
            d = s[key]
            out.append(f"{key}: " + ", ".join(f"{r[label]}: {r['wall_s']:.2f} s wall (CPU {r['cpu_s']:.2f} s, load {r['load']})"
                                              for r in d["rows"]) + f"; model `{d['model']}`")
    return out


def print_scaling(s):
    print(f"\n== cost growth (load {load()})")
    for line in scaling_lines(s):
        print("  " + line)


def plots(results, outdir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    for name, res in results["scenes"].items():
        tte = res.get("time_to_error")
        if not tte:
            continue
        fig, ax = plt.subplots(figsize=(6, 4.5))
        for k, pts in tte["curves"].items():
            ax.loglog([p["time_s"] for p in pts], [p["rmse"] for p in pts], "o-", label=k)
        ax.axhline(tte["target_rmse"], color="grey", ls=":", label="target")
        ax.set_xlabel("render time, s (wall)")
        ax.set_ylabel("RMSE against the exact oracle (linear radiance)")
        ax.set_title(f"{name}: time to equal error")
        ax.legend(fontsize=7)
        fig.tight_layout()
        fig.savefig(os.path.join(outdir, f"tte_{name}.png"), dpi=110)
        plt.close(fig)
    s = results.get("scaling")
    if s:
        scaling_plot(s, os.path.join(outdir, "scaling.png"),
                     f"camsim cost growth ({results['threads']} threads, load {results['start_load']})")


# Each term's x axis with its unit.
AXIS_LABELS = {"pixels": "image size (pixels)", "spp": "samples per pixel (spp)",
               "objects": "objects in the scene (count)", "threads": "render threads (count)",
               "layers": "depth layers (count)"}


def scaling_plot(s, path, title):
    """One panel per measured term, units on every axis."""
    import matplotlib.pyplot as plt
    panels = []  # (title, x label, y label, [(label, xs, ys)], log-log)
    for key, x in RENDER_TERMS:
        if key in s:
            rows = s[key]["rows"]
            fit = s[key].get("model") or f"speed-up {s[key].get('speed_up', float('nan')):.2f}"
            panels.append((f"{key}: {fit}", AXIS_LABELS[x], "render time (s, wall)",
                           [("", [r[x] for r in rows], [r["render_s"] for r in rows])], key in ("resolution", "spp")))
    # Per light kind (records before the per-kind lights term have none).
    curves = [(k, [r["lights"] for r in d["rows"]], [r["cpu_ns_per_sample"] for r in d["rows"]])
              for k, d in s.get("lights", {}).items() if isinstance(d, dict) and "rows" in d]
    if curves:
        panels.append(("lights: sample loop", "lights in the scene (count)", "sample loop CPU (ns per camera sample)",
                       curves, False))
    if "oracle_outcomes" in s:
        rows = s["oracle_outcomes"]["rows"]
        curves = [(w, [r["reachable_per_pixel"] for r in rows], [r[f"{w}_cpu_s"] for r in rows])
                  for w in ("oracle", "judge", "fit")]
        panels.append(("oracle outcomes (128x96)", "outcomes reachable per pixel (mean count)", "process CPU (s)",
                       curves, False))
    for key, x in ORACLE_TERMS:
        if key in s:
            rows = s[key]["rows"]
            panels.append((f"{key}: {s[key]['model']}", AXIS_LABELS[x], "oracle time (s, process CPU)",
                           [("", [r[x] for r in rows], [r["cpu_s"] for r in rows])], key == "oracle_pixels"))
    cols = 3
    fig, axes = plt.subplots((len(panels) + cols - 1) // cols, cols, figsize=(13, 3.8 * ((len(panels) + cols - 1) // cols)),
                             squeeze=False)
    for ax, (name, xl, yl, curves, loglog) in zip(axes.flat, panels):
        for label, xs, ys in curves:
            ax.plot(xs, ys, "o-", label=label or None)
        if loglog:
            ax.set_xscale("log")
            ax.set_yscale("log")
        if any(label for label, _, _ in curves):
            ax.legend(fontsize=7)
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_title(name, fontsize=7)
    for ax in list(axes.flat)[len(panels):]:
        ax.axis("off")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def markdown(results):
    """The suite's results as Markdown: the per-scene table and every curve's points."""
    out = [f"Run: {results['threads']} threads, throughput at {results['spp']} spp, error ladder "
           f"{results['ladder']}; load at start {results['start_load']}, at end {results['end_load']}; "
           f"{results['total_s']:.0f} s in all."
           + (f" Exact oracle references computed by `{results['oracle_camsim']}`." if "oracle_camsim" in results
              else ""), "",
           "M/s = million camera samples per second, each as wall; CPU-based (samples / CPU s x threads). "
           "camsim render-only = the sample loop of `camsim bench` (median of 3), like Mitsuba's `mi.render` "
           "(median of 3); whole process = `camsim render` from exec to exit (start-up, scene set-up and BVH, "
           "aux rays, EXR/PNG/sidecar writes). Cycles CPU (rows Mitsuba cannot express, with --cycles-python) "
           "= `bpy.ops.render.render`, median of 3, which includes Blender's scene sync, BVH build and EXR write.", "",
           "| scene | camsim indep. render-only | camsim indep. whole process | camsim Sobol render-only "
           "| Mitsuba llvm_ad_rgb (else Cycles CPU) | ratio indep. / Mitsuba (else Cycles), render-only "
           "| ratio, whole process "
           "| time to equal error: best Mitsuba / camsim Sobol | load |",
           "|---|---|---|---|---|---|---|---|---|"]
    nan = float("nan")
    for name, res in results["scenes"].items():
        t = res["throughput"]
        ci, cs = t["camsim independent"], t["camsim sobol"]
        m = t.get("mitsuba llvm_ad_rgb independent")
        fmt = lambda r: f"{r['samples_per_s'] / 1e6:.2f}; {r['samples_per_cpu_s_x_threads'] / 1e6:.2f}"
        proc = lambda r: (f"{r['process_samples_per_s'] / 1e6:.2f}; "
                          f"{r.get('process_samples_per_cpu_s_x_threads', nan) / 1e6:.2f}")
        cy = t.get("cycles cpu")
        mit = fmt(m) if m else (f"not expressible; Cycles CPU {fmt(cy)}" if cy else "not expressible")
        other, tag = (m, "") if m else (cy, " vs Cycles") if cy else (None, "")
        ratio = (f"{ci['samples_per_s'] / other['samples_per_s']:.2f}; "
                 f"{ci['samples_per_cpu_s_x_threads'] / other['samples_per_cpu_s_x_threads']:.2f}{tag}"
                 ) if other else "—"
        pratio = (f"{ci['process_samples_per_s'] / other['samples_per_s']:.2f}; "
                  f"{ci.get('process_samples_per_cpu_s_x_threads', nan) / other['samples_per_cpu_s_x_threads']:.2f}"
                  f"{tag}") if other else "—"
        tte = res.get("time_to_error")
        if tte and "ratio" in tte:
            tt = f"{tte['ratio']:.2f} ({tte['best_mitsuba'].replace('mitsuba llvm ', '')})"
        elif tte:
            tt = "camsim only"
        else:
            tt = "no oracle"
        loads = sorted({r["load"] for k, r in t.items() if k != "agreement"})
        out.append(f"| {name} | {fmt(ci)} | {proc(ci)} | {fmt(cs)} | {mit} | {ratio} | {pratio} | {tt} "
                   f"| {loads[0]} … {loads[-1]} |")
    whole = [(n, r["throughput"]) for n, r in results["scenes"].items()
             if "mitsuba llvm_ad_rgb whole process" in r["throughput"]]
    if whole:
        out += ["", "Both whole process, exec to exit (Mitsuba: a fresh python importing mitsuba, loading the "
                "exported scene, `mi.render` with kernels from DrJit's disk cache and the EXR write; median of 3):", "",
                "| scene | camsim indep. whole process | Mitsuba llvm_ad_rgb whole process | ratio | load |",
                "|---|---|---|---|---|"]
        for n, t in whole:
            ci, mw = t["camsim independent"], t["mitsuba llvm_ad_rgb whole process"]
            out.append(f"| {n} | {ci['process_samples_per_s'] / 1e6:.2f}; "
                       f"{ci['process_samples_per_cpu_s_x_threads'] / 1e6:.2f} | {mw['samples_per_s'] / 1e6:.2f}; "
                       f"{mw['samples_per_cpu_s_x_threads'] / 1e6:.2f} | "
                       f"{ci['process_samples_per_s'] / mw['samples_per_s']:.2f}; "
                       f"{ci['process_samples_per_cpu_s_x_threads'] / mw['samples_per_cpu_s_x_threads']:.2f} "
                       f"| {mw['load']} |")
    fixed = [(n, r["throughput"]["camsim independent"]) for n, r in results["scenes"].items()]
    if fixed and all("fixed_s" in r for _, r in fixed):
        keys = list(fixed[0][1]["fixed_s"])
        out += ["", f"Fixed costs of camsim independent at {results['spp']} spp, wall s (`camsim bench`; "
                "start_up_and_rest = the `camsim render` process's wall time outside every timed phase):", "",
                "| scene | sample loop | lanes | " + " | ".join(keys) + " |",
                "|---|---|---|" + "---|" * len(keys)]
        for n, r in fixed:
            out.append(f"| {n} | {r['sample_loop_s']:.4f} | {r['lanes']} | "
                       + " | ".join(f"{r['fixed_s'][k]:.4f}" for k in keys) + " |")
    for name, res in results["scenes"].items():
        a = res["throughput"].get("agreement")
        if a:
            out += ["", f"{name}: camsim (independent) and Mitsuba draw the same image: mean RGB "
                    + ", ".join(f"{x:.4f}" for x in a["camsim_mean_rgb"]) + " against "
                    + ", ".join(f"{x:.4f}" for x in a["mitsuba_mean_rgb"])
                    + f"; the MSE between them is {a['mse_over_noise']:.3f}× what their noise explains."]
    for name, res in results["scenes"].items():
        tte = res.get("time_to_error")
        if not tte:
            continue
        out += ["", f"### {name}: error curves against the exact oracle (target RMSE {tte['target_rmse']:.5f})",
                "", "| curve | spp | render s | RMSE | load | variance channel / MSE |", "|---|---|---|---|---|---|"]
        for k, pts in tte["curves"].items():
            for p in pts:
                v = p.get("variance_channel_over_mse")
                out.append(f"| {k} | {p['spp']} | {p['time_s']:.3f} | {p['rmse']:.5f} | {p['load']} | "
                           + (f"{v:.2f}" if v is not None else "—") + " |")
        out += ["", "| curve | time to target RMSE, s | slope of the last three points |", "|---|---|---|"]
        for k, f in tte["fits"].items():
            out.append(f"| {k} | {f['time_to_target_s']:.3f} | {f['slope']:.2f} |")
    s = results.get("scaling")
    if s:
        out += ["", "### Cost growth", ""] + [f"- {line}" for line in scaling_lines(s)]
    return "\n".join(out) + "\n"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--suite", action="store_true", help="(accepted for bench_mitsuba.sh)")
    ap.add_argument("--spp", type=int, default=256, help="spp of the throughput runs")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--ladder", default="16,64,256,1024", help="spp ladder of the error curves (>= 4 levels)")
    ap.add_argument("--scenes", default="", help="comma-separated scene names (default: all)")
    ap.add_argument("--scaling", action="store_true", help="also measure cost growth")
    ap.add_argument("--scaling-terms", default=",".join(SCALING_TERMS),
                    help="comma-separated cost-growth terms of --scaling (default: all of them: "
                         + ", ".join(SCALING_TERMS) + ")")
    ap.add_argument("--oracle-timeout", type=float, default=600,
                    help="seconds the exact oracle may take per scene before its time-to-error row is skipped")
    ap.add_argument("--oracle-camsim", default=os.environ.get("CAMSIM_ORACLE") or None,
                    help="camsim binary that computes the exact oracle references (default: the one under "
                         "test; $CAMSIM_ORACLE): a faster oracle build gives the same reference images")
    ap.add_argument("--out", default=os.path.join(HERE, "suite"))
    ap.add_argument("--cycles-python", default=os.environ.get("CYCLES_PYTHON", ""),
                    help="python of a venv with bpy 5.0.1 (validation/cycles/env.sh): adds a Cycles CPU "
                         "column on rows Mitsuba cannot express (default $CYCLES_PYTHON; empty = none)")
    ap.add_argument("--plots-from", metavar="RESULTS_JSON",
                    help="measure nothing: redraw the PNG plots of a stored results.json into --out")
    ap.add_argument("--markdown", metavar="RESULTS_JSON",
                    help="print the Markdown tables of an earlier run's results.json and exit")
    args = ap.parse_args()
    if args.plots_from:
        os.makedirs(args.out, exist_ok=True)
        with open(args.plots_from) as f:
            plots(json.load(f), args.out)
        return
    if args.markdown:
        with open(args.markdown) as f:
            print(markdown(json.load(f)), end="")
        return
    args.ladder = [int(s) for s in args.ladder.split(",")]
    args.scaling_terms = [t for t in args.scaling_terms.split(",") if t]
    unknown = [t for t in args.scaling_terms if t not in SCALING_TERMS]
    if unknown:
        ap.error(f"--scaling-terms: unknown {', '.join(unknown)} (known: {', '.join(SCALING_TERMS)})")
    if len(args.ladder) < 4:
        ap.error("--ladder needs at least 4 spp levels")
    ensure_mitsuba_env()
    import drjit as dr
    import mitsuba as mi
    mi.set_variant("llvm_ad_rgb")
    dr.set_thread_count(args.threads)
    os.makedirs(args.out, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix="camsim_bench_suite") as tmp:
        run_suite(args, tmp)


def run_suite(args, tmp):
    """Every scene and the cost growth, with scratch files in `tmp`; writes OUT/results.*."""
    import mitsuba as mi
    names = sorted(f[:-5] for f in os.listdir(SUITE) if f.endswith(".json"))
    if args.scenes:
        names = [n for n in names if n in args.scenes.split(",")]
    print(f"camsim bench suite: {len(names)} scenes, {args.threads} threads, {os.cpu_count()} cores, "
          f"mitsuba {mi.__version__} llvm_ad_rgb; load {load()}")
    results = {"threads": args.threads, "spp": args.spp, "ladder": args.ladder, "start_load": load(),
               "oracle_camsim": args.oracle_camsim or common.camsim_binary(),
               "scenes": {}}
    t_start = time.perf_counter()
    for name in names:
        scene = os.path.join(SUITE, name + ".json")
        w, h = scene_size(scene)
        mod, refused = mitsuba_module(scene)
        res = {"width": w, "height": h, "mitsuba_refused": refused}
        lit = bool(json.load(open(scene)).get("lights"))
        res["throughput"] = throughput(scene, args, tmp, mod, agree=lit)
        ref_path = os.path.join(tmp, "oracle.exr")
        try:
            o, wall, cpu = camsim(["oracle", scene, "--out", ref_path], check=False, binary=args.oracle_camsim,
                                  timeout=args.oracle_timeout)
        except subprocess.TimeoutExpired:
            o, wall, cpu = None, args.oracle_timeout, float("nan")
        if o is None:
            res["oracle_refused"] = f"the oracle did not finish within {args.oracle_timeout} s"
        elif o.returncode == 0:
            res["oracle_s"], res["oracle_cpu_s"] = wall, cpu
            res["time_to_error"] = time_to_error(scene, args, tmp, mod, read_rgb(ref_path))
        else:
            res["oracle_refused"] = (o.stderr.strip().splitlines() or ["refused"])[-1]
        results["scenes"][name] = res
        print_scene(name, res, args)
    if args.scaling:
        results["scaling"] = scaling(args, tmp)
        print_scaling(results["scaling"])
    results["total_s"] = time.perf_counter() - t_start
    results["end_load"] = load()
    with open(os.path.join(args.out, "results.json"), "w") as f:
        json.dump(results, f, indent=1)
    plots(results, args.out)
    with open(os.path.join(args.out, "results.md"), "w") as f:
        f.write(markdown(results))
    print(f"\nwrote {args.out}/results.json and plots; {results['total_s']:.0f} s; load {load()}")


if __name__ == "__main__":
    main()
