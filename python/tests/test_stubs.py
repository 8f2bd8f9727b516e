"""The shipped stubs name what the extension returns: every key of a result (its fields, a
TypedDict's keys) is declared in the installed camsim/*.pyi, and every declared key that is not
conditional comes back. (mypy checks the code against the stubs, stubtest the signatures; neither
sees the keys of a dict built in Rust.)"""
import ast
import os
from typing import Dict, Iterable, Mapping, Set

import pytest

import camsim
from conftest import scene_path

STUB_DIR = os.path.dirname(camsim.__file__)


def declared_fields() -> Dict[str, Set[str]]:
    """Class name -> its annotated names, over both stubs (classes and TypedDicts alike)."""
    out: Dict[str, Set[str]] = {}
    for name in ("__init__.pyi", "_native.pyi"):
        with open(os.path.join(STUB_DIR, name)) as f:
            tree = ast.parse(f.read())
        for node in tree.body:
            if isinstance(node, ast.ClassDef):
                out[node.name] = {s.target.id for s in node.body
                                  if isinstance(s, ast.AnnAssign) and isinstance(s.target, ast.Name)}
    return out


FIELDS = declared_fields()


def same_keys(stub_class: str, keys: Iterable[str], conditional: Iterable[str] = ()) -> None:
    declared, got = FIELDS[stub_class], set(keys)
    assert got <= declared, ("returned but not in the stub", stub_class, got - declared)
    missing = declared - got - set(conditional)
    assert not missing, ("in the stub but not returned", stub_class, missing)


def each(rows: Iterable[Mapping[str, object]]) -> Set[str]:
    """The keys of every row (all rows must have the same)."""
    keys = [set(r) for r in rows]
    assert keys and all(k == keys[0] for k in keys), keys
    return keys[0]


@pytest.fixture(scope="module")
def scene() -> camsim.Scene:
    return camsim.load_scene(scene_path("oracle_occlusion"))


def test_optics_keys_are_the_stubs() -> None:
    same_keys("_CocReport", camsim.coc(focal_length_mm=50, f_number=2, focus_distance_m=2,
                                       depth_m=4))
    lens = camsim.ThinLens(focal_length_mm=50, f_number=2, focus_distance_m=2)
    same_keys("_LensDict", lens.to_dict())


def test_sample_check_fields_are_the_stubs() -> None:
    pts = camsim.sample_aperture(shape="circle", n=2000, seed=1)
    conditional = {"outside_count", "first_outside", "zero_pdf_count"}
    same_keys("SampleCheck", camsim.check_samples(pts, shape="circle", resolution=11).to_dict(),
              conditional)
    pts[0] = (0.99, 0.99)
    outside = camsim.check_samples(pts, shape="circle", resolution=11).to_dict()
    same_keys("SampleCheck", outside, {"zero_pdf_count"})
    t = camsim.sample_shutter(open_s=0.0, close_s=1.0, n=100, seed=1)
    same_keys("ShutterCheck", camsim.check_shutter_samples(t, open_s=0.0, close_s=1.0).to_dict())


def test_image_results_are_the_stubs(scene: camsim.Scene) -> None:
    img = camsim.render(scene, spp=4, seed=1)
    same_keys("Render", img.to_dict())
    expected = camsim.oracle(scene, tolerance=1e-3)
    same_keys("_ExpectedDict", expected.to_dict())
    compare_only = {"statistic", "mean_z2_noisy"}
    res = camsim.check_image(scene, img.rgb, spp=4, expected=expected, fit=False)
    same_keys("ImageCheck", res.to_dict(), compare_only)
    same_keys("_WorstPixel", each(res.worst))
    same_keys("_ChannelTest", each(res.channels))
    # The fit's keys (noise_mismatch: an image whose noise does not fit spp).
    noisy = camsim.render(scene, spp=1, seed=2).rgb
    fitted = camsim.check_image(scene, noisy, spp=4096, expected=expected, fit=True)
    assert fitted.coc_fit is not None and fitted.noise_mismatch is not None, fitted
    same_keys("_CocFit", fitted.coc_fit)
    same_keys("_NoiseMismatch", fitted.noise_mismatch)
    check_image_only = set(FIELDS["ImageCheck"]) - set(FIELDS["_Result"]) - set(
        camsim.compare(img, img, spp_a=4, spp_b=4, scene=scene).to_dict())
    same_keys("ImageCheck", camsim.compare(img, img, spp_a=4, spp_b=4, scene=scene).to_dict(),
              check_image_only)
    assert compare_only.isdisjoint(check_image_only)


def test_replicate_results_are_the_stubs() -> None:
    d = camsim.load_scene(scene_path("oracle_polygon_near")).to_dict()
    d["camera"]["resolution_px"] = [16, 12]
    small = camsim.Scene.from_dict(d)
    # (at 4 spp the direction tests are skipped; 64 spp runs them)
    images = [camsim.render(small, spp=64, seed=10 + k).rgb for k in range(2)]
    res = camsim.check_image(small, images, spp=64, expected=camsim.oracle(small, tolerance=1e-3))
    assert not res.directions_skipped
    same_keys("ReplicateCheck", res.to_dict())
    same_keys("_DirectionTest", each(res.directions))
    same_keys("_WorstEntry", each(res.worst))
