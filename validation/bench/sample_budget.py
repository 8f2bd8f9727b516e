#!/usr/bin/env python3
"""The per-sample budget of a flat scene (issue 24 C): instructions per camera sample split into
phases, for the renderer and for the minimal hand-written kernel, counted the same way.

    validation/bench/sample_budget.py --camsim target/release/camsim \
        --kernel target/release/examples/layers_kernel [--scene data/scenes/bench/layers.json] \
        [--width 128] [--spp 8,24] [--samplers independent,sobol] [--json OUT]

Method (independent of load):
1. The scene at --width px (same sensor, so the same view; height in proportion), rendered on
   one thread under `valgrind --tool=callgrind --dump-instr=yes` at the two spp of --spp.
2. Every instruction address's self cost is read from both profiles; the marginal cost
   (high spp minus low spp, over the extra samples) removes start-up, scene set-up, the aux
   rays, the per-pixel set-up and the image writes.
3. Each address goes to the phase of the innermost frame of its inline stack (`addr2line -i`,
   from the release build's line tables) that names a phase: so an AVX intrinsic inlined into
   `plane_n` counts as traversal/hit, not as `avx.rs`.
Cycles: the same binaries timed natively (`camsim bench`, 1 thread, CPU s) times the TSC rate
(TSC reference cycles, not core cycles: this VM gives `perf` no counters).
"""
import argparse
import collections
import json
import os
import re
import subprocess
import sys
import tempfile

# Innermost-first: the first frame matching a pattern decides the phase.
PHASES = [
    # The EXR/PNG compression differs with the noise of the image, not with the sample count.
    ("image writes (not per sample)", re.compile(r"miniz_oxide|deflate|exr::|png::|zune|fdeflate")),
    ("sample generation", re.compile(r"sampler|sobol|film_lens|PixelSampler|independent::|mix64")),
    ("ray set-up", re.compile(r"generate_rays|concentric|cos_sin_quarter_pi|scalar_rays")),
    ("traversal: ray-primitive tests", re.compile(r"hit_n|plane_n|shape_hit")),
    ("traversal: nearest-hit loop", re.compile(r"intersect_n|traverse_n|NearestHit|Bvh")),
    ("hit: shading (texture, face)", re.compile(r"radiance_n|eval_n|radiance_lit_n|checker_even")),
    ("accumulation", re.compile(r"accumulate|Acc::add")),
    ("sample loop (packets)", re.compile(r"packets|render_pixel")),
    # The minimal kernel's own functions.
    ("sample generation", re.compile(r"layers_kernel::avx2::hashed")),
    ("ray set-up", re.compile(r"layers_kernel::avx2::concentric|layers_kernel::avx2::poly")),
    ("sample loop (packets)", re.compile(r"layers_kernel::avx2::pixel")),
]
# The minimal kernel's variants: precomputed samples, hashed samples, and the fronto-parallel test.
KERNELS = ("--gen table", "--gen hash", "--gen table --fronto")
KERNEL_LINES = {  # the minimal kernel's phases by the comment that opens each block
    "1. The sample": "sample generation",
    "2. The thin-lens ray": "ray set-up",
    "3. Traversal and hit": "traversal: ray-primitive tests",
    "4. Shading": "hit: shading (texture, face)",
    "5. Accumulation": "accumulation",
}


def load():
    with open("/proc/loadavg") as f:
        return " ".join(f.read().split()[:3])


def callgrind(cmd, out):
    """Profile `cmd` (its binary first); the self cost per address of that binary."""
    env = dict(os.environ, RAYON_NUM_THREADS="1")
    subprocess.run(["valgrind", "--tool=callgrind", "--dump-instr=yes", "--compress-pos=no",
                    "--compress-strings=no", f"--callgrind-out-file={out}"] + cmd,
                   check=True, env=env, capture_output=True)
    return parse(out, os.path.realpath(cmd[0]))


def parse(path, binary):
    """Self Ir per instruction address of `binary`'s object, and the whole run's total."""
    cost = collections.Counter()
    skip = False
    total = 0
    main_obj = binary
    ob = None
    with open(path) as f:
        for line in f:
            if line.startswith("ob="):
                ob = line[3:].strip()
            elif line.startswith("calls="):
                skip = True  # the next cost line is the call's inclusive cost
            elif line.startswith("summary:"):
                total = int(line.split()[1])
            elif line[:2] == "0x":
                if skip:
                    skip = False
                    continue
                parts = line.split()
                if ob == main_obj:
                    cost[int(parts[0], 16)] += int(parts[2])
    return cost, total, main_obj


