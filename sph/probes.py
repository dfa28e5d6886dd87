"""SPH evaluation of the solver-neutral probes of `geometry.probes`.

* Depth gauge / depth profile: along the vertical line at x the kernel-interpolated
  fluid density rho_I(z) = sum_j m_j W(x - x_j, z - z_j) is sampled every dp/4 from one
  kernel support below the bed up. The depth is the water volume per unit length of
  the line, depth = int rho_I dz / rho0 (trapezoid rule): the same quantity as
  OpenFOAM's int alpha.water dz, so both solvers' depths mean one thing. It is the
  clear-water depth of the momentum balance: an air cavity under an overturning jet or
  in a roller, and spray above the surface, do not count as water. Every fluid
  particle's kernel integrates to its mass, so no wall correction is needed at the bed.
  (The half-mass surface, the highest z where rho_I = rho0/2 as in DualSPHysics's
  gauges, is `surface_height`; on the Lobovsky gauges H3/H4 it reads the splash after
  the wall impact as water: RMS 0.13 H and 0.36 H against 0.03-0.05 H for the
  volume depth, measured at ci resolution.)
* Pressure sensor: Shepard-normalised interpolation of the fluid pressure,
  P(x) = sum_j P_j V_j W / sum_j V_j W over fluid neighbours, V_j = m_j / rho_j;
  0 when no fluid is within the kernel support.
"""
from __future__ import annotations

from functools import lru_cache

import numba
import numpy as np

from geometry.probes import DepthGauge, DepthProfile, PressureSensor
from sph.config import SolverConfig
from sph.kernels import make_kernel
from sph.neighbours import Grid


@lru_cache(maxsize=None)
def make_point_interpolation(config: SolverConfig, grid: Grid):
    """njit interp(points (2, M), pos, mass, rho, press, fluid, cell, start) -> (3, M):
    rows: interpolated density sum m W, Shepard sum V W, and sum P V W (fluid only)."""
    w_kernel, _ = make_kernel(config.kernel, config.dim, config.h)
    ncx, ncz = grid.shape[0], grid.shape[1]
    x0, z0 = grid.origin[0], grid.origin[1]
    inv_cell = 1.0 / grid.cell
    period = grid.period_x

    @numba.njit(parallel=True, fastmath=True)
    def interp(points, pos, mass, rho, press, fluid, start):
        m = points.shape[1]
        out = np.zeros((3, m))
        for k in numba.prange(m):
            px = points[0, k]
            pz = points[1, k]
            ix = int(np.floor((px - x0) * inv_cell)) + 1
            iz = int(np.floor((pz - z0) * inv_cell)) + 1
            if ix < 1 or ix > ncx - 2 or iz < 1 or iz > ncz - 2:
                continue
            s_rho = 0.0
            s_v = 0.0
            s_p = 0.0
            for oz in range(-1, 2):
                for ox in range(-1, 2):
                    jx = ix + ox
                    sh = 0.0
                    if period > 0.0:
                        if jx == 0:
                            jx = ncx - 2
                            sh = -period
                        elif jx == ncx - 1:
                            jx = 1
                            sh = period
                    c = jx + ncx * (iz + oz)
                    for j in range(start[c], start[c + 1]):
                        dx = px - (pos[0, j] + sh)
                        dz = pz - pos[1, j]
                        w = w_kernel(dx * dx + dz * dz) * mass[j] * fluid[j]
                        v = w / rho[j]
                        s_rho += w
                        s_v += v
                        s_p += v * press[j]
            out[0, k] = s_rho
            out[1, k] = s_v
            out[2, k] = s_p
        return out

    return interp


def surface_height(z: np.ndarray, rho_i: np.ndarray, threshold: float) -> float:
    """Highest z where rho_i >= threshold, interpolated to the crossing; nan if dry."""
    wet = np.nonzero(rho_i >= threshold)[0]
    if wet.size == 0:
        return np.nan
    k = wet[-1]
    if k == z.size - 1:
        return float(z[-1])
    a, b = rho_i[k], rho_i[k + 1]
    frac = (a - threshold) / (a - b) if a != b else 0.0
    return float(z[k] + frac * (z[k + 1] - z[k]))


class ProbeSampler:
    """Builds the sample points of every probe once and evaluates them on a state."""

    def __init__(self, config: SolverConfig, grid: Grid, probes, z_limit: float):
        self.config = config
        self.interp = make_point_interpolation(config, grid)
        self.lines: list[tuple[str, float, float, np.ndarray]] = []  # column, x, z_bed, z
        self.sensors: list[tuple[str, float, float]] = []
        spacing = 0.25 * config.dp
        for probe in probes:
            if isinstance(probe, DepthGauge):
                stations = [(probe.name, probe.x)]
            elif isinstance(probe, DepthProfile):
                stations = [(f"{probe.name}:{i}", x) for i, x in enumerate(probe.stations())]
            elif isinstance(probe, PressureSensor):
                self.sensors.append((probe.name, probe.x, probe.z))
                continue
            else:
                continue
            top = min(probe.z_top, z_limit)
            z = np.arange(probe.z_bed - config.support, top + spacing, spacing)
            for name, x in stations:
                self.lines.append((name, x, probe.z_bed, z))
        pts = [np.stack([np.full(z.size, x), z]) for _, x, _, z in self.lines]
        pts += [np.array([[x], [z]]) for _, x, z in self.sensors]
        self.points = np.ascontiguousarray(np.concatenate(pts, axis=1)) if pts else np.zeros((2, 0))

    @property
    def names(self) -> list[str]:
        return [name for name, *_ in self.lines] + [name for name, *_ in self.sensors]

    def sample(self, state, n: int) -> dict[str, float]:
        """Depth [m] of every gauge/profile station and pressure [Pa] of every sensor."""
        if self.points.shape[1] == 0:
            return {}
        out = self.interp(self.points, state["pos"], state["mass"], state["rho"],
                          state["press"], state["fluid"], state["start"])
        values: dict[str, float] = {}
        k = 0
        rho0 = self.config.rho0
        for name, _x, _z_bed, z in self.lines:
            values[name] = float(np.trapezoid(out[0, k:k + z.size], z)) / rho0
            k += z.size
        for name, *_ in self.sensors:
            s_v, s_p = out[1, k], out[2, k]
            values[name] = float(s_p / s_v) if s_v > 0.0 else 0.0
            k += 1
        return values
