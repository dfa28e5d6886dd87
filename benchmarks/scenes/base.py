"""What a scene is: typed parameters and presets, the geometry they build, the
reference depth and length that set c0 and dp, the run length, and the metrics that
apply to it (and only those).

`resolve(...)` turns CLI input (scene name, preset, ``--set`` pairs, resolution or dp,
end time) into a `RunSpec`, raising `SceneError` for any bad value before anything is
compiled or meshed.
"""
from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.metrics import Metric
from benchmarks.scenes.params import Param, SceneError, fail, resolve_params
from geometry.model import SceneGeometry

RESOLUTIONS = ("ci", "coarse", "medium", "fine")
SOLVERS = ("sph", "openfoam")
G = 9.81


@dataclass(frozen=True)
class Series:
    """A probe series as read back from disk: times [s] and columns by name."""

    t: np.ndarray
    columns: dict[str, np.ndarray]

    def profile(self, name: str) -> np.ndarray:
        """(n_times, n_stations) array of the DepthProfile ``name`` (columns name:0, name:1, ...)."""
        keys = sorted((k for k in self.columns if k.startswith(name + ":")),
                      key=lambda k: int(k.rsplit(":", 1)[1]))
        if not keys:
            raise KeyError(f"no depth profile {name!r} in the series")
        return np.stack([self.columns[k] for k in keys], axis=1)


class Scene(ABC):
    """A benchmark scene. Subclasses declare `name`, `description`, `params`, `presets`
    and `cells` (resolution -> number of particle spacings across `reference_length`)."""

    name: str
    description: str
    params: tuple[Param, ...]
    presets: dict[str, dict[str, Any]]
    default_preset: str
    cells: dict[str, int]

    def check(self, p: dict[str, Any]) -> None:
        """Cross-field rules (e.g. a column lower than the tank); SceneError if broken."""

    @abstractmethod
    def reference_depth(self, p: dict[str, Any]) -> float:
        """The scene's depth scale H [m] (largest water depth)."""

    def reference_velocity(self, p: dict[str, Any]) -> float:
        """U of c0 = c0_coefficient U [m/s]: the largest velocity expected; sqrt(g H) here."""
        return math.sqrt(G * self.reference_depth(p))

    def reference_discharge(self, p: dict[str, Any]) -> float | None:
        """The through-flow per unit width q [m2/s] (the SPH option ``diffusion_number``
        bounds the density diffusion by it); None: the scene has none (a dam break)."""
        return None

    def reference_length(self, p: dict[str, Any]) -> float:
        """The length a resolution divides: dp = reference_length / cells[resolution]."""
        return self.reference_depth(p)

    def resolution_dp(self, p: dict[str, Any], resolution: str) -> float:
        """The spacing [m] a named resolution gives: reference_length / cells[resolution]."""
        return self.reference_length(p) / self.cells[resolution]

    def solver_defaults(self, solver: str, p: dict[str, Any]) -> dict[str, Any]:
        """The scene's own defaults for the solver's --set parameters, given the scene's
        parameters p (e.g. a jump's SPS viscosity); --set still overrides them."""
        return {}

    def mesh_bands(self, p: dict[str, Any]) -> tuple[float | None, float | None]:
        """Levels [m] that split a structured OpenFOAM mesh into vertical bands: (jet_top,
        water_top) -- below jet_top a thin supercritical jet, above water_top only air
        (and the splash). None: no such band (the mesh is uniform there). The cells' heights
        in the bands are the solver options ``jet_cell_factor`` and ``air_cell_factor``
        times the cell size."""
        return None, None

    def has_control(self, p: dict[str, Any]) -> bool:
        """Whether these parameters run a boundary control (`control`); known before the
        geometry is built, so the solver options it rules out fail first."""
        return False

    def control(self, p: dict[str, Any], geometry: SceneGeometry):
        """A boundary control both solvers run (`geometry.control`), or None (default):
        e.g. the jump's tailwater moved to place its toe (`benchmarks.toe_control`)."""
        return None

    @abstractmethod
    def build_geometry(self, p: dict[str, Any], out_dir: Path | None) -> SceneGeometry:
        ...

    @abstractmethod
    def end_time(self, p: dict[str, Any]) -> float:
        ...

    @abstractmethod
    def output_interval(self, p: dict[str, Any]) -> float:
        ...

    @abstractmethod
    def metrics(self, p: dict[str, Any], series: Series, dp: float) -> dict[str, Metric]:
        """The metrics that apply to this scene and these parameters."""

    def describe(self) -> dict:
        return {"name": self.name, "description": self.description,
                "presets": self.presets, "default_preset": self.default_preset,
                "resolutions": {r: f"{n} spacings across the reference length" for r, n in self.cells.items()},
                "parameters": [p.describe() for p in self.params]}


