"""Lustre from Python: reflection models, renders and the BRDF laboratory.

The native module ``lustre._lustre`` (Rust, PyO3) does the work with the GIL released;
this package turns its plain data into dataclasses and images that show themselves in
Jupyter. Directions are float32 arrays of shape (N, 3) in the local shading frame (z is
the normal), both pointing away from the surface; angles in the laboratory are radians
unless a name ends in ``_deg``.

    >>> import lustre, numpy as np
    >>> m = lustre.Brdf("cook_torrance", alpha=0.2)
    >>> wi = wo = np.array([[0.0, 0.0, 1.0]], np.float32)
    >>> m.eval(wi, wo).shape
    (1, 3)
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple, Union

import numpy as np

from . import _lustre
from ._lustre import Scene, examples

__version__ = _lustre.__version__

__all__ = [
    "Brdf",
    "Scene",
    "Image",
    "Model",
    "Param",
    "FitReport",
    "FittedParam",
    "Measurements",
    "models",
    "examples",
    "load_scene",
    "render",
    "gonio",
    "fit",
    "compare",
]


# ----------------------------------------------------------------------------- schema


@dataclass(frozen=True)
class Param:
    """One parameter of a model, as its schema declares it."""

    name: str
    kind: str  # float | color | bool | choice | text | file
    default: Any
    unit: str
    doc: str
    min: Optional[float] = None
    max: Optional[float] = None
    choices: Tuple[str, ...] = ()

    def describe(self) -> str:
        if self.kind in ("float", "color"):
            rng = f"[{self.min:g}, {self.max:g}]"
            if self.kind == "color":
                rng = "rgb in " + rng
        elif self.kind == "choice":
            rng = " | ".join(self.choices)
        else:
            rng = self.kind
        unit = f" {self.unit}" if self.unit else ""
        return f"{self.name}: {rng}{unit}, default {self.default!r}. {self.doc}"


@dataclass(frozen=True)
class Model:
    """A reflection model of the registry: its key, paper and parameters."""

    key: str
    title: str
    citation: str
    summary: str
    params: Tuple[Param, ...]

    def param(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(f"model '{self.key}' has no parameter '{name}'")

    def doc(self) -> str:
        lines = [f"{self.key} — {self.title}", "", self.summary, self.citation, "", "Parameters:"]
        lines += ["  " + p.describe() for p in self.params]
        return "\n".join(lines)


def _model(d: Dict[str, Any]) -> Model:
    params = tuple(
        Param(
            name=p["name"],
            kind=p["kind"],
            default=tuple(p["default"]) if isinstance(p["default"], list) else p["default"],
            unit=p["unit"],
            doc=p["doc"],
            min=p["min"],
            max=p["max"],
            choices=tuple(p["choices"]),
        )
        for p in d["params"]
    )
    return Model(d["key"], d["title"], d["citation"], d["summary"], params)


_MODELS: Tuple[Model, ...] = tuple(_model(d) for d in _lustre.models())


def models() -> List[Model]:
    """Every reflection model with its parameter schema, in the registry's order."""
    return list(_MODELS)


# ----------------------------------------------------------------------------- BRDFs


def _dirs(name: str, a: Any) -> np.ndarray:
    a = np.ascontiguousarray(a, dtype=np.float32)
    if a.ndim == 1 and a.shape[0] == 3:
        a = a[None, :]
    if a.ndim != 2 or a.shape[1] != 3:
        raise ValueError(f"{name}: expected an (N, 3) array of directions, got shape {a.shape}")
    return a


def _wavelengths(w: Any) -> Optional[List[float]]:
    if w is None:
        return None
    return [float(x) for x in np.atleast_1d(np.asarray(w, dtype=np.float32))]


