# Type stubs of the camsim Python package (the public API; units and ranges in the docstrings).
# The compiled classes and functions are typed in _native.pyi and re-exported here; the judges'
# result classes (camsim/__init__.py) hold the fields of the CLI's --json documents.
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, TypedDict, Union, overload

import numpy as np
import numpy.typing as npt

from ._native import (
    Expected as Expected,
    InternalError as InternalError,
    Scene as Scene,
    ThinLens as ThinLens,
    __version__ as __version__,
    acceptance_rate as acceptance_rate,
    coc as coc,
    export_mitsuba as export_mitsuba,
    lens_info as lens_info,
    load_scene as load_scene,
    oracle as oracle,
    project as project,
    read_exr as read_exr,
    sample_aperture as sample_aperture,
    sample_shutter as sample_shutter,
)
from ._native import (
    _Accumulator,
    _Curve,
    _FloatArray,
    _Rays,
    _SceneArg,
    _Sampler,
    _Shape,
    _Statistic,
    _UnprovenPixels,
)

__all__ = [
    "Expected",
    "ImageCheck",
    "InternalError",
    "Render",
    "ReplicateCheck",
    "SampleCheck",
    "SequentialJudge",
    "SequentialVerdict",
    "Scene",
    "ShutterCheck",
    "ThinLens",
    "acceptance_rate",
    "check_image",
    "check_samples",
    "check_shutter_samples",
    "coc",
    "compare",
    "diagnose",
    "export_mitsuba",
    "lens_info",
    "load_scene",
    "oracle",
    "project",
    "read_exr",
    "render",
    "sample_aperture",
    "sample_shutter",
]

class _Result:
    def __init__(self, fields: Dict[str, Any]) -> None: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def __bool__(self) -> bool: ...

class SampleCheck(_Result):
    passed: bool
    verdict: Literal["pass", "rejected", "outside_domain", "samples_in_zero_pdf_cells",
                     "too_few_degrees_of_freedom"]
    statistic: float
    dof: int
    p_value: float
    alpha_per_test: float
    sample_count: int
    resolution: int
    pooled_cells: int
    low_power: bool
    label: str
    dump: Optional[str]
    # Present only when verdict == "outside_domain" (samples outside the aperture).
    outside_count: int
    first_outside: List[float]  # [x, y]
    # Present only when verdict == "samples_in_zero_pdf_cells".
    zero_pdf_count: int

def check_samples(points: _FloatArray, *, shape: _Shape, blades: Optional[int] = ...,
                  rotation_deg: Optional[float] = ..., roundness: Optional[float] = ...,
                  squeeze: float = ..., vertices: Optional[Sequence[Tuple[float, float]]] = ...,
                  resolution: int = ..., alpha: float = ..., tests: int = ...) -> SampleCheck: ...

class ShutterCheck(_Result):
    passed: bool
    curve: str
    n: int
    outside_support: int
    statistic: float
    p_value: float
    alpha: float
    open_s: float
    close_s: float

def check_shutter_samples(times: _FloatArray, *, curve: _Curve = ..., open_s: float,
                          close_s: float, peak: float = ..., rise: float = ..., fall: float = ...,
                          values: Optional[Sequence[float]] = ..., readout_s: Optional[float] = ...,
                          rows: Optional[int] = ..., row: Optional[int] = ...,
                          alpha: float = ...) -> ShutterCheck: ...

class Render(_Result):
    rgb: npt.NDArray[np.float32]
    variance: npt.NDArray[np.float32]
    z: npt.NDArray[np.float32]
    distance: npt.NDArray[np.float32]
    motion: npt.NDArray[np.float32]
    coc_px: npt.NDArray[np.float32]
    spp: int
    seed: int
    sampler: _Sampler
    render_time_s: float

def render(scene: _SceneArg, *, spp: Optional[int] = ..., seed: Optional[int] = ...,
           threads: Optional[int] = ..., sampler: Optional[_Sampler] = ...,
           allow_large: bool = ...) -> Render: ...

class _WorstPixel(TypedDict):
    # camsim::oracle::Entry: the pixel (x right, y down), channel 0..3 (R, G, B, the global test).
    x: int
    y: int
    channel: int
    value: float
    expected: float
    p_value: float
    method: Optional[str]
    score: float

class _ChannelTest(TypedDict):
    statistic: float
    dof: int
    p_value: float

class _CocFit(TypedDict):
    scale: float
    chi2_at_fit: float
    chi2_at_one: float
    identifiable: bool

class _NoiseMismatch(TypedDict):
    mean_z2: float
    implied_spp: float

