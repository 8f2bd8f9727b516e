"""camsim: a physically-based camera simulation and a ground-truth oracle for renderers.

In-process bindings of the camsim Rust crate: thin-lens optics, aperture and shutter samplers
with their statistical judges, camsim's reference renderer, the exact image oracle for layered
scenes and its judge (``check_image``), with numpy arrays in and out. Every keyword argument has
the name and unit of the matching ``camsim`` CLI flag (``--focus-distance-m`` is
``focus_distance_m``); every judge gives the CLI's verdict for the same input.

Errors: wrong array shape, dtype, NaN/inf or a size that does not match the scene raise
``ValueError`` naming the argument; wrong types raise ``TypeError``; a bug in the Rust code raises
``camsim.InternalError`` (a ``RuntimeError``), never an abort. Long computations release the GIL,
and every function may be called from several threads at once.
"""

from __future__ import annotations

import functools
import inspect
from typing import TYPE_CHECKING, Any, Callable, Dict, List, Optional, Sequence, Tuple, TypeVar, Union

import numpy as np

from . import _native
from ._native import (
    Expected,
    InternalError,
    Scene,
    ThinLens,
    __version__,
    acceptance_rate,
    coc,
    export_mitsuba,
    lens_info,
    load_scene,
    oracle,
    project,
    read_exr,
    sample_aperture,
    sample_shutter,
)

__all__ = [
    "Expected",
    "ImageCheck",
    "InternalError",
    "Render",
    "ReplicateCheck",
    "SampleCheck",
    "Scene",
    "SequentialJudge",
    "SequentialVerdict",
    "ShutterCheck",
    "ThinLens",
    "acceptance_rate",
    "check_image",
    "check_samples",
    "check_shutter_samples",
    "coc",
    "lens_info",
    "compare",
    "diagnose",
    "export_mitsuba",
    "load_scene",
    "oracle",
    "project",
    "read_exr",
    "render",
    "sample_aperture",
    "sample_shutter",
]


if TYPE_CHECKING:  # the stubs' names (camsim/_native.pyi), for the annotations only
    import numpy.typing as npt

    from ._native import (
        _Accumulator,
        _PassMean,
        _Curve,
        _FloatArray,
        _Rays,
        _Sampler,
        _SceneArg,
        _Shape,
        _Statistic,
        _UnprovenPixels,
    )


class _Result:
    """A result: its fields as attributes, ``to_dict()`` and a one-line ``repr``."""

    _summary: Tuple[str, ...] = ()

    def __init__(self, fields: Dict[str, Any]) -> None:
        self._fields = dict(fields)
        for key, value in self._fields.items():
            setattr(self, key, value)

    def to_dict(self) -> Dict[str, Any]:
        """The fields as a dict (numpy arrays included, not copied)."""
        return dict(self._fields)

    def __repr__(self) -> str:
        def show(v: Any) -> str:
            if isinstance(v, np.ndarray):
                return "array(%s, %s)" % ("x".join(map(str, v.shape)), v.dtype)
            if isinstance(v, float):
                return "%.6g" % v
            return repr(v)

        keys = self._summary or tuple(self._fields)
        body = ", ".join("%s=%s" % (k, show(self._fields[k])) for k in keys if k in self._fields)
        return "camsim.%s(%s)" % (type(self).__name__, body)

    def __bool__(self) -> bool:
        return bool(self._fields.get("passed", True))


class SampleCheck(_Result):
    """Verdict of the exact 2D χ² uniformity test (``check_samples``).

    Fields: ``passed`` (bool), ``verdict`` (``"pass"``, ``"rejected"``, ``"outside_domain"``,
    ``"samples_in_zero_pdf_cells"`` or ``"too_few_degrees_of_freedom"``), ``statistic`` (χ²),
    ``dof``, ``p_value``, ``alpha_per_test`` (Šidák share of ``alpha``), ``sample_count``,
    ``resolution`` (histogram cells per side), ``pooled_cells``, ``low_power`` (most cells
    pooled: a PASS says little), ``label``, ``dump``; for ``outside_domain`` the ``outside_count``
    and the ``first_outside`` point, for ``samples_in_zero_pdf_cells`` the ``zero_pdf_count``:
    the CLI's ``check-samples aperture --json`` document, key for key.
    """

    _summary = ("passed", "verdict", "statistic", "dof", "p_value", "alpha_per_test", "sample_count")


