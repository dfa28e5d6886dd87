"""Inlet and outlet buffer zones (Federico et al. 2012; Tafuni et al. 2018), 2D.

Inlet (a straight segment p0-p1 of an INLET boundary, unit normal n into the fluid,
tangent t, length L): buffer particles fill the band of `layers` lattice rows behind the
segment (the same lattice as the fluid, so spacing is continuous), each with the
prescribed velocity U n and the hydrostatic density of a free surface at z_s,

    rho = rho0 (1 + rho0 g max(z_s - z, 0) / B)^(1/gamma),     m = rho dp^2.

They move with that velocity and take no forces, but count as fluid neighbours (they
give the fluid near the inlet full kernel support and the prescribed state). When one
crosses the segment, (x - p0) . n >= 0, it becomes fluid, and a new buffer particle is
placed one band depth upstream, x - layers dp n, with the same state: the inflow is
U n over the segment, mass flux rho U L per unit width.

Outlet (segment q0-q1 of an OUTLET boundary, unit normal m out of the fluid): a fluid
particle that crosses it, (x - q0) . m > 0, becomes an outlet particle. Outlet particles
take the velocity interpolated (Shepard) from their fluid neighbours -- zero gradient
across the outlet -- and either the hydrostatic density of a prescribed level z_out
(the tailwater) or the Shepard-interpolated fluid density when no level is given. They
move with that velocity and are removed once a band depth (layers dp) past the segment.

Storage: particles are appended after the active ones and removed by moving them out of
the grid (they sort past the active range at the next neighbour update). When the arrays
are full, the pass stops adding and reports it; the caller grows the arrays (amortised
doubling) between calls, so the full state is never copied per step.

Counters (``ob_count``, int64): 0 inlet -> fluid, 1 fluid -> outlet, 2 removed,
3 buffer particles created; ``ob_mass`` (float64): 0 mass in, 1 mass out.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numba
import numpy as np

from sph.config import SolverConfig
from sph.kernels import make_kernel
from sph.neighbours import Grid, make_neighbour_functions

FLUID, INLET, OUTLET = 0, 3, 4
FAR = 1.0e30  # a removed particle is moved here: outside every grid
NO_LEVEL = -1.0e30

# columns of the inlet / outlet spec arrays
P0X, P0Z, NX, NZ, TX, TZ, LENGTH, DEPTH, SPEED, SURFACE = range(10)


class OpenBoundaryError(ValueError):
    """An inlet or outlet specification that cannot be built (names the field and value)."""


@dataclass(frozen=True)
class Inlet:
    """Prescribed inflow through the straight segment p0-p1: normal speed [m/s] into the
    fluid and the free-surface height [m] that sets the hydrostatic density."""

    p0: tuple[float, float]
    p1: tuple[float, float]
    speed: float
    surface: float


@dataclass(frozen=True)
class Outlet:
    """Outflow through the straight segment q0-q1; `level` [m] prescribes the hydrostatic
    pressure of a tailwater at that height, None extrapolates the fluid's state."""

    p0: tuple[float, float]
    p1: tuple[float, float]
    level: float | None = None


def _frame(p0, p1, inside, name: str):
    p0 = np.asarray(p0, float)
    p1 = np.asarray(p1, float)
    d = p1 - p0
    length = float(np.hypot(*d))
    if not length > 0.0:
        raise OpenBoundaryError(f"{name}={p0.tolist()}-{p1.tolist()} is not allowed: "
                                "a segment of non-zero length")
    t = d / length
    n = np.array([-t[1], t[0]])  # left normal: the geometry keeps the fluid on the left
    if inside is not None and not inside(p0 + 0.5 * d + 1e-6 * length * n):
        n = -n
    return p0, t, n, length


