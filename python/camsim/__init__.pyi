# Type stubs of the camsim Python package (the public API; units and ranges in the docstrings).
from os import PathLike
from typing import Any, Callable, Dict, List, Literal, Optional, Sequence, Tuple, Union, overload

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, PathLike[str]]
_SceneArg = Union["Scene", _Path]
_Shape = Literal["circle", "polygon", "convex"]
_Method = Literal["polar", "polar-linear", "concentric", "rejection", "fan"]
_Curve = Literal["box", "triangle", "trapezoid", "tabulated"]

class InternalError(RuntimeError): ...

class ThinLens:
    def __init__(self, *, focal_length_mm: float, focus_distance_m: float,
                 f_number: Optional[float] = ..., aperture_diameter_mm: Optional[float] = ...) -> None: ...
    @property
    def focal_length_mm(self) -> float: ...
    @property
    def f_number(self) -> float: ...
    @property
    def aperture_diameter_mm(self) -> float: ...
    @property
    def focus_distance_m(self) -> float: ...
    @property
    def image_distance_mm(self) -> float: ...
    @property
    def magnification(self) -> float: ...
    def coc_diameter_mm(self, depth_m: float) -> float: ...
    def signed_coc_mm(self, depth_m: float) -> float: ...
    def hyperfocal_m(self, coc_limit_mm: float = ...) -> float: ...
    def dof_limits_m(self, coc_limit_mm: float = ...) -> Tuple[float, float]: ...
    def to_dict(self) -> Dict[str, float]: ...

def coc(*, focal_length_mm: float, f_number: float, focus_distance_m: Optional[float] = ...,
        depth_m: float, sensor_width_mm: float = ..., width_px: int = ...,
        coc_limit_mm: float = ..., framing: Literal["physical", "focal-length"] = ...,
        focus_m: Optional[float] = ...) -> Dict[str, Any]: ...

@overload
def sample_aperture(*, shape: _Shape, blades: Optional[int] = ..., rotation_deg: Optional[float] = ...,
                    roundness: Optional[float] = ..., squeeze: float = ...,
                    vertices: Optional[Sequence[Tuple[float, float]]] = ...,
                    method: Optional[_Method] = ..., n: int, seed: int,
                    return_tries: Literal[False] = ...) -> npt.NDArray[np.float64]: ...
@overload
def sample_aperture(*, shape: _Shape, blades: Optional[int] = ..., rotation_deg: Optional[float] = ...,
                    roundness: Optional[float] = ..., squeeze: float = ...,
                    vertices: Optional[Sequence[Tuple[float, float]]] = ...,
                    method: Optional[_Method] = ..., n: int, seed: int,
                    return_tries: Literal[True]) -> Tuple[npt.NDArray[np.float64], int]: ...
def acceptance_rate(*, shape: _Shape, blades: Optional[int] = ..., rotation_deg: Optional[float] = ...,
                    roundness: Optional[float] = ..., squeeze: float = ...,
                    vertices: Optional[Sequence[Tuple[float, float]]] = ...) -> float: ...

class _Result:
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
    # Present only when verdict == "outside_domain" (samples outside the aperture).
    outside_count: int
    first_outside: Tuple[float, float]

def check_samples(points: npt.NDArray[np.floating[Any]], *, shape: _Shape, blades: Optional[int] = ...,
                  rotation_deg: Optional[float] = ..., roundness: Optional[float] = ...,
                  squeeze: float = ..., vertices: Optional[Sequence[Tuple[float, float]]] = ...,
                  resolution: int = ..., alpha: float = ..., tests: int = ...) -> SampleCheck: ...

def sample_shutter(*, curve: _Curve = ..., open_s: float, close_s: float, peak: float = ...,
                   rise: float = ..., fall: float = ..., values: Optional[Sequence[float]] = ...,
                   readout_s: Optional[float] = ..., rows: Optional[int] = ..., row: Optional[int] = ...,
                   n: int, seed: int = ...) -> npt.NDArray[np.float64]: ...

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

def check_shutter_samples(times: npt.NDArray[np.floating[Any]], *, curve: _Curve = ..., open_s: float,
                          close_s: float, peak: float = ..., rise: float = ..., fall: float = ...,
                          values: Optional[Sequence[float]] = ..., readout_s: Optional[float] = ...,
                          rows: Optional[int] = ..., row: Optional[int] = ...,
                          alpha: float = ...) -> ShutterCheck: ...

class Scene:
    @staticmethod
    def from_json(text: str) -> Scene: ...
    @staticmethod
    def from_dict(d: Dict[str, Any]) -> Scene: ...
    @property
    def resolution_px(self) -> Tuple[int, int]: ...
    @property
    def is_layered(self) -> bool: ...
    def to_json(self) -> str: ...
    def to_dict(self) -> Dict[str, Any]: ...

def load_scene(path: _Path) -> Scene: ...
def export_mitsuba(scene: _SceneArg, *, transform: Optional[Callable[[List[List[float]]], Any]] = ...) -> Dict[str, Any]: ...
def read_exr(path: _Path) -> Dict[str, npt.NDArray[np.float32]]: ...