class ShutterCheck(_Result):
    """Verdict of the KS test of shutter times (``check_shutter_samples``).

    Fields: ``passed``, ``curve``, ``n``, ``outside_support`` (times outside [open_s, close_s]: any
    fails the check), ``statistic`` (KS D), ``p_value``, ``alpha``, ``open_s``, ``close_s``.
    """

    _summary = ("passed", "curve", "n", "outside_support", "statistic", "p_value", "alpha")


class ImageCheck(_Result):
    """Result of ``check_image`` or ``compare``: the CLI's ``--json`` document, plus ``z``.

    Fields: ``passed`` (no pixel below ``pixel_level`` and ``p_value`` ≥ alpha/2),
    ``pass_fraction`` (in [0, 1]), ``p_value`` (global, over R, G, B), ``z`` (float64 (H, W, 3)
    signed scores), ``worst`` (up to 10 dicts: x, y, channel 0..3, value, expected, p_value,
    method, score), ``z_threshold``, ``pixel_level``, ``min_pixel_p``, ``failing_pixels``,
    ``channels`` (per channel: statistic, dof, p_value), ``alpha``, ``width``, ``height``. For
    ``check_image`` also ``spp``, ``sample_types``, ``accumulator``, ``rays``,
    ``oracle_tolerance``, ``oracle_resolution``, ``oracle_estimated_pixels``,
    ``oracle_loose_bound_pixels``, ``unproven_pixels``, ``oracle_proven``, ``skipped_pixels``,
    ``coc_fit`` (the fit: scale, chi2_at_fit,
    chi2_at_one, identifiable; None without ``fit``), ``noise_mismatch`` (mean_z2, implied_spp:
    the image's noise does not fit ``spp``) and ``coc_scale`` (the fitted CoC scale when it means
    something, else None: 1.05 means "your CoC is 5 % too large"). For ``compare``:
    ``statistic`` and ``mean_z2_noisy``.
    """

    _summary = ("passed", "pass_fraction", "p_value", "z_threshold", "coc_scale")

    @property
    def verdict(self) -> str:
        """``"PASS"`` or ``"FAIL"``, as the CLI prints it."""
        return "PASS" if self else "FAIL"


class Render(_Result):
    """An image from camsim's reference renderer (``render``); rows top to bottom.

    Fields: ``rgb`` float32 (H, W, 3) mean radiance (W·sr⁻¹·m⁻²), ``variance`` float32 (H, W, 3)
    variance of the pixel mean (+inf at spp = 1), ``z`` float32 (H, W) axial depth of the chief
    ray's hit in metres (+inf on a miss), ``distance`` float32 (H, W) distance along it in metres,
    ``motion`` float32 (H, W, 2) screen motion over the open shutter in pixels (+u right, +v
    down), ``coc_px`` float32 (H, W) signed CoC in pixels (+ behind focus), ``spp``, ``seed``,
    ``sampler`` and ``render_time_s``.
    """

    _summary = ("rgb", "spp", "seed", "sampler", "render_time_s")
    rgb: npt.NDArray[np.float32]
    variance: npt.NDArray[np.float32]


def check_samples(points: _FloatArray, *, shape: _Shape, blades: Optional[int] = None,
                  rotation_deg: Optional[float] = None, roundness: Optional[float] = None,
                  squeeze: float = 1.0, vertices: Optional[Sequence[Tuple[float, float]]] = None,
                  resolution: int = 31, alpha: float = 1e-4, tests: int = 1) -> SampleCheck:
    """Test whether aperture points are uniform over an aperture (``camsim check-samples aperture``).

    ``points``: float (n, 2) lens-plane points at unit circumradius (squeeze applied), n ≥ 1.
    The aperture keywords are those of ``sample_aperture``. ``resolution``: odd histogram size in
    [3, 1001] (default 31); ``alpha``: family-wise level in (0, 0.5] (default 1e-4), split over
    ``tests`` ≥ 1 tests by Šidák. Points outside the aperture fail hard. Exact χ² with cell
    probabilities from exact areas (papers/chi2-harness.md).
    """
    out = _native.check_samples(points, shape=shape, blades=blades, rotation_deg=rotation_deg,
                                roundness=roundness, squeeze=squeeze, vertices=vertices,
                                resolution=resolution, alpha=alpha, tests=tests)
    return SampleCheck(out)