def inline_stacks(binary, addrs, load_base):
    """{addr: [(function, file:line), ...] innermost first} via addr2line -i."""
    text = "\n".join(hex(a - load_base) for a in addrs)
    res = subprocess.run(["addr2line", "-a", "-f", "-i", "-C", "-e", binary], input=text,
                         capture_output=True, text=True, check=True)
    stacks, cur = {}, None
    lines = res.stdout.splitlines()
    i = 0
    while i < len(lines):
        if lines[i].startswith("0x"):
            cur = int(lines[i], 16) + load_base
            stacks[cur] = []
            i += 1
            continue
        stacks[cur].append((lines[i], lines[i + 1] if i + 1 < len(lines) else ""))
        i += 2
    return stacks


def load_base(binary, profile_path):
    """The address valgrind loaded a PIE at: a function's profile address minus its symbol."""
    syms = {}
    res = subprocess.run(["nm", "-C", binary], capture_output=True, text=True, check=True)
    for line in res.stdout.splitlines():
        parts = line.split(None, 2)
        if len(parts) == 3 and parts[1] in "tT":
            syms.setdefault(parts[2], int(parts[0], 16))
    fn, first = None, {}
    with open(profile_path) as f:
        for line in f:
            if line.startswith("fn="):
                fn = line[3:].strip()
            elif line[:2] == "0x" and fn in syms and fn not in first:
                first[fn] = int(line.split()[0], 16)
    bases = collections.Counter((a - syms[n]) & ~0xfff for n, a in first.items())
    return bases.most_common(1)[0][0] if bases else 0


def kernel_phase(stack, source):
    """The minimal kernel's `pixel` is one function: its lines map to phases by block."""
    for fn, loc in stack:
        if "layers_kernel" in loc and "pixel" in fn:
            m = re.search(r":(\d+)", loc)
            if m and source:
                return source.get(int(m.group(1)))
    return None


def kernel_blocks(path):
    """{line number: phase} for the kernel's `pixel` blocks (numbered comments)."""
    out, phase = {}, None
    with open(path) as f:
        for n, line in enumerate(f, 1):
            for key, ph in KERNEL_LINES.items():
                if key in line:
                    phase = ph
            if phase and line.strip().startswith("first += 8"):
                phase = "sample loop (packets)"
            if phase:
                out[n] = phase
    return out


def phase_of(stack, source):
    k = kernel_phase(stack, source)
    for fn, _ in stack:
        for name, pat in PHASES:
            if pat.search(fn):
                if k and name == "sample loop (packets)":
                    return k
                return name
    return k or "other"


def budget(binary, cmds, samples_apart, tmp, tag, source=None):
    """Marginal instructions per sample by phase between two runs."""
    profiles = []
    for i, cmd in enumerate(cmds):
        out = os.path.join(tmp, f"{tag}.{i}.out")
        profiles.append((callgrind(cmd, out), out))
    (lo, lo_total, _), _ = profiles[0]
    (hi, hi_total, _), hi_path = profiles[1]
    base = load_base(binary, hi_path)
    diff = {a: hi[a] - lo.get(a, 0) for a in hi}
    addrs = [a for a, d in diff.items() if abs(d) > 0]
    stacks = inline_stacks(binary, addrs, base)
    phases = collections.Counter()
    files = collections.Counter()
    for a in addrs:
        st = stacks.get(a, [])
        phases[phase_of(st, source)] += diff[a]
        if st:
            files[st[0][1].split(":")[0].split("/")[-1]] += diff[a]
    per = {k: v / samples_apart for k, v in phases.most_common()}
    loop = sum(v for k, v in per.items() if not k.startswith("image writes"))
    return {"total_per_sample": (hi_total - lo_total) / samples_apart,
            "render_loop_per_sample": loop,
            "phases_per_sample": per,
            "innermost_file_per_sample": {k: v / samples_apart for k, v in files.most_common(12)},
            "totals": [lo_total, hi_total]}