class Render(_Result):
    rgb: npt.NDArray[np.float32]
    variance: npt.NDArray[np.float32]
    z: npt.NDArray[np.float32]
    distance: npt.NDArray[np.float32]
    motion: npt.NDArray[np.float32]
    coc_px: npt.NDArray[np.float32]
    spp: int
    seed: int
    sampler: str
    render_time_s: float

def render(scene: _SceneArg, *, spp: Optional[int] = ..., seed: Optional[int] = ...,
           threads: Optional[int] = ...,
           sampler: Optional[Literal["independent", "stratified", "sobol"]] = ...,
           allow_large: bool = ...) -> Render: ...

class Expected:
    @property
    def mean(self) -> npt.NDArray[np.float64]: ...
    @property
    def variance_1spp(self) -> npt.NDArray[np.float64]: ...
    @property
    def central4_1spp(self) -> npt.NDArray[np.float64]: ...
    @property
    def tolerance(self) -> float: ...
    @property
    def unconverged_pixels(self) -> int: ...
    @property
    def resolution_px(self) -> Tuple[int, int]: ...
    def to_dict(self) -> Dict[str, Any]: ...

def oracle(scene: _SceneArg, *, tolerance: Optional[float] = ...,
           allow_large: bool = ...) -> Expected: ...

class ImageCheck(_Result):
    passed: bool
    pass_fraction: float
    p_value: float
    z: npt.NDArray[np.float64]
    worst: List[Dict[str, Any]]
    z_threshold: float
    pixel_level: float
    min_pixel_p: float
    failing_pixels: int
    channels: List[Dict[str, Any]]
    alpha: float
    width: int
    height: int
    spp: int
    sample_types: List[str]
    accumulator: str
    rays: str
    oracle_tolerance: float
    oracle_resolution: float
    coc_scale: Optional[float]
    coc_fit: Optional[Dict[str, Any]]
    noise_mismatch: Optional[Dict[str, float]]
    statistic: str
    mean_z2_noisy: float
    @property
    def verdict(self) -> Literal["PASS", "FAIL"]: ...

class ReplicateCheck(_Result):
    passed: bool
    replicates: int
    spp: int
    alpha: float
    entry_level: float
    failing_entries: int
    worst: List[Dict[str, Any]]
    directions: List[Dict[str, Any]]
    direction_p: float
    direction_level: float
    directions_skipped: bool
    sample_types: List[str]
    accumulator: str
    rays: str
    oracle_tolerance: float
    oracle_resolution: float
    @property
    def verdict(self) -> Literal["PASS", "FAIL"]: ...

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
    detect_steps: float

class SequentialJudge:
    def __init__(self, scene: _SceneArg, *, alpha: Optional[float] = ...,
                 pass_mean: Optional[Literal["own", "running"]] = ...,
                 detect_steps: Optional[float] = ..., max_spp: Optional[int] = ...,
                 expected: Optional[Expected] = ..., tolerance: Optional[float] = ...,
                 accumulator: Optional[Literal["f32", "f64", "pairwise", "kahan", "unknown"]] = ...,
                 rays: Optional[Literal["f32", "f64"]] = ...) -> None: ...
    def update(self, rgb: Union[npt.NDArray[np.floating[Any]], Render], spp: int) -> SequentialVerdict: ...
    @property
    def spp(self) -> int: ...

@overload
def check_image(scene: _SceneArg, rgb: npt.NDArray[np.floating[Any]], *, spp: int,
                alpha: Optional[float] = ..., fit: Optional[bool] = ...,
                expected: Optional[Expected] = ..., tolerance: Optional[float] = ...,
                accumulator: Optional[str] = ..., rays: Optional[str] = ...,
                pit_seed: Optional[int] = ...) -> ImageCheck: ...
@overload
def check_image(scene: _SceneArg, rgb: Sequence[Union[npt.NDArray[np.floating[Any]], Render]], *,
                spp: int, alpha: Optional[float] = ..., fit: None = ...,
                expected: Optional[Expected] = ..., tolerance: Optional[float] = ...,
                accumulator: Optional[str] = ..., rays: Optional[str] = ...,
                pit_seed: None = ...) -> ReplicateCheck: ...
def compare(a: Union[npt.NDArray[np.floating[Any]], Render], b: Union[npt.NDArray[np.floating[Any]], Render],
            *, spp_a: int, spp_b: int, var_a: Optional[npt.NDArray[np.floating[Any]]] = ...,
            var_b: Optional[npt.NDArray[np.floating[Any]]] = ..., alpha: Optional[float] = ...,
            statistic: Optional[Literal["bounded", "normal"]] = ...,
            sample_max: Union[None, float, Sequence[float]] = ..., scene: Optional[_SceneArg] = ...,
            batches_a: Optional[int] = ..., batches_b: Optional[int] = ...,
            accumulator_a: Optional[Literal["f32", "f64", "pairwise", "kahan", "unknown"]] = ...,
            accumulator_b: Optional[Literal["f32", "f64", "pairwise", "kahan", "unknown"]] = ...
            ) -> ImageCheck: ...