@dataclass(frozen=True)
class RunSpec:
    """A fully resolved run: every value checked."""

    scene: Scene
    solver: str
    preset: str
    params: dict[str, Any]  # the scene's parameters
    solver_options: dict[str, Any]  # the solver's --set parameters
    resolution: str
    dp: float
    end_time: float
    output_interval: float
    overrides: dict[str, Any] = field(default_factory=dict)

    def record(self) -> dict:
        return {"scene": self.scene.name, "solver": self.solver, "preset": self.preset,
                "resolution": self.resolution, "dp": self.dp, "end_time": self.end_time,
                "output_interval": self.output_interval, "scene_parameters": self.params,
                "solver_parameters": self.solver_options, "overrides": self.overrides}


def parse_sets(pairs: list[str] | tuple[str, ...]) -> dict[str, str]:
    """``["k=v", ...]`` -> {k: v}; SceneError on a pair without '='."""
    out: dict[str, str] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key.strip():
            fail("--set", pair, "KEY=VALUE")
        out[key.strip()] = value.strip()
    return out


def resolve(scene: Scene, *, solver: str, solver_params: tuple[Param, ...], preset: str | None,
            sets: dict[str, str], resolution: str, dp: float | None,
            end_time: float | None) -> RunSpec:
    if solver not in SOLVERS:
        fail("--solver", solver, "one of " + ", ".join(SOLVERS))
    preset = scene.default_preset if preset is None else preset
    if preset not in scene.presets:
        fail("--preset", preset, f"one of {', '.join(scene.presets)} for scene {scene.name!r}")
    if resolution not in RESOLUTIONS:
        fail("--resolution", resolution, "one of " + ", ".join(RESOLUTIONS))
    own = {p.name for p in scene.params}
    solver_names = {p.name for p in solver_params}
    for key, value in sets.items():
        if key not in own and key not in solver_names:
            fail("--set " + key, value, f"a parameter of scene {scene.name!r} or of solver "
                 f"{solver!r}: {', '.join(sorted(own | solver_names))}")
    scene_sets = {k: v for k, v in sets.items() if k in own}
    params = resolve_params(scene.params, scene.presets[preset], scene_sets, scene.name)
    scene.check(params)
    options = resolve_params(solver_params, scene.solver_defaults(solver, params),
                             {k: v for k, v in sets.items() if k in solver_names},
                             solver)
    if dp is None:
        dp = scene.resolution_dp(params, resolution)
    elif not (isinstance(dp, (int, float)) and np.isfinite(dp) and dp > 0):
        fail("--dp", dp, "a finite number > 0 [m]")
    elif dp > 0.25 * scene.reference_depth(params):
        fail("--dp", dp, f"<= a quarter of the reference depth {scene.reference_depth(params):g} m")
    t_end = scene.end_time(params) if end_time is None else end_time
    if not (np.isfinite(t_end) and t_end > 0):
        fail("--end-time", end_time, "a finite time > 0 [s]")
    interval = min(scene.output_interval(params), t_end)
    return RunSpec(scene=scene, solver=solver, preset=preset, params=params,
                   solver_options=options, resolution=resolution, dp=float(dp),
                   end_time=float(t_end), output_interval=float(interval), overrides=dict(sets))