def check_shutter_samples(times: _FloatArray, *, curve: _Curve = "box", open_s: float,
                          close_s: float, peak: float = 0.5, rise: float = 0.0, fall: float = 0.0,
                          values: Optional[Sequence[float]] = None,
                          readout_s: Optional[float] = None, rows: Optional[int] = None,
                          row: Optional[int] = None, alpha: float = 1e-4) -> ShutterCheck:
    """KS test of shutter times against a curve (``camsim check-samples shutter``).

    ``times``: float (n,) seconds, n ≥ 2. The curve keywords are those of ``sample_shutter``.
    ``alpha`` in (0, 0.5], default 1e-4. Any time outside [open_s, close_s] fails the check.
    """
    return ShutterCheck(_native.check_shutter_samples(
        times, curve=curve, open_s=open_s, close_s=close_s, peak=peak, rise=rise, fall=fall,
        values=values, readout_s=readout_s, rows=rows, row=row, alpha=alpha))


def render(scene: _SceneArg, *, spp: Optional[int] = None, seed: Optional[int] = None,
           threads: Optional[int] = None, sampler: Optional[_Sampler] = None,
           allow_large: bool = False) -> Render:
    """Render a scene with camsim's reference renderer (``camsim render``), in memory.

    ``spp`` in [1, 1048576], ``seed`` any u64, ``sampler`` ``"independent"``, ``"stratified"`` or
    ``"sobol"``: None takes the scene's ``render`` settings. ``threads`` in [1, 1024], None = all
    cores. Bitwise reproducible whatever the thread count. ``allow_large`` (default False) lifts
    the pixel and camera-sample budgets (``MAX_RENDER_PIXELS``, ``MAX_CAMERA_SAMPLES``).
    """
    return Render(_native.render(scene, spp=spp, seed=seed, threads=threads, sampler=sampler,
                                 allow_large=allow_large))


class ReplicateCheck(_Result):
    """Verdict of ``check_image`` on K ≥ 2 replicates: the CLI's ``check-image --replicates``.

    Fields: ``passed``; ``replicates`` (K) and ``spp``; ``alpha``; ``failing_entries`` (entries,
    pixel × channel, whose Hoeffding/Bernstein p-value is below ``entry_level``: the proven part);
    ``worst`` (up to 10 dicts: x, y, channel 0..3, mean, expected, p_value); ``directions`` (one dict
    per camera direction: name, mean, sd, slack, t, dof, p_value: the Student t tests whose
    calibration is measured, papers/replicate-judge.md); ``direction_p`` (Bonferroni over them)
    and ``direction_level``.
    """

    _summary = ("passed", "replicates", "spp", "failing_entries", "direction_p")

    @property
    def verdict(self) -> str:
        """``"PASS"`` or ``"FAIL"``, as the CLI prints it."""
        return "PASS" if self else "FAIL"