def spec_arrays(inlets, outlets, dp: float, layers: int, inside=None):
    """Float arrays (k, 10) of the inlet and the outlet specs for the compiled pass.

    `inside(point) -> bool` tells the fluid side; inlet normals point into it, outlet
    normals out of it.
    """
    inl = np.zeros((len(inlets), 10))
    for k, b in enumerate(inlets):
        if not (math.isfinite(b.speed) and b.speed > 0.0):
            raise OpenBoundaryError(f"inlet speed={b.speed!r} is not allowed: a finite number > 0")
        p0, t, n, length = _frame(b.p0, b.p1, inside, "inlet")
        inl[k] = [p0[0], p0[1], n[0], n[1], t[0], t[1], length, layers * dp, b.speed, b.surface]
    out = np.zeros((len(outlets), 10))
    for k, b in enumerate(outlets):
        p0, t, n, length = _frame(b.p0, b.p1, inside, "outlet")
        level = NO_LEVEL if b.level is None else float(b.level)
        out[k] = [p0[0], p0[1], -n[0], -n[1], t[0], t[1], length, layers * dp, 0.0, level]
    return inl, out


def hydrostatic_rho(config: SolverConfig, depth):
    """rho0 (1 + rho0 g depth / B)^(1/gamma), depth clamped at >= 0."""
    d = np.maximum(np.asarray(depth, float), 0.0)
    return config.rho0 * (1.0 + config.rho0 * config.gravity * d / config.tait_b) ** (1.0 / config.gamma)


def buffer_particles(config: SolverConfig, inlet_spec: np.ndarray, origin, dp: float):
    """Initial inlet buffers on the fluid lattice: (pos (2, k), vel (2, k), rho (k,))."""
    pos, vel, rho = [np.zeros((2, 0))], [np.zeros((2, 0))], [np.zeros(0)]
    x_ref, z_ref = origin
    for s in inlet_spec:
        p0 = s[[P0X, P0Z]]
        n = s[[NX, NZ]]
        t = s[[TX, TZ]]
        corners = np.array([p0, p0 + s[LENGTH] * t, p0 - s[DEPTH] * n, p0 + s[LENGTH] * t - s[DEPTH] * n])
        lo, hi = corners.min(axis=0), corners.max(axis=0)
        i = np.arange(math.floor((lo[0] - x_ref) / dp) - 1, math.ceil((hi[0] - x_ref) / dp) + 1)
        k = np.arange(math.floor((lo[1] - z_ref) / dp) - 1, math.ceil((hi[1] - z_ref) / dp) + 1)
        x, z = np.meshgrid(x_ref + (i + 0.5) * dp, z_ref + (k + 0.5) * dp, indexing="ij")
        x, z = x.ravel(), z.ravel()
        rel = np.stack([x - p0[0], z - p0[1]])
        along = t @ rel
        behind = -(n @ rel)
        keep = (along >= 0.0) & (along < s[LENGTH]) & (behind > 0.0) & (behind <= s[DEPTH] + 1e-9 * dp)
        p = np.stack([x[keep], z[keep]])
        pos.append(p)
        vel.append(np.repeat((s[SPEED] * n)[:, None], p.shape[1], axis=1))
        rho.append(hydrostatic_rho(config, s[SURFACE] - p[1]))
    return np.concatenate(pos, axis=1), np.concatenate(vel, axis=1), np.concatenate(rho)


