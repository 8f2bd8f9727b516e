"""A real client: render a camsim layered scene with Mitsuba 3 and ask camsim, in the same
process, whether the image is right.

    pip install ./python mitsuba==3.9.1
    python examples/python/mitsuba_check_image.py [SCENE.json] [--spp N] [--width-px W]
                                                  [--aperture-scale S] [--variant scalar_rgb]

1. camsim exports the scene to a Mitsuba `load_dict` tree (`camsim.export_mitsuba`, the same tree
   as `camsim export mitsuba --format dict`);
2. Mitsuba renders it (thinlens, hdrfilm f32 with a box filter, independent sampler);
3. the numpy image goes to `camsim.check_image`, which judges every pixel against the exact
   oracle of the layered scene, and the verdict is printed. Exit 0 PASS, 1 FAIL.

`--aperture-scale 1.05` renders with a 5 % wider aperture than the scene says (the power twin:
camsim must say FAIL and fit a CoC scale near 1.05). `--width-px` rescales the resolution (aspect
kept) to keep the run short.
"""
import argparse
import json
import os
import sys
import time
from typing import Any, Dict, List, Optional

import numpy as np
import numpy.typing as npt

import camsim

REPO = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
DEFAULT_SCENE = os.path.join(REPO, "data", "scenes", "mitsuba_dof_layers.json")


def scene_with(path: str, width_px: Optional[int] = None,
               aperture_scale: float = 1.0) -> camsim.Scene:
    """The scene file as a camsim.Scene, optionally resized and with its aperture scaled."""
    with open(path) as f:
        d: Dict[str, Any] = json.load(f)
    cam = d["camera"]
    if width_px is not None:
        w, h = cam["resolution_px"]
        cam["resolution_px"] = [width_px, max(1, round(h * width_px / w))]
    if aperture_scale != 1.0:
        if "f_number" in cam:
            cam["f_number"] = cam["f_number"] / aperture_scale
        else:
            cam["aperture_diameter_mm"] = cam["aperture_diameter_mm"] * aperture_scale
    return camsim.Scene.from_dict(d)


def render_with_mitsuba(scene: camsim.Scene, spp: int, seed: int,
                        variant: str) -> npt.NDArray[np.float32]:
    """Mitsuba 3's render of a camsim scene: float32 (H, W, 3), rows top to bottom."""
    import mitsuba as mi

    mi.set_variant(variant)
    tree = camsim.export_mitsuba(scene, transform=mi.ScalarTransform4f)
    tree["sensor"]["sampler"]["sample_count"] = spp
    tree["sensor"]["sampler"]["seed"] = seed
    image = mi.render(mi.load_dict(tree), spp=spp, seed=seed)
    return np.array(image, dtype=np.float32)[..., :3]


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("scene", nargs="?", default=DEFAULT_SCENE, help="layered camsim scene (JSON)")
    ap.add_argument("--spp", type=int, default=64, help="samples per pixel (default 64)")
    ap.add_argument("--seed", type=int, default=1, help="Mitsuba sampler seed (default 1)")
    ap.add_argument("--width-px", type=int, default=None, help="resize to this width (aspect kept)")
    ap.add_argument("--aperture-scale", type=float, default=1.0,
                    help="render with the aperture diameter times this (1.05: the power twin)")
    ap.add_argument("--variant", default="scalar_rgb",
                    help="Mitsuba variant (default scalar_rgb; llvm_ad_rgb needs libLLVM)")
    ap.add_argument("--alpha", type=float, default=1e-4, help="family-wise level (default 1e-4)")
    ap.add_argument("--fit", choices=["fail", "always", "never"], default="fail",
                    help="fit the CoC scale (about 20 oracle evaluations): on FAIL (default), "
                         "always or never")
    args = ap.parse_args(argv)

    nominal = scene_with(args.scene, args.width_px)
    rendered = scene_with(args.scene, args.width_px, args.aperture_scale)
    t0 = time.perf_counter()
    rgb = render_with_mitsuba(rendered, args.spp, args.seed, args.variant)
    t1 = time.perf_counter()
    expected = camsim.oracle(nominal, tolerance=1e-5)
    res = camsim.check_image(nominal, rgb, spp=args.spp, alpha=args.alpha, expected=expected)
    if args.fit == "always" or (args.fit == "fail" and not res.passed):
        # Why it failed: the CoC scale that best explains Mitsuba's image.
        res = camsim.check_image(nominal, rgb, spp=args.spp, alpha=args.alpha, fit=True,
                                 expected=expected)
    t2 = time.perf_counter()
    w, h = nominal.resolution_px
    print("scene        %s (%dx%d px), aperture x %g" % (args.scene, w, h, args.aperture_scale))
    print("mitsuba      %s, %d spp, seed %d: %.2f s" % (args.variant, args.spp, args.seed, t1 - t0))
    print("camsim       oracle and check_image in %.2f s" % (t2 - t1))
    print("pixels       %.4f %% within |z| <= %.3f (need >= 99.75 %%)"
          % (100 * res.pass_fraction, res.z_threshold))
    print("global       p = %.3e (alpha = %g)" % (res.p_value, args.alpha))
    if res.coc_scale is not None:
        pct = 100 * (res.coc_scale - 1)
        print("CoC scale    %.4f (Mitsuba's CoC is %.1f %% too %s)"
              % (res.coc_scale, abs(pct), "large" if pct >= 0 else "small"))
    print("verdict      %s" % res.verdict)
    return 0 if res.passed else 1


if __name__ == "__main__":
    sys.exit(main())