class Brdf:
    """A registry model built from keyword parameters checked against its schema.

    All methods take (N, 3) arrays and work on every row at once, in Rust, with the GIL
    released. ``wavelengths`` (nm) evaluates in spectral mode at those wavelengths (one
    output column each) instead of RGB; ``convention="classic"`` multiplies f_r by pi
    (the lecture's reflectance factor), ``"radiometric"`` gives f_r in 1/sr.
    """

    def __init__(self, model: str, **params: Any) -> None:
        self._native = _lustre.Brdf(model, **params)
        self.params = dict(params)

    @property
    def model(self) -> str:
        return self._native.model

    @property
    def warnings(self) -> List[str]:
        return list(self._native.warnings)

    @property
    def schema(self) -> Model:
        return next(m for m in _MODELS if m.key == self.model)

    def __repr__(self) -> str:
        return repr(self._native)

    def eval(self, wi, wo, wavelengths=None, convention: str = "radiometric") -> np.ndarray:
        """f_r(wo, wi) per row: (N, 3) RGB, or (N, len(wavelengths))."""
        return self._native.eval(_dirs("wi", wi), _dirs("wo", wo), _wavelengths(wavelengths), convention)

    def pdf(self, wi, wo) -> np.ndarray:
        """The density per solid angle with which ``sample(wo, u)`` draws wi: (N,)."""
        return self._native.pdf(_dirs("wi", wi), _dirs("wo", wo))

    def sample(self, wo, u, wavelengths=None, convention: str = "radiometric"):
        """Draw wi per row given the viewer direction wo and uniform numbers u (N, 2).

        Returns ``(wi, f, pdf, is_delta, valid)``; rows with ``valid`` False drew nothing.
        """
        u = np.ascontiguousarray(u, dtype=np.float32)
        return self._native.sample(_dirs("wo", wo), u, _wavelengths(wavelengths), convention)

    def albedo(self, wo, wavelengths=None) -> np.ndarray:
        """Directional albedo per row of wo: (N, 3) or (N, len(wavelengths))."""
        return self._native.albedo(_dirs("wo", wo), _wavelengths(wavelengths))


Brdf.__doc__ = (Brdf.__doc__ or "") + "\n\nModels:\n\n" + "\n\n".join(m.doc() for m in _MODELS)


# ----------------------------------------------------------------------------- images


class Image(np.ndarray):
    """An (H, W, 3) float32 linear image that shows itself in Jupyter.

    ``window`` is where it sits in the whole frame, ``[x0, y0, x1, y1]``; ``exposure`` and
    ``tonemap`` are the display settings its PNG uses (the scene's, or the render's).
    """

    window: Tuple[int, int, int, int]
    exposure: float
    tonemap: str

    def __new__(cls, array, window=None, exposure: float = 0.0, tonemap: str = "clamp"):
        obj = np.asarray(array, dtype=np.float32).view(cls)
        h, w = obj.shape[:2]
        obj.window = tuple(window) if window is not None else (0, 0, w, h)
        obj.exposure = exposure
        obj.tonemap = tonemap
        return obj

    def __array_finalize__(self, obj):
        if obj is None:
            return
        self.window = getattr(obj, "window", (0, 0, 0, 0))
        self.exposure = getattr(obj, "exposure", 0.0)
        self.tonemap = getattr(obj, "tonemap", "clamp")

    def to_png(self, exposure: Optional[float] = None, tonemap: Optional[str] = None) -> bytes:
        """The bytes of the PNG file ``lustre render -o x.png`` writes for this image."""
        return _lustre.encode_png(
            np.ascontiguousarray(self, dtype=np.float32),
            self.exposure if exposure is None else exposure,
            self.tonemap if tonemap is None else tonemap,
        )

    def _repr_png_(self) -> bytes:
        return self.to_png()


# ----------------------------------------------------------------------------- scenes

SceneLike = Union[Scene, str, "os.PathLike[str]", Dict[str, Any]]


def load_scene(scene: SceneLike, base_dir: Optional[str] = None) -> Scene:
    """A Scene from a Scene, a dict, a path to a .toml file, TOML text, or ``example:NAME``."""
    if isinstance(scene, Scene):
        return scene
    if isinstance(scene, dict):
        return Scene.from_dict(scene, base_dir)
    if isinstance(scene, os.PathLike):
        return Scene.from_file(os.fspath(scene))
    if isinstance(scene, str):
        if scene.startswith("example:"):
            return Scene.example(scene[len("example:"):])
        if "\n" not in scene and (scene.endswith(".toml") or os.path.exists(scene)):
            return Scene.from_file(scene)
        return Scene.from_toml(scene, base_dir)
    raise TypeError(f"scene: expected a Scene, dict, path or TOML text, got {type(scene).__name__}")


