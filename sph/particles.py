"""Particle kinds and the structure-of-arrays particle state.

`ParticleKind` is the IntEnum written to VTK as point array ``kind``:
fluid 0, fixed wall 1, moving wall 2, inlet 3, outlet 4.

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
        return _EMPTY_1D if name in ONE_D else _EMPTY_ROWS

    @property
    def nbytes(self) -> int:
        return sum(a.nbytes for a in self.arrays.values())


def allocate_state(config: SolverConfig, grid: Grid, pos: np.ndarray, kind: np.ndarray,
                   body: np.ndarray, rho: np.ndarray) -> ParticleState:
    """State for particles at `pos` (dim, N) of `kind`, `body`, initial density `rho`."""
    dim, n = pos.shape
    f8 = np.float32 if config.float32 else np.float64  # precision of every real array
    a: dict[str, np.ndarray] = {
        "pos": np.ascontiguousarray(pos, dtype=f8).copy(),
        "vel": np.zeros((dim, n), f8),
        "rho": np.ascontiguousarray(rho, dtype=f8).copy(),
        # consistent start: m_i = rho_i dp^dim (fluid at its hydrostatic density fills its
        # lattice cell), walls m = rho0 dp^dim; a constant mass with a hydrostatic density
        # biases the settled pressure by ~ 2 (rho - rho0)/rho0 (measured: +2.6 % at c0 = 10 sqrt(gH))
        "mass": np.where(np.asarray(kind) == ParticleKind.FLUID, rho, config.rho0).astype(f8) * config.dp**dim,
        "kind": np.ascontiguousarray(kind, dtype=np.int8).copy(),
        "body": np.ascontiguousarray(body, dtype=np.int16).copy(),
        "fluid": (np.asarray(kind) == ParticleKind.FLUID).astype(f8),
        "press": np.zeros(n, f8),
        "p_rho2": np.zeros(n, f8),
        "cs": np.zeros(n, f8),
        "inv_rho": np.zeros(n, f8),
        "ace": np.zeros((dim, n), f8),
        "arho": np.zeros(n, f8),
        "visc_bound": np.zeros(n, f8),
        "cell": np.zeros(n, np.int64),
        "order": np.zeros(n, np.int64),
        "start": np.zeros(grid.ncells + 2, np.int64),
        # reorder scratch (sph.step permute): rows pos | vel | [vel_m1] | [tau];
        # scalars rho | mass | fluid | rho_m1
        "scratch_rows": np.zeros((2 * dim + (0 if config.integrator is Integrator.SYMPLECTIC else dim)
                                  + (3 if config.sps else 0), n), f8),
        "scratch_f8": np.zeros((4, n), f8),
        "scratch_i8": np.zeros(n, np.int8),
        "scratch_i16": np.zeros(n, np.int16),
    }
    if config.integrator is Integrator.SYMPLECTIC:
        a["pos0"] = np.zeros((dim, n), f8)
        a["vel0"] = np.zeros((dim, n), f8)
        a["rho0"] = np.zeros(n, f8)
    else:
        a["vel_m1"] = np.zeros((dim, n), f8)
        a["rho_m1"] = a["rho"].copy()
    if config.sps:
        a["tau"] = np.zeros((3, n), f8)
        a["grad_v"] = np.zeros((4, n), f8)
    if config.xsph_eps > 0.0:
        a["xsph"] = np.zeros((dim, n), f8)
    if config.shepard_every > 0:
        a["rho_filtered"] = np.zeros(n, f8)
    return ParticleState(n=n, arrays=a)


# Zero-length placeholders passed for arrays a configuration does not have.
ONE_D = frozenset({"rho0", "rho_m1", "rho_filtered"})
_EMPTY_1D = np.zeros(0, np.float64)
_EMPTY_ROWS = np.zeros((4, 0), np.float64)