def check_image(scene: _SceneArg,
                rgb: Union[_FloatArray, List[Union[_FloatArray, Render]],
                           Tuple[Union[_FloatArray, Render], ...]], *,
                spp: int, alpha: Optional[float] = None, fit: Optional[bool] = None,
                expected: Optional[Expected] = None, tolerance: Optional[float] = None,
                accumulator: Optional[_Accumulator] = None, rays: Optional[_Rays] = None,
                pit_seed: Optional[int] = None,
                unproven_pixels: Optional[_UnprovenPixels] = None
                ) -> Union[ImageCheck, ReplicateCheck]:
    """Judge an N-spp image of a layered scene against the exact oracle (``camsim check-image``).

    Every keyword is a field of the library's request (``camsim::ops::CheckImage``), which checks
    it and whose default ``None`` takes, as the CLI does. ``rgb``: (H, W, 3) or (H, W, 4)
    float16/32/64 linear radiance, rows top to bottom (alpha ignored), H × W = the scene's
    ``camera.resolution_px``, every value finite. ``spp`` in 1..=1048576 (independent sampling
    assumed; stratified and QMC renders are judged conservatively). ``alpha``: family-wise level
    in [1e-12, 0.5], default 1e-4. ``fit`` (default on, as the CLI without ``--no-fit``) also
    fits the CoC scale (about 20 oracle evaluations at tolerance 1e-3). ``expected``: a
    precomputed ``camsim.oracle(scene)`` to reuse (refused unless computed for this scene's
    ``scene_sha256``); otherwise the oracle is integrated from ``tolerance`` (default 1e-5, in
    [1e-9, 1e-2]) and tightened by the judge until its error is below 1e-3 of every entry's
    standard error at ``spp``, so the verdict does not depend on ``tolerance``. ``accumulator``:
    how the renderer summed each pixel's samples, ``"f32"`` (recursive f32: Mitsuba 3, Cycles),
    ``"f64"`` (camsim, pbrt-v4), ``"pairwise"``, ``"kahan"`` or ``"unknown"`` (the default for an
    array, which records none: the loosest). ``rays``: ``"f32"`` (default) or ``"f64"`` ray
    precision. ``pit_seed``: seed of the global test's randomised-PIT uniforms (default: a hash
    of the image). ``unproven_pixels``: what to do with pixels whose oracle error is the
    quadrature's estimate, not a proven bound (a layer moving obliquely, or moving under a sphere
    focus or with rounded blades; counted in ``oracle_estimated_pixels``): ``"judge"`` (default:
    the verdict then rests on the estimate there), ``"skip"`` (leave them out of every statistic,
    counted in ``skipped_pixels``: every oracle error in the verdict is a proven bound, at some
    cost in power) or ``"refuse"`` (``ValueError`` naming ``unproven_pixels`` and the count when
    there are any); ``oracle_proven`` says whether no estimated pixel entered the verdict.
    Non-layered scenes raise ``ValueError`` naming the object and condition.

    The verdict fails when any pixel's exact-law p-value is below the Šidák level for
    ``alpha/2`` over the image, or when the global χ² of randomised-PIT scores is below
    ``alpha/2``. Its false-alarm rate is at most ``alpha`` given that each tail is exact or a
    proven upper bound (it is), that ``accumulator`` matches the renderer, that the oracle's error
    is what it reports (a proven bound on static pixels and on pixels whose layers move along x
    only or y only; the quadrature's estimate on the others, unless ``unproven_pixels="skip"``
    leaves them out) and that the PIT uniforms, hashed from the
    image, behave as random (measured, not proven: validation/calibration/pit.md). The rate
    measured on camsim's own renders at 1 to 65536 spp is in validation/calibration/calibration.md.

    ``rgb`` a list (or tuple) of K ≥ 2 such images (or ``Render`` results): independent renders
    with different seeds at ``spp`` each, by any unbiased sampler (QMC and stratified included),
    judged as replicates (``check-image --replicates``, papers/replicate-judge.md); returns a
    ``ReplicateCheck``. ``fit`` and ``pit_seed`` do not apply to replicates.
    """
    if isinstance(rgb, (list, tuple)):
        for name, value in (("fit", fit), ("pit_seed", pit_seed)):
            if value is not None:
                raise ValueError("%s does not apply to replicates (a list of images)" % name)
        images = [r.rgb if isinstance(r, Render) else r for r in rgb]
        return ReplicateCheck(_native.check_replicates(scene, images, spp=spp, alpha=alpha,
                                                       expected=expected, tolerance=tolerance,
                                                       accumulator=accumulator, rays=rays,
                                                       unproven_pixels=unproven_pixels))
    return ImageCheck(_native.check_image(scene, rgb, spp=spp, alpha=alpha, fit=fit,
                                          expected=expected, tolerance=tolerance,
                                          accumulator=accumulator, rays=rays, pit_seed=pit_seed,
                                          unproven_pixels=unproven_pixels))


def diagnose(scene: _SceneArg, rgb: _FloatArray, *, spp: int,
             alpha: Optional[float] = None, search_tolerance: Optional[float] = None,
             only: Optional[Sequence[str]] = None) -> Dict[str, Any]:
    """Fit the renderer's effective camera and name the parameter that differs from the scene's
    (``camsim check-image --diagnose``; ``camsim::ops::Diagnose``, papers/diagnosis.md).

    ``rgb`` as for ``check_image``; ``spp`` its samples per pixel (independent sampling).
    ``alpha``: family-wise level over every parameter tested, in [1e-12, 0.5], default 1e-4.
    ``search_tolerance``: the oracle's relative tolerance during the search, in [1e-9, 1e-2],
    default 1e-3 (the p-values use the judge's resolved oracle). ``only``: parameter names to try
    (``aperture_scale``, ``focus_distance_m``, ``blade_rotation_deg``, ``squeeze``,
    ``shutter_offset_s``, ``focus_surface``, ``squeeze_axis``, ``shutter_curve``, ``framing``);
    default every one that applies. Returns the CLI's ``--json`` ``diagnosis`` document as a dict:
    ``parameters`` (estimate, interval, p_value, named, sentence per row), ``named`` and
    ``sentence``.
    """
    return _native.diagnose(scene, rgb, spp=spp, alpha=alpha, search_tolerance=search_tolerance,
                            only=None if only is None else list(only))