@lru_cache(maxsize=None)
def make_open_boundaries(config: SolverConfig, grid: Grid):
    """(outlet_state, open_pass) njit functions for this configuration and grid.

    outlet_state(n, pos, vel, rho, kind, cell, start, outlets): Shepard velocity (and,
        without a level, density) of outlet particles from their fluid neighbours;
        hydrostatic density with a level. Run after the neighbour update.
    open_pass(n, pos, vel, rho, mass, kind, body, fluid, vel_m1, rho_m1, tau, inlets,
        outlets, ob_count, ob_mass) -> (n, full): conversions, recycling and removal at
        the end of a step; `full` when the arrays had no room for a new buffer particle.
    """
    w_kernel, _ = make_kernel(config.kernel, config.dim, config.h)
    ncx = grid.shape[0]
    nparts = 2 if grid.period_x > 0.0 else 1
    row_part = make_neighbour_functions(grid)[2]
    rho0 = config.rho0
    g_b = config.rho0 * config.gravity / config.tait_b
    inv_gamma = 1.0 / config.gamma
    verlet = config.integrator.value == "verlet"
    sps_on = config.sps

    @numba.njit(parallel=True, fastmath=True, boundscheck=False)
    def outlet_state(n, pos, vel, rho, kind, cell, start, outlets):
        x = pos[0]
        z = pos[1]
        for i in numba.prange(n):
            if kind[i] != OUTLET:
                continue
            c = cell[i]
            ix = c % ncx
            wsum = 0.0
            ux = 0.0
            uz = 0.0
            rs = 0.0
            for r in range(3):
                base = c + (r - 1) * ncx
                for part in range(nparts):
                    lo, hi, sh = row_part(start, base, ix, part)
                    for jj in range(lo, hi):
                        j = np.uint64(jj)
                        if kind[j] != FLUID:
                            continue
                        dx = x[i] - (x[j] + sh)
                        dz = z[i] - z[j]
                        w = w_kernel(dx * dx + dz * dz)
                        wsum += w
                        ux += vel[0, j] * w
                        uz += vel[1, j] * w
                        rs += rho[j] * w
            # the outlet this particle belongs to: the nearest segment line
            best = 0
            dbest = 1.0e300
            for k in range(outlets.shape[0]):
                d = abs((x[i] - outlets[k, P0X]) * outlets[k, NX] + (z[i] - outlets[k, P0Z]) * outlets[k, NZ])
                if d < dbest:
                    dbest = d
                    best = k
            level = outlets[best, SURFACE]
            if wsum > 0.0:
                vel[0, i] = ux / wsum
                vel[1, i] = uz / wsum
                if level == NO_LEVEL:
                    rho[i] = rs / wsum
            if level != NO_LEVEL:
                rho[i] = rho0 * (1.0 + g_b * max(level - z[i], 0.0)) ** inv_gamma

    @numba.njit
    def open_pass(n, pos, vel, rho, mass, kind, body, fluid, vel_m1, rho_m1, tau,
                  inlets, outlets, ob_count, ob_mass):
        capacity = pos.shape[1]
        full = False
        m = n
        for i in range(n):
            k = kind[i]
            if k == INLET:
                for b in range(inlets.shape[0]):
                    rx = pos[0, i] - inlets[b, P0X]
                    rz = pos[1, i] - inlets[b, P0Z]
                    along = rx * inlets[b, TX] + rz * inlets[b, TZ]
                    normal = rx * inlets[b, NX] + rz * inlets[b, NZ]
                    if normal < 0.0 or along < -0.5 * inlets[b, LENGTH] or along > 1.5 * inlets[b, LENGTH]:
                        continue
                    if m >= capacity:
                        full = True
                        break
                    # the new buffer particle one band depth upstream, same state
                    depth = inlets[b, DEPTH]
                    pos[0, m] = pos[0, i] - depth * inlets[b, NX]
                    pos[1, m] = pos[1, i] - depth * inlets[b, NZ]
                    vel[0, m] = vel[0, i]
                    vel[1, m] = vel[1, i]
                    rho[m] = rho[i]
                    mass[m] = mass[i]
                    kind[m] = INLET
                    body[m] = -1
                    fluid[m] = 1.0
                    if verlet:
                        vel_m1[0, m] = vel[0, i]
                        vel_m1[1, m] = vel[1, i]
                        rho_m1[m] = rho[i]
                    if sps_on:
                        for d in range(3):
                            tau[d, m] = 0.0
                    m += 1
                    kind[i] = FLUID
                    ob_count[0] += 1
                    ob_count[3] += 1
                    ob_mass[0] += mass[i]
                    break
            elif k == FLUID or k == OUTLET:
                for b in range(outlets.shape[0]):
                    rx = pos[0, i] - outlets[b, P0X]
                    rz = pos[1, i] - outlets[b, P0Z]
                    along = rx * outlets[b, TX] + rz * outlets[b, TZ]
                    normal = rx * outlets[b, NX] + rz * outlets[b, NZ]
                    if normal <= 0.0 or along < -outlets[b, DEPTH] or along > outlets[b, LENGTH] + outlets[b, DEPTH]:
                        continue
                    if k == FLUID:
                        kind[i] = OUTLET
                        ob_count[1] += 1
                        ob_mass[1] += mass[i]
                    if normal > outlets[b, DEPTH]:
                        pos[0, i] = FAR
                        pos[1, i] = FAR
                        ob_count[2] += 1
                    break
            if full:
                break
        return m, full

    return outlet_state, open_pass