class ImageCheck(_Result):
    # check_image and compare: the verdict's fields.
    passed: bool
    pass_fraction: float
    p_value: float
    z: npt.NDArray[np.float64]
    worst: List[_WorstPixel]
    z_threshold: float
    pixel_level: float
    min_pixel_p: float
    failing_pixels: int
    channels: List[_ChannelTest]
    alpha: float
    width: int
    height: int
    # check_image only.
    spp: int
    pixels: int
    sample_types: List[str]
    accumulator: _Accumulator
    rays: _Rays
    oracle_tolerance: float
    oracle_resolution: float
    oracle_estimated_pixels: int
    oracle_loose_bound_pixels: int
    unproven_pixels: _UnprovenPixels
    oracle_proven: bool
    skipped_pixels: int
    coc_scale: Optional[float]
    coc_fit: Optional[_CocFit]
    noise_mismatch: Optional[_NoiseMismatch]
    # compare only.
    statistic: _Statistic
    mean_z2_noisy: float
    @property
    def verdict(self) -> Literal["PASS", "FAIL"]: ...

class _WorstEntry(TypedDict):
    x: int
    y: int
    channel: int
    mean: float
    expected: float
    p_value: float

class _DirectionTest(TypedDict):
    name: str
    mean: float
    sd: float
    slack: float
    t: float
    dof: int
    p_value: float

class ReplicateCheck(_Result):
    passed: bool
    replicates: int
    spp: int
    pixels: int
    alpha: float
    entry_level: float
    failing_entries: int
    worst: List[_WorstEntry]
    directions: List[_DirectionTest]
    direction_p: float
    direction_level: float
    directions_skipped: bool
    sample_types: List[str]
    accumulator: _Accumulator
    rays: _Rays
    oracle_tolerance: float
    oracle_resolution: float
    oracle_estimated_pixels: int
    oracle_loose_bound_pixels: int
    unproven_pixels: _UnprovenPixels
    oracle_proven: bool
    skipped_pixels: int
    @property
    def verdict(self) -> Literal["PASS", "FAIL"]: ...

# A list or tuple (as the wrapper tests): of arrays, of renders, or of both.
_Replicates = Union[List[_FloatArray], List[Render], List[Union[_FloatArray, Render]],
                    Tuple[Union[_FloatArray, Render], ...]]

class SequentialVerdict(_Result):
    status: Literal["fail", "pass", "continue"]
    passes: int
    spp: int
    alpha: float
    log10_e: float
    log10_threshold: float
    failed_at_spp: Optional[int]
    directions_log10_e: float
    pixels_log10_e: float
    directions: List[Dict[str, Any]]
    worst_pixel: Optional[Tuple[int, int, float]]
    skipped_pixels: int
    detect_steps: float

class SequentialJudge:
    def __init__(self, scene: _SceneArg, *, alpha: Optional[float] = ...,
                 pass_mean: Optional[Literal["own", "running"]] = ...,
                 detect_steps: Optional[float] = ..., max_spp: Optional[int] = ...,
                 expected: Optional[Expected] = ..., tolerance: Optional[float] = ...,
                 accumulator: Optional[Literal["f32", "f64", "pairwise", "kahan", "unknown"]] = ...,
                 rays: Optional[Literal["f32", "f64"]] = ...,
                 unproven_pixels: Optional[_UnprovenPixels] = ...) -> None: ...
    def update(self, rgb: Union[npt.NDArray[np.floating[Any]], Render], spp: int) -> SequentialVerdict: ...
    @property
    def spp(self) -> int: ...

@overload
def check_image(scene: _SceneArg, rgb: _FloatArray, *, spp: int,
                alpha: Optional[float] = ..., fit: Optional[bool] = ...,
                expected: Optional[Expected] = ..., tolerance: Optional[float] = ...,
                accumulator: Optional[_Accumulator] = ..., rays: Optional[_Rays] = ...,
                pit_seed: Optional[int] = ...,
                unproven_pixels: Optional[_UnprovenPixels] = ...) -> ImageCheck: ...
@overload
def check_image(scene: _SceneArg, rgb: _Replicates, *,
                spp: int, alpha: Optional[float] = ..., fit: None = ...,
                expected: Optional[Expected] = ..., tolerance: Optional[float] = ...,
                accumulator: Optional[_Accumulator] = ..., rays: Optional[_Rays] = ...,
                pit_seed: None = ...,
                unproven_pixels: Optional[_UnprovenPixels] = ...) -> ReplicateCheck: ...
def diagnose(scene: _SceneArg, rgb: _FloatArray, *, spp: int,
             alpha: Optional[float] = ..., search_tolerance: Optional[float] = ...,
             only: Optional[Sequence[str]] = ...) -> Dict[str, Any]: ...
def compare(a: Union[_FloatArray, Render], b: Union[_FloatArray, Render],
            *, spp_a: int, spp_b: int, var_a: Optional[_FloatArray] = ...,
            var_b: Optional[_FloatArray] = ..., alpha: Optional[float] = ...,
            statistic: Optional[_Statistic] = ...,
            sample_max: Union[None, float, List[float], Tuple[float, ...], _FloatArray] = ...,
            scene: Optional[_SceneArg] = ..., batches_a: Optional[int] = ...,
            batches_b: Optional[int] = ..., accumulator_a: Optional[_Accumulator] = ...,
            accumulator_b: Optional[_Accumulator] = ...) -> ImageCheck: ...