def crop(scene, width, tmp):
    with open(scene) as f:
        d = json.load(f)
    w, h = d["camera"]["resolution_px"]
    d["camera"]["resolution_px"] = [width, round(h * width / w)]
    path = os.path.join(tmp, "crop.json")
    with open(path, "w") as f:
        json.dump(d, f)
    return path, d["camera"]["resolution_px"]


def native(camsim, kernel, scene, spp, tsc_hz):
    """Native rates on one thread: camsim bench (CPU s of the sample loop) and the kernel."""
    out = {}
    for sampler in ("independent", "sobol"):
        b = json.loads(subprocess.run(
            [camsim, "bench", scene, "--spp", str(spp), "--threads", "1", "--sampler", sampler,
             "--repeat", "5", "--json"], capture_output=True, text=True, check=True).stdout)
        rate = b["samples_per_cpu_s_x_threads"]
        out[f"camsim {sampler}"] = {"samples_per_cpu_s": rate, "tsc_cycles_per_sample": tsc_hz / rate,
                                    "lanes": b["lanes"], "load": load()}
    for gen in KERNELS if kernel else ():
        k = json.loads(subprocess.run(
            [kernel, scene, "--spp", str(spp), "--threads", "1", "--repeat", "5"] + gen.split(),
            capture_output=True, text=True, check=True).stdout)
        rate = k["samples_per_cpu_s_x_threads"]
        out[f"kernel {gen.replace('--', '')}"] = {"samples_per_cpu_s": rate, "tsc_cycles_per_sample": tsc_hz / rate,
                                "mean_rgb": k["mean_rgb"], "load": load()}
    return out


def tsc_rate():
    with open("/proc/cpuinfo") as f:
        m = re.search(r"cpu MHz\s*:\s*([0-9.]+)", f.read())
    return float(m.group(1)) * 1e6


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--camsim", required=True)
    ap.add_argument("--kernel", help="the minimal kernel's binary (omit: the renderer alone)")
    ap.add_argument("--kernel-source", default=os.path.join(os.path.dirname(__file__), "..", "..",
                                                            "examples", "layers_kernel.rs"))
    ap.add_argument("--scene", default="data/scenes/bench/layers.json")
    ap.add_argument("--width", type=int, default=128)
    ap.add_argument("--spp", default="8,24")
    ap.add_argument("--samplers", default="independent,sobol")
    ap.add_argument("--native-spp", type=int, default=256)
    ap.add_argument("--json")
    args = ap.parse_args()
    lo, hi = (int(s) for s in args.spp.split(","))
    tmp = tempfile.mkdtemp(prefix="budget")
    scene, (w, h) = crop(args.scene, args.width, tmp)
    apart = w * h * (hi - lo)
    result = {"scene": args.scene, "crop_px": [w, h], "spp": [lo, hi], "samples_apart": apart,
              "load_start": load(), "budgets": {}}
    for sampler in args.samplers.split(","):
        cmds = [[args.camsim, "render", scene, "--spp", str(s), "--threads", "1", "--sampler",
                 sampler, "--out", os.path.join(tmp, "r.exr"), "--quiet"] for s in (lo, hi)]
        result["budgets"][f"camsim {sampler}"] = budget(args.camsim, cmds, apart, tmp, sampler)
        print(json.dumps({sampler: result["budgets"][f"camsim {sampler}"]}, indent=1), flush=True)
    source = kernel_blocks(args.kernel_source)
    for gen in KERNELS if args.kernel else ():
        cmds = [[args.kernel, scene, "--spp", str(s), "--threads", "1", "--repeat", "1"] + gen.split()
                for s in (lo, hi)]
        name = f"kernel {gen.replace('--', '')}"
        result["budgets"][name] = budget(args.kernel, cmds, apart, tmp, name.replace(" ", "_"), source)
        print(json.dumps({name: result["budgets"][name]}, indent=1), flush=True)
    tsc = tsc_rate()
    result["tsc_hz"] = tsc
    result["native"] = native(args.camsim, args.kernel, args.scene, args.native_spp, tsc)
    result["load_end"] = load()
    print(json.dumps(result["native"], indent=1))
    if args.json:
        with open(args.json + ".tmp", "w") as f:
            json.dump(result, f, indent=1)
        os.replace(args.json + ".tmp", args.json)


if __name__ == "__main__":
    sys.exit(main())
