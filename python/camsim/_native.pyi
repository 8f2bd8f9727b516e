# Type stubs of camsim._native, the compiled extension (python/src/*.rs). The public package
# (camsim/__init__.pyi) re-exports its classes and wraps its dict-returning judges in result
# classes; these stubs type the raw entry points, which the tests also call.
from os import PathLike
from typing import (Any, Callable, Dict, List, Literal, Optional, Sequence, Tuple, TypedDict, Union, final,
                    overload)

from typing_extensions import Self

import numpy as np
import numpy.typing as npt

__version__: str
__all__ = [
    "InternalError", "__version__", "_panic_for_test", "_arm_panic_for_test", "_entry_points",
    "ThinLens", "coc", "sample_aperture", "acceptance_rate", "check_samples", "sample_shutter",
    "check_shutter_samples", "Scene", "load_scene", "export_mitsuba", "Expected", "read_exr",
    "render", "oracle", "check_image", "check_replicates", "compare", "diagnose", "project",
    "lens_info", "SequentialJudge",
]

_Path = Union[str, PathLike[str]]
_SceneArg = Union["Scene", _Path]
_FloatArray = npt.NDArray[np.floating[Any]]
_Shape = Literal["circle", "polygon", "convex"]
_Method = Literal["polar", "polar-linear", "concentric", "rejection", "fan"]
_Curve = Literal["box", "triangle", "trapezoid", "tabulated"]
_Sampler = Literal["independent", "stratified", "sobol"]
_Accumulator = Literal["f32", "f64", "pairwise", "kahan", "unknown"]
_Rays = Literal["f32", "f64"]
_UnprovenPixels = Literal["judge", "skip", "refuse"]
_Statistic = Literal["bounded", "normal"]

class InternalError(RuntimeError): ...

class _CocReport(TypedDict):
    # camsim::optics::CocReport, the CLI's `coc --json`.
    coc_diameter_mm: float
    coc_diameter_px: float
    signed_coc_mm: float
    signed_coc_px: float
    side: Literal["behind focus", "in front of focus", "in focus"]
    seed_variant_coc_mm: float
    shader_coc_mm: float
    shader_aperture_size_mm: float
    image_distance_mm: float
    magnification: float
    hyperfocal_m: float
    dof_near_m: float
    dof_far_m: Optional[float]  # None: at infinity
    angle_of_view_deg: float
    framing: Literal["physical", "focal_length"]

class _LensDict(TypedDict):
    focal_length_mm: float
    f_number: float
    aperture_diameter_mm: float
    focus_distance_m: float
    image_distance_mm: float

# The compiled classes: frozen, not subclassable.
@final
class ThinLens:
    def __new__(cls, *, focal_length_mm: float, focus_distance_m: float,
                f_number: Optional[float] = ..., aperture_diameter_mm: Optional[float] = ...) -> Self: ...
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
    def to_dict(self) -> _LensDict: ...

def coc(*, focal_length_mm: float, f_number: float, focus_distance_m: Optional[float] = ...,
        depth_m: float, sensor_width_mm: float = ..., width_px: int = ...,
        coc_limit_mm: float = ..., framing: Literal["physical", "focal-length", "focal_length"] = ...,
        focus_m: Optional[float] = ...) -> _CocReport: ...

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
def check_samples(points: _FloatArray, *, shape: _Shape, blades: Optional[int] = ...,
                  rotation_deg: Optional[float] = ..., roundness: Optional[float] = ...,
                  squeeze: float = ..., vertices: Optional[Sequence[Tuple[float, float]]] = ...,
                  resolution: int = ..., alpha: float = ..., tests: int = ...) -> Dict[str, Any]: ...
def sample_shutter(*, curve: _Curve = ..., open_s: float, close_s: float, peak: float = ...,
                   rise: float = ..., fall: float = ..., values: Optional[Sequence[float]] = ...,
                   readout_s: Optional[float] = ..., rows: Optional[int] = ..., row: Optional[int] = ...,
                   n: int, seed: int = ...) -> npt.NDArray[np.float64]: ...
def check_shutter_samples(times: _FloatArray, *, curve: _Curve = ..., open_s: float,
                          close_s: float, peak: float = ..., rise: float = ..., fall: float = ...,
                          values: Optional[Sequence[float]] = ..., readout_s: Optional[float] = ...,
                          rows: Optional[int] = ..., row: Optional[int] = ...,
                          alpha: float = ...) -> Dict[str, Any]: ...