def render(
    scene: SceneLike,
    *,
    renderer: Optional[str] = None,
    spp: Optional[int] = None,
    seed: Optional[int] = None,
    crop: Optional[Sequence[int]] = None,
    width: Optional[int] = None,
    height: Optional[int] = None,
    max_depth: Optional[int] = None,
    progress: Optional[Callable[[float], Any]] = None,
    threads: Optional[int] = None,
    **settings: Any,
) -> Image:
    """Render a scene through the CLI's render path; returns an (H, W, 3) float32 Image.

    Keywords replace the scene's settings as the CLI's flags do (``renderer`` raster, direct
    or path; ``shading``, ``interpolation``, ``convention``, ``color``, ``exposure``,
    ``tonemap``, ``msaa``, ``cull``, ``shadows``, ``sample_shading``; the tracers'
    ``sampler``, sobol or independent, ``pixel_filter``, splat or importance, and
    ``trace_schedule``, batch or wavefront, and ``sample_clamp``, the largest RGB component
    one sample may carry). ``crop`` renders the
    half-open window ``[x0, y0, x1, y1]`` only and returns that window. ``progress`` is
    called on the calling thread with the finished fraction; Ctrl-C stops the render and
    raises KeyboardInterrupt.
    """
    native = load_scene(scene)
    array, window, exposure, tonemap = _lustre.render(
        native,
        renderer=renderer,
        spp=spp,
        seed=seed,
        crop=None if crop is None else [int(c) for c in crop],
        width=width,
        height=height,
        max_depth=max_depth,
        progress=progress,
        threads=threads,
        **settings,
    )
    return Image(array, window, exposure, tonemap)


# ----------------------------------------------------------------------------- laboratory


@dataclass
class Measurements:
    """Gonioreflectometer samples: angles in radians, ``value`` f_r per channel (N, 3)."""

    theta_i: np.ndarray
    phi_i: np.ndarray
    theta_o: np.ndarray
    phi_o: np.ndarray
    value: np.ndarray
    #: (theta_i, phi_i, [r, g, b]) integrated reflectance per source position (gonio only).
    reflectance: List[Tuple[float, float, List[float]]] = field(default_factory=list)

    def __len__(self) -> int:
        return len(self.theta_i)

    def arrays(self) -> Dict[str, np.ndarray]:
        return {k: getattr(self, k) for k in ("theta_i", "phi_i", "theta_o", "phi_o", "value")}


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
    """A fit's outcome: the complete parameter set and its errors under each metric."""

    model: str
    params: Dict[str, Any]
    fitted: Tuple[FittedParam, ...]
    metric: str
    error: float
    errors: Dict[str, float]
    samples: int
    evaluations: int
    descents: int

    def brdf(self) -> Brdf:
        """The fitted model, ready to evaluate."""
        return Brdf(self.model, **self.params)


def _report(d: Dict[str, Any]) -> FitReport:
    fitted = tuple(FittedParam(**f) for f in d.pop("fitted"))
    return FitReport(fitted=fitted, **d)


def gonio(
    model: Union[str, Brdf],
    *,
    theta_i_deg: Optional[Sequence[float]] = None,
    phi_i_deg: Optional[Sequence[float]] = None,
    theta_o_steps: int = 45,
    phi_o_steps: int = 90,
    noise: float = 0.0,
    seed: int = 0,
    **params: Any,
) -> Measurements:
    """Measure a model on the virtual gonioreflectometer (``lustre gonio``)."""
    if isinstance(model, Brdf):
        params = {**model.params, **params}
        model = model.model
    d = _lustre.gonio(
        model,
        params,
        theta_i_deg=None if theta_i_deg is None else [float(t) for t in theta_i_deg],
        phi_i_deg=None if phi_i_deg is None else [float(p) for p in phi_i_deg],
        theta_o_steps=theta_o_steps,
        phi_o_steps=phi_o_steps,
        noise=noise,
        seed=seed,
    )
    return Measurements(**d)


def _data(data: Any) -> Any:
    if isinstance(data, Measurements):
        return {k: np.ascontiguousarray(v, dtype=np.float64) for k, v in data.arrays().items()}
    if isinstance(data, os.PathLike):
        return os.fspath(data)
    return data


def fit(data: Union[Measurements, str], model: str, *, fixed: Optional[Dict[str, Any]] = None, **options: Any) -> FitReport:
    """Fit a model's parameters to data (``lustre fit``). ``fixed`` holds parameters at
    values; options: free, metric, per_channel, restarts, max_iterations, max_theta_deg."""
    return _report(_lustre.fit(_data(data), model, fixed=fixed, **options))


def compare(
    data: Union[Measurements, str], models: Sequence[str], **options: Any
) -> Tuple[List[FitReport], List[Tuple[str, str]]]:
    """Fit several models (keys or ``key:param=value`` specs) and rank them, best first
    (``lustre compare``). Returns (reports, failures)."""
    reports, failed = _lustre.compare(_data(data), list(models), **options)
    return [_report(r) for r in reports], failed
