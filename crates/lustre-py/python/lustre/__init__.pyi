# Type stubs of the lustre package. The model keys and parameter notes below are generated
# from the registry's schema; the rest follows lustre/__init__.py.
import os
from dataclasses import dataclass
from typing import Any, Callable, Dict, List, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from ._lustre import Scene as Scene

__version__: str

# --- BEGIN generated from lustre.models() (python -m lustre._stubs --write) ---
ModelKey = str
# --- END generated ---

F32Array = npt.NDArray[np.float32]
SceneLike = Union[Scene, str, os.PathLike[str], Dict[str, Any]]

@dataclass(frozen=True)
class Param:
    name: str
    kind: Literal["float", "color", "bool", "choice", "text", "file"]
    default: Any
    unit: str
    doc: str
    min: Optional[float] = ...
    max: Optional[float] = ...
    choices: Tuple[str, ...] = ...
    def describe(self) -> str: ...

@dataclass(frozen=True)
class Model:
    key: str
    title: str
    citation: str
    summary: str
    params: Tuple[Param, ...]
    def param(self, name: str) -> Param: ...
    def doc(self) -> str: ...

def models() -> List[Model]: ...
def examples() -> List[Tuple[str, str]]: ...

class Brdf:
    params: Dict[str, Any]
    def __init__(self, model: ModelKey, **params: Any) -> None: ...
    @property
    def model(self) -> str: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def schema(self) -> Model: ...
    def eval(self, wi: npt.ArrayLike, wo: npt.ArrayLike, wavelengths: Optional[npt.ArrayLike] = ...,
             convention: Literal["radiometric", "classic"] = ...) -> F32Array: ...
    def pdf(self, wi: npt.ArrayLike, wo: npt.ArrayLike) -> F32Array: ...
    def sample(self, wo: npt.ArrayLike, u: npt.ArrayLike, wavelengths: Optional[npt.ArrayLike] = ...,
               convention: Literal["radiometric", "classic"] = ...
               ) -> Tuple[F32Array, F32Array, F32Array, npt.NDArray[np.bool_], npt.NDArray[np.bool_]]: ...
    def albedo(self, wo: npt.ArrayLike, wavelengths: Optional[npt.ArrayLike] = ...) -> F32Array: ...

class Image(np.ndarray):
    window: Tuple[int, int, int, int]
    exposure: float
    tonemap: str
    def __new__(cls, array: npt.ArrayLike, window: Optional[Sequence[int]] = ..., exposure: float = ...,
                tonemap: str = ...) -> Image: ...
    def to_png(self, exposure: Optional[float] = ..., tonemap: Optional[str] = ...) -> bytes: ...
    def _repr_png_(self) -> bytes: ...

def load_scene(scene: SceneLike, base_dir: Optional[str] = ...) -> Scene: ...
def render(scene: SceneLike, *, renderer: Optional[Literal["raster", "direct", "path"]] = ...,
           spp: Optional[int] = ..., seed: Optional[int] = ..., crop: Optional[Sequence[int]] = ...,
           width: Optional[int] = ..., height: Optional[int] = ..., max_depth: Optional[int] = ...,
           progress: Optional[Callable[[float], Any]] = ..., threads: Optional[int] = ...,
           **settings: Any) -> Image: ...

@dataclass
class Measurements:
    theta_i: npt.NDArray[np.float64]
    phi_i: npt.NDArray[np.float64]
    theta_o: npt.NDArray[np.float64]
    phi_o: npt.NDArray[np.float64]
    value: npt.NDArray[np.float64]
    reflectance: List[Tuple[float, float, List[float]]] = ...
    def __len__(self) -> int: ...
    def arrays(self) -> Dict[str, npt.NDArray[np.float64]]: ...

@dataclass(frozen=True)
class FittedParam:
    name: str
    value: Any
    min: float
    max: float
    at_bound: bool
    sensitive: bool

@dataclass(frozen=True)
class FitReport:
    model: str
    params: Dict[str, Any]
    fitted: Tuple[FittedParam, ...]
    metric: str
    error: float
    errors: Dict[str, float]
    samples: int
    evaluations: int
    descents: int
    def brdf(self) -> Brdf: ...

def gonio(model: Union[ModelKey, Brdf], *, theta_i_deg: Optional[Sequence[float]] = ...,
          phi_i_deg: Optional[Sequence[float]] = ..., theta_o_steps: int = ..., phi_o_steps: int = ...,
          noise: float = ..., seed: int = ..., **params: Any) -> Measurements: ...
def fit(data: Union[Measurements, str], model: ModelKey, *, fixed: Optional[Dict[str, Any]] = ...,
        **options: Any) -> FitReport: ...
def compare(data: Union[Measurements, str], models: Sequence[str], **options: Any
            ) -> Tuple[List[FitReport], List[Tuple[str, str]]]: ...