class SequentialVerdict(_Result):
    """The running verdict of ``SequentialJudge.update``: the CLI's ``check-image --sequential``
    line for one pass (papers/sequential-judge.md).

    Fields: ``status`` (``"fail"``: the e-value reached 1/α at some pass, final, the false-alarm
    rate at most ``alpha`` whenever the renderer stops; ``"pass"``: not rejected and every camera
    direction's ``detect_steps``-step change found with 90 % probability by now; ``"continue"``:
    render another pass); ``passes`` and ``spp`` (so far); ``alpha``; ``log10_e`` and
    ``log10_threshold`` (log₁₀ 1/α); ``failed_at_spp``; ``directions_log10_e`` and
    ``pixels_log10_e`` (the two halves); ``directions`` (dicts: name, log10_e, detectable_steps);
    ``worst_pixel`` ((x, y, log10_e), over the judged pixels); ``skipped_pixels`` (left out by
    ``unproven_pixels="skip"``); ``detect_steps``. True unless it failed.
    """

    _summary = ("status", "passes", "spp", "log10_e", "log10_threshold")

    def __bool__(self) -> bool:
        return self._fields.get("status") != "fail"


class SequentialJudge:
    """An anytime-valid judge of a progressive render of a layered scene (``camsim check-image
    --sequential``): call ``update(rgb, spp)`` after each pass and stop when its ``status`` is
    ``"fail"`` or ``"pass"``. The false-alarm rate is at most ``alpha`` at any stopping time
    (papers/sequential-judge.md). Independent sampling within and across passes is assumed: each
    pass of ``pass_mean="own"`` needs a fresh seed.

    Every keyword is a field of the library's request (``camsim::ops::SequentialCheck``): ``alpha``
    in [1e-12, 0.5] (default 1e-4); ``pass_mean`` ``"own"`` (default: each ``rgb`` is the mean of
    its own ``spp`` samples) or ``"running"`` (the running mean of all samples so far, ``spp`` the
    total, increasing); ``detect_steps`` in [0.01, 100] (default 1: aperture radius 2 %, focus
    distance 2 %, blade rotation 2°, the other shutter curve); ``max_spp`` (default 65536: the
    total the oracle is resolved for); ``expected``, ``tolerance``, ``accumulator``, ``rays`` and
    ``unproven_pixels`` as for ``check_image``.
    """

    def __init__(self, scene: Union[Scene, str], *, alpha: Optional[float] = None,
                 pass_mean: Optional[_PassMean] = None, detect_steps: Optional[float] = None,
                 max_spp: Optional[int] = None, expected: Optional[Expected] = None,
                 tolerance: Optional[float] = None, accumulator: Optional[_Accumulator] = None,
                 rays: Optional[_Rays] = None,
                 unproven_pixels: Optional[_UnprovenPixels] = None) -> None:
        self._judge = _native.SequentialJudge(scene, alpha=alpha, pass_mean=pass_mean,
                                              detect_steps=detect_steps, max_spp=max_spp,
                                              expected=expected, tolerance=tolerance,
                                              accumulator=accumulator, rays=rays,
                                              unproven_pixels=unproven_pixels)

    def update(self, rgb: Union[_FloatArray, Render], spp: int) -> SequentialVerdict:
        """Add a pass: ``rgb`` (H, W, 3|4, finite) is the mean of ``spp`` samples per pixel (or a
        ``Render``); returns the running verdict."""
        if isinstance(rgb, Render):
            rgb = rgb.rgb
        return SequentialVerdict(self._judge.update(rgb, spp))

    @property
    def spp(self) -> int:
        """Samples per pixel judged so far."""
        return self._judge.spp


def _image_and_variance(x: Union[_FloatArray, Render], var: Optional[_FloatArray],
                        spp: int) -> Tuple[_FloatArray, Optional[_FloatArray]]:
    if isinstance(x, Render):
        if var is None:
            var = np.asarray(x.variance, dtype=np.float64) * spp
            if not np.all(np.isfinite(var)):
                var = None  # one sample: no variance (the bounded statistic uses Hoeffding)
        return x.rgb, var
    return x, var