@final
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
def export_mitsuba(scene: _SceneArg, *,
                   transform: Optional[Callable[[List[List[float]]], object]] = ...) -> Dict[str, Any]: ...
# Per point: its film position (u, v) in pixels from the top-left corner, or "outside".
_PassMean = Literal["own", "running"]
@final
class SequentialJudge:
    def __new__(cls, scene: _SceneArg, *, alpha: Optional[float] = ..., pass_mean: Optional[_PassMean] = ...,
                detect_steps: Optional[float] = ..., max_spp: Optional[int] = ...,
                expected: Optional[Expected] = ..., tolerance: Optional[float] = ...,
                accumulator: Optional[_Accumulator] = ..., rays: Optional[_Rays] = ...,
                unproven_pixels: Optional[_UnprovenPixels] = ...) -> Self: ...
    def update(self, rgb: _FloatArray, spp: int) -> Dict[str, Any]: ...
    @property
    def spp(self) -> int: ...

# First-order data of a pbrt-v4 lens file, in mm (ops::LensInfoReport's keys).
def lens_info(path: _Path, *, focus_distance_m: Optional[float] = ...) -> Dict[str, Any]: ...
_Position = Union[Tuple[float, float], Literal["outside"]]
@overload
def project(scene: _SceneArg, points_m: Sequence[Tuple[float, float, float]], *,
            per_channel: Literal[False] = ...) -> List[_Position]: ...
@overload
def project(scene: _SceneArg, points_m: Sequence[Tuple[float, float, float]], *,
            per_channel: Literal[True]) -> List[Tuple[_Position, _Position, _Position]]: ...
# Channel name ("R", "R.var1spp", ...) -> float32 (H, W) plane.
def read_exr(path: _Path) -> Dict[str, npt.NDArray[np.float32]]: ...

class _ExpectedDict(TypedDict):
    mean: npt.NDArray[np.float64]
    variance_1spp: npt.NDArray[np.float64]
    central4_1spp: npt.NDArray[np.float64]
    tolerance: float
    unconverged_pixels: int
    resolution_px: Tuple[int, int]

@final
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
    def to_dict(self) -> _ExpectedDict: ...

def render(scene: _SceneArg, *, spp: Optional[int] = ..., seed: Optional[int] = ...,
           threads: Optional[int] = ..., sampler: Optional[_Sampler] = ...,
           allow_large: bool = ...) -> Dict[str, Any]: ...
def oracle(scene: _SceneArg, *, tolerance: Optional[float] = ...,
           allow_large: bool = ...) -> Expected: ...
def check_image(scene: _SceneArg, rgb: _FloatArray, *, spp: int, alpha: Optional[float] = ...,
                fit: Optional[bool] = ..., expected: Optional[Expected] = ...,
                tolerance: Optional[float] = ..., accumulator: Optional[_Accumulator] = ...,
                rays: Optional[_Rays] = ..., pit_seed: Optional[int] = ...,
                unproven_pixels: Optional[_UnprovenPixels] = ...) -> Dict[str, Any]: ...
def diagnose(scene: _SceneArg, rgb: _FloatArray, *, spp: int, alpha: Optional[float] = ...,
             search_tolerance: Optional[float] = ...,
             only: Optional[List[str]] = ...) -> Dict[str, Any]: ...
def check_replicates(scene: _SceneArg, replicates: List[_FloatArray], *, spp: int,
                     alpha: Optional[float] = ..., expected: Optional[Expected] = ...,
                     tolerance: Optional[float] = ..., accumulator: Optional[_Accumulator] = ...,
                     rays: Optional[_Rays] = ...,
                     unproven_pixels: Optional[_UnprovenPixels] = ...) -> Dict[str, Any]: ...
def compare(a: _FloatArray, b: _FloatArray, *, spp_a: int, spp_b: int,
            var_a: Optional[_FloatArray] = ..., var_b: Optional[_FloatArray] = ...,
            alpha: Optional[float] = ..., statistic: Optional[_Statistic] = ...,
            sample_max: Optional[Sequence[float]] = ..., scene: Optional[_SceneArg] = ...,
            batches_a: Optional[int] = ..., batches_b: Optional[int] = ...,
            accumulator_a: Optional[_Accumulator] = ...,
            accumulator_b: Optional[_Accumulator] = ...) -> Dict[str, Any]: ...

# Test hooks (python/tests/test_internal_errors.py).
def _panic_for_test() -> None: ...
def _arm_panic_for_test(name: str) -> None: ...
def _entry_points() -> List[str]: ...
