"""Particle kinds and the structure-of-arrays particle state.

`ParticleKind` is the IntEnum written to VTK as point array ``kind``:
fluid 0, fixed wall 1, moving wall 2, inlet 3, outlet 4. The ``fluid`` array (1.0 for
fluid and buffer particles, 0.0 for walls) is the pair factor of the interaction loop.

Real arrays are float64, or float32 with ``config.float32`` (the compiled step then
specialises on float32 arrays; time and dt stay float64 scalars).
`allocate_state(config, grid, ...)` allocates exactly the arrays the configuration needs:
the symplectic scheme's saved stage, or Verlet's previous step; SPS stress and velocity
gradient only with SPS; the XSPH sum only with XSPH. Absent arrays are zero-length
placeholders (so the compiled functions keep one signature) and are listed nowhere in
``state.arrays``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from geometry.particles import ParticleKind
from sph.config import Integrator, SolverConfig
from sph.neighbours import Grid
from sph.sps import sps_rows


__all__ = ["ParticleKind", "ParticleState", "allocate_state"]


# Arrays reordered with the particles every step (they carry state across steps).
CARRIED = ("pos", "vel", "rho", "mass", "kind", "body", "fluid", "vel_m1", "rho_m1", "tau")


@dataclass
class ParticleState:
    """Arrays of one run. ``n`` active particles come first (sorted by cell)."""

    n: int
    arrays: dict[str, np.ndarray]

    def __getitem__(self, name: str) -> np.ndarray:
        if name in self.arrays:
            return self.arrays[name]
        if name in _EMPTY:
            return _EMPTY[name]
        return _EMPTY_1D if name in ONE_D else _EMPTY_ROWS

    @property
    def nbytes(self) -> int:
        return sum(a.nbytes for a in self.arrays.values())


def allocate_state(config: SolverConfig, grid: Grid, pos: np.ndarray, kind: np.ndarray,
                   body: np.ndarray, rho: np.ndarray, capacity: int | None = None,
                   vel: np.ndarray | None = None) -> ParticleState:
    """State for particles at `pos` (dim, N) of `kind`, `body`, initial density `rho`
    (and velocity `vel`, zero by default), with room for `capacity` >= N particles (open
    boundaries add particles; `grow_state` enlarges it)."""
    dim, n = pos.shape
    cap = max(int(capacity or n), n)
    f8 = np.float32 if config.float32 else np.float64  # precision of every real array
    kind = np.asarray(kind)
    n_tau, n_grad = sps_rows(dim)

    def filled(values, dtype, rows=None):
        out = np.zeros((cap,) if rows is None else (rows, cap), dtype)
        out[..., :n] = values
        return out

    a: dict[str, np.ndarray] = {
        "pos": filled(pos, f8, dim),
        "vel": filled(0.0 if vel is None else vel, f8, dim),
        "rho": filled(rho, f8),
        # consistent start: m_i = rho_i dp^dim (fluid at its hydrostatic density fills its
        # lattice cell), walls m = rho0 dp^dim; a constant mass with a hydrostatic density
        # biases the settled pressure by ~ 2 (rho - rho0)/rho0 (measured: +2.6 % at c0 = 10 sqrt(gH))
        "mass": filled(np.where(is_fluid_like(kind), rho, config.rho0) * config.dp**dim, f8),
        "kind": filled(kind, np.int8),
        "body": filled(body, np.int16),
        "fluid": filled(is_fluid_like(kind), f8),
        "press": np.zeros(cap, f8),
        "p_rho2": np.zeros(cap, f8),
        "cs": np.zeros(cap, f8),
        "inv_rho": np.zeros(cap, f8),
        "ace": np.zeros((dim, cap), f8),
        "arho": np.zeros(cap, f8),
        "visc_bound": np.zeros(cap, f8),
        "cell": np.zeros(cap, np.int64),
        "order": np.zeros(cap, np.int64),
        "start": np.zeros(grid.ncells + 2, np.int64),
        # reorder scratch (sph.step permute): rows pos | vel | [vel_m1] | [tau] | [ace];
        # scalars rho | mass | fluid | rho_m1
        "scratch_rows": np.zeros((2 * dim + (0 if config.integrator is Integrator.SYMPLECTIC else dim)
                                  + (n_tau if config.sps else 0)
                                  + (dim if config.carries_acceleration else 0), cap), f8),
        "scratch_f8": np.zeros((4, cap), f8),
        "scratch_i8": np.zeros(cap, np.int8),
        "scratch_i16": np.zeros(cap, np.int16),
    }
    if config.integrator is Integrator.SYMPLECTIC:
        a["pos0"] = np.zeros((dim, cap), f8)
        a["vel0"] = np.zeros((dim, cap), f8)
        a["rho0"] = np.zeros(cap, f8)
    else:
        a["vel_m1"] = a["vel"].copy()
        a["rho_m1"] = a["rho"].copy()
    if config.sps:
        a["tau"] = np.zeros((n_tau, cap), f8)
        a["grad_v"] = np.zeros((n_grad, cap), f8)
    if config.xsph_eps > 0.0:
        a["xsph"] = np.zeros((dim, cap), f8)
    if config.density_gradient:
        a["grad_rho"] = np.zeros((dim, cap), f8)
    if config.shepard_every > 0:
        a["rho_filtered"] = np.zeros(cap, f8)
    if config.wall.value == "adami" and config.no_slip:
        a["wall_dv"] = np.zeros((dim, cap), f8)
    if config.open_boundaries:
        a["ob_count"] = np.zeros(4, np.int64)
        a["ob_budget"] = np.zeros(4, np.float64)  # mass in, out; energy in, out
    if config.count_sections:
        a["sections"] = np.zeros((config.count_sections, 3), np.float64)  # set by the run
        a["section_volume"] = np.zeros(config.count_sections, np.float64)
    return ParticleState(n=n, arrays=a)


def is_fluid_like(kind: np.ndarray) -> np.ndarray:
    """Fluid and open-boundary buffer particles: they carry water mass and act as fluid
    neighbours (walls do not)."""
    kind = np.asarray(kind)
    return (kind == ParticleKind.FLUID) | (kind == ParticleKind.INLET) | (kind == ParticleKind.OUTLET)


# Per-particle arrays: their last axis is the particle index (grown by `grow_state`).
_FIXED_SIZE = frozenset({"start", "inlets", "outlets", "ob_count", "ob_budget", "sections",
                         "section_volume"})


def grow_state(state: ParticleState, n: int, capacity: int) -> None:
    """Enlarge every per-particle array to `capacity`, keeping the first n particles."""
    for name, arr in list(state.arrays.items()):
        if name in _FIXED_SIZE or arr.shape[-1] >= capacity:
            continue
        new = np.zeros(arr.shape[:-1] + (capacity,), arr.dtype)
        new[..., :n] = arr[..., :n]
        state.arrays[name] = new


# Zero-length placeholders passed for arrays a configuration does not have.
ONE_D = frozenset({"rho0", "rho_m1", "rho_filtered", "ob_budget", "section_volume"})
_EMPTY_1D = np.zeros(0, np.float64)
_EMPTY_ROWS = np.zeros((4, 0), np.float64)
_EMPTY = {"inlets": np.zeros((0, 14)), "outlets": np.zeros((0, 14)), "ob_count": np.zeros(0, np.int64),
          "sections": np.zeros((0, 3))}