def compare(a: Union[_FloatArray, Render], b: Union[_FloatArray, Render], *, spp_a: int,
            spp_b: int, var_a: Optional[_FloatArray] = None, var_b: Optional[_FloatArray] = None,
            alpha: Optional[float] = None, statistic: Optional[_Statistic] = None,
            sample_max: Union[None, float, List[float], Tuple[float, ...], _FloatArray] = None,
            scene: Optional[_SceneArg] = None, batches_a: Optional[int] = None,
            batches_b: Optional[int] = None, accumulator_a: Optional[_Accumulator] = None,
            accumulator_b: Optional[_Accumulator] = None) -> ImageCheck:
    """The verdict for two renders of one scene when no oracle exists (``camsim compare``).

    ``a``, ``b``: (H, W, 3|4) float images of the same size, or ``Render`` results (their own
    variance is then used). ``var_a``, ``var_b``: the one-sample variance per pixel (H, W, 3), ≥ 0,
    as the CLI's ``--var-a``; divided by ``spp_a``/``spp_b`` (each in 1..=1048576). ``alpha`` in
    [1e-12, 0.5], default 1e-4. Every keyword is a field of the library's request
    (``camsim::ops::Compare``), which checks it and whose default ``None`` takes, as the CLI does.

    ``statistic="bounded"`` (default): false-alarm rate ≤ ``alpha`` at every spp when every
    sample of both renders lies in [0, M] per channel; M is ``sample_max`` (one number or
    [R, G, B], each > 0) or, if absent, the largest emission of ``scene`` (a layered scene).
    Variances are optional (without them, Hoeffding's bound). ``batches_a``/``batches_b``
    (2..=1048576): the variance comes from that many batch means. ``statistic="normal"``: the
    approximate normal z (needs variances; false-alarms at low spp).

    ``accumulator_a``/``accumulator_b``: how each renderer summed a pixel's samples (``"f32"``,
    ``"f64"``, ``"pairwise"``, ``"kahan"`` or ``"unknown"``; None: ``"unknown"``, the loosest), as
    the CLI reads each EXR's ``camsim/accumulator``.
    """
    a, var_a = _image_and_variance(a, var_a, spp_a)
    b, var_b = _image_and_variance(b, var_b, spp_b)
    maxima: Optional[List[float]] = None
    if isinstance(sample_max, (list, tuple, np.ndarray)):
        maxima = [float(m) for m in sample_max]
    elif sample_max is not None:
        maxima = [float(sample_max)]
    return ImageCheck(_native.compare(a, b, spp_a=spp_a, spp_b=spp_b, var_a=var_a, var_b=var_b,
                                      alpha=alpha, statistic=statistic, sample_max=maxima,
                                      scene=scene, batches_a=batches_a, batches_b=batches_b,
                                      accumulator_a=accumulator_a,
                                      accumulator_b=accumulator_b))


_F = TypeVar("_F", bound=Callable[..., Any])


def _integers_named(f: _F) -> _F:
    """PyO3 raises a bare OverflowError ("Python int too large to convert to C long") for an
    integer outside its Rust type, naming no argument, and ``except ValueError`` misses it. Raise
    a ValueError naming the integer arguments outside [0, 2³²) instead (found by
    tests/test_fuzz_keywords.py)."""
    try:
        sig: Optional[inspect.Signature] = inspect.signature(f)
    except (TypeError, ValueError):
        sig = None

    @functools.wraps(f)
    def call(*args: Any, **kwargs: Any) -> Any:
        try:
            return f(*args, **kwargs)
        except OverflowError as e:
            try:
                given = dict(sig.bind_partial(*args, **kwargs).arguments) if sig else kwargs
            except TypeError:
                given = kwargs
            bad = [f"{k} = {v}" for k, v in given.items()
                   if isinstance(v, int) and not isinstance(v, bool) and not 0 <= v < 2**32]
            raise ValueError("an integer argument is out of its range (%s): %s"
                             % (", ".join(bad) or "?", e)) from e
    return call  # type: ignore[return-value]


acceptance_rate = _integers_named(acceptance_rate)
coc = _integers_named(coc)
lens_info = _integers_named(lens_info)
oracle = _integers_named(oracle)
project = _integers_named(project)
sample_aperture = _integers_named(sample_aperture)
sample_shutter = _integers_named(sample_shutter)
check_samples = _integers_named(check_samples)
check_shutter_samples = _integers_named(check_shutter_samples)
render = _integers_named(render)
check_image = _integers_named(check_image)
diagnose = _integers_named(diagnose)
compare = _integers_named(compare)
SequentialJudge.__init__ = _integers_named(SequentialJudge.__init__)  # type: ignore[method-assign]
SequentialJudge.update = _integers_named(SequentialJudge.update)  # type: ignore[method-assign]
