"""Stop early, still valid: render a camsim layered scene with Mitsuba 3 in passes and let
camsim's sequential judge decide after each pass (papers/sequential-judge.md).

    pip install ./python mitsuba==3.9.1
    python examples/python/mitsuba_sequential.py [SCENE.json] [--pass-spp 16] [--max-passes 64]
                                                 [--aperture-scale S] [--variant scalar_rgb]

Each pass is a separate Mitsuba render with a fresh seed (independent sampler), so its image is
the mean of its own samples (`pass_mean="own"`). After each pass `camsim.SequentialJudge.update`
returns the running verdict: `fail` (the false-alarm rate is at most alpha whenever you stop),
`pass` (every camera direction's one-step change would have been found with 90 % probability by
now) or `continue`. Exit 0 pass, 1 fail, 3 undecided after --max-passes; 0 with a note when
mitsuba is not installed (nothing to drive).

`--aperture-scale 1.05` renders with a 5 % wider aperture than the scene says: the judge must
fail, usually within a few passes.
"""
import argparse
import json
import os
import sys
from types import ModuleType
from typing import List, Optional

import numpy as np
import numpy.typing as npt

import camsim

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT_SCENE = os.path.join(REPO, "data", "scenes", "oracle_circle_far.json")


def scene_with(path: str, aperture_scale: float = 1.0) -> camsim.Scene:
    """The scene file as a camsim.Scene, with its aperture diameter scaled."""
    with open(path) as f:
        d = json.load(f)
    cam = d["camera"]
    if aperture_scale != 1.0:
        if "f_number" in cam:
            cam["f_number"] = cam["f_number"] / aperture_scale
        else:
            cam["aperture_diameter_mm"] = cam["aperture_diameter_mm"] * aperture_scale
    return camsim.Scene.from_dict(d)


def render_pass(mi: ModuleType, scene: camsim.Scene, spp: int, seed: int) -> npt.NDArray[np.float32]:
    """One Mitsuba pass: float32 (H, W, 3), rows top to bottom, the mean of its own samples."""
    tree = camsim.export_mitsuba(scene, transform=mi.ScalarTransform4f)
    tree["sensor"]["sampler"] = {"type": "independent", "sample_count": spp, "seed": seed}
    image = mi.render(mi.load_dict(tree), spp=spp, seed=seed)
    return np.array(image, dtype=np.float32)[..., :3]


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("scene", nargs="?", default=DEFAULT_SCENE, help="layered camsim scene (JSON)")
    ap.add_argument("--pass-spp", type=int, default=16, help="samples per pixel a pass (16)")
    ap.add_argument("--max-passes", type=int, default=64, help="passes at most (64)")
    ap.add_argument("--aperture-scale", type=float, default=1.0,
                    help="render with the aperture diameter times this (1.05: the power twin)")
    ap.add_argument("--alpha", type=float, default=1e-4, help="family-wise level (default 1e-4)")
    ap.add_argument("--variant", default="scalar_rgb", help="Mitsuba variant (scalar_rgb)")
    args = ap.parse_args(argv)
    try:
        import mitsuba as mi
    except ImportError:
        print("mitsuba is not installed (pip install mitsuba==3.9.1): nothing to drive")
        return 0
    mi.set_variant(args.variant)
    nominal = scene_with(args.scene)
    rendered = scene_with(args.scene, args.aperture_scale)
    # Mitsuba sums in f32: the judge's f32 accumulation model.
    judge = camsim.SequentialJudge(nominal, alpha=args.alpha, accumulator="f32")
    v = None
    for k in range(args.max_passes):
        rgb = render_pass(mi, rendered, args.pass_spp, seed=1000 + k)
        v = judge.update(rgb, args.pass_spp)
        print("pass %3d  %6d spp  log10 e = %+7.2f of %.2f  %s"
              % (v.passes, v.spp, v.log10_e, v.log10_threshold, v.status))
        if v.status != "continue":
            break
    if v is None:
        print("--max-passes is 0: nothing judged")
        return 3
    print("verdict      %s" % v.status.upper())
    return {"pass": 0, "fail": 1}.get(v.status, 3)


if __name__ == "__main__":
    sys.exit(main())
