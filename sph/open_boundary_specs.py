"""Inlet and outlet specifications (`sph.open_boundaries`): the segments, their
frames, the float arrays the compiled passes read (one row per segment, columns below),
the initial buffers on the fluid lattice, the fixed-wall points under them, and the
inlets / outlets a scene geometry records. No compiled code here; the physics of each
column is in `sph.open_boundaries`."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from geometry.model import level_inlet_speed
from geometry.particles import lattice_points
from sph.config import SolverConfig

FLUID, INLET, OUTLET = 0, 3, 4
FAR = 1.0e30  # a removed particle is moved here: outside every grid
NO_LEVEL = -1.0e30

# columns of the inlet / outlet spec arrays (SPEED is updated in place for level inlets
# and held outlets, starting at MEAN)
# MEAN: the slow mean normal speed of the fluid at a level inlet / held outlet (Flather's
# external velocity, see `level_speeds`)
# MEAN_FIXED: 1 keeps MEAN at its given value (a held outlet whose flow is known)
P0X, P0Z, NX, NZ, TX, TZ, LENGTH, DEPTH, SPEED, SURFACE, LEVEL_MODE, BAND, MEAN, MEAN_FIXED = range(14)
N_COLUMNS = 14
RELAX_WAVE_TIMES = 40.0  # MEAN relaxes over this many sqrt(H / g) of the held depth H
LEVEL_WAVE_TIMES = 4.0  # a flow inlet's band level follows the measured one over this many
SPEED_FILTER_CROSSINGS = 8.0  # a level boundary's speed follows Flather's over this many band crossings of a long wave
HELD, FLOW = 1.0, 2.0  # LEVEL_MODE of a level inlet / held outlet, of a flow inlet (0: fixed)


class OpenBoundaryError(ValueError):
    """An inlet or outlet specification that cannot be built (names the field and value)."""


@dataclass(frozen=True)
class Inlet:
    """Inflow through the straight segment p0-p1: normal speed [m/s] into the fluid (None:
    a level inlet, the speed follows the fluid) and the free-surface height [m] that
    sets the hydrostatic density. `mean_speed`: for a level inlet, the first estimate of
    the mean inflow speed [m/s] (the design flow over the held depth; 0 if unknown), from
    which the measured mean takes over. `follow_level`: a flow inlet (a pump feeding a
    reservoir): the speed is prescribed and `surface` is only the initial level, which
    then follows the fluid's (module docstring)."""

    p0: tuple[float, float]
    p1: tuple[float, float]
    speed: float | None
    surface: float
    mean_speed: float = 0.0
    follow_level: bool = False


@dataclass(frozen=True)
class Outlet:
    """Outflow through the straight segment q0-q1; `level` [m] holds a tailwater column of
    that height (None: free outflow, the fluid's state extrapolated); `mean_speed` as for
    a level inlet; `mean_fixed`: the flow the outlet must pass is known (the inflow is
    prescribed), so Flather's external velocity stays at `mean_speed` = q / level
    instead of following the fluid."""

    p0: tuple[float, float]
    p1: tuple[float, float]
    level: float | None = None
    mean_speed: float = 0.0
    mean_fixed: bool = False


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


def spec_arrays(inlets, outlets, dp: float, layers: int, band: float, inside=None):
    """Float arrays (k, N_COLUMNS) of the inlet and the outlet specs for the compiled pass.

    `inside(point) -> bool` tells the fluid side; inlet normals point into it, outlet
    normals out of it. `band`: the depth downstream of a level inlet whose fluid sets
    its speed (one kernel support).
    """
    inl = np.zeros((len(inlets), N_COLUMNS))
    for k, b in enumerate(inlets):
        level = b.speed is None
        if not level and not (math.isfinite(b.speed) and b.speed > 0.0):
            raise OpenBoundaryError(f"inlet speed={b.speed!r} is not allowed: a finite number > 0 "
                                    "(or None for a level inlet)")
        if b.follow_level and level:
            raise OpenBoundaryError("inlet follow_level=True is not allowed with speed=None: a "
                                    "flow inlet prescribes its speed (a level inlet its level)")
        p0, t, n, length = _frame(b.p0, b.p1, inside, "inlet")
        mode = HELD if level else FLOW if b.follow_level else 0.0
        mean = _mean_speed(b.mean_speed, "inlet")  # a level inlet starts at its mean speed
        inl[k] = [p0[0], p0[1], n[0], n[1], t[0], t[1], length, layers * dp,
                  mean if level else b.speed, b.surface, mode, band, mean, 0.0]
    out = np.zeros((len(outlets), N_COLUMNS))
    for k, b in enumerate(outlets):
        p0, t, n, length = _frame(b.p0, b.p1, inside, "outlet")
        level = NO_LEVEL if b.level is None else float(b.level)
        mode = 0.0 if b.level is None else 1.0
        if b.mean_fixed and not (b.level is not None and b.mean_speed > 0.0):
            raise OpenBoundaryError(f"outlet mean_fixed=True is not allowed with level={b.level!r}, "
                                    f"mean_speed={b.mean_speed!r}: it needs a held level and the "
                                    "speed q / level > 0")
        mean = _mean_speed(b.mean_speed, "outlet")  # a held outlet starts at its mean speed
        out[k] = [p0[0], p0[1], -n[0], -n[1], t[0], t[1], length, layers * dp,
                  mean if mode else 0.0, level, mode, band, mean, 1.0 if b.mean_fixed else 0.0]
    return inl, out


def _mean_speed(v, name: str) -> float:
    if not (math.isfinite(v) and v >= 0.0):
        raise OpenBoundaryError(f"{name} mean_speed={v!r} is not allowed: a finite number >= 0")
    return float(v)


def hydrostatic_rho(config: SolverConfig, depth):
    """rho0 (1 + rho0 g depth / B)^(1/gamma), depth clamped at >= 0."""
    d = np.maximum(np.asarray(depth, float), 0.0)
    return config.rho0 * (1.0 + config.rho0 * config.gravity * d / config.tait_b) ** (1.0 / config.gamma)


def buffer_particles(config: SolverConfig, inlet_spec: np.ndarray, origin, dp: float,
                     outlet_spec: np.ndarray | None = None):
    """Initial buffers on the fluid lattice: (pos (2, k), vel (2, k), rho (k,), kind (k,)):
    every inlet's band, and every level outlet's band below its level."""
    pos, vel, rho, kind = [np.zeros((2, 0))], [np.zeros((2, 0))], [np.zeros(0)], [np.zeros(0, np.int8)]
    specs = [(s, 1.0, INLET) for s in inlet_spec]
    if outlet_spec is not None:
        specs += [(s, -1.0, OUTLET) for s in outlet_spec if s[LEVEL_MODE] != 0.0]
    for s, sign, k_buf in specs:
        n = sign * s[[NX, NZ]]  # into the fluid
        p = band_points(s, n, origin, dp, s[DEPTH])
        if k_buf == OUTLET:
            p = p[:, p[1] < s[SURFACE]]
        pos.append(p)
        vel.append(np.repeat((sign * s[SPEED] * n)[:, None], p.shape[1], axis=1))
        rho.append(hydrostatic_rho(config, s[SURFACE] - p[1]))
        kind.append(np.full(p.shape[1], k_buf, np.int8))
    return (np.concatenate(pos, axis=1), np.concatenate(vel, axis=1), np.concatenate(rho),
            np.concatenate(kind))


def band_points(s: np.ndarray, n, origin, dp: float, depth: float) -> np.ndarray:
    """(2, k) fluid-lattice points behind the segment of spec row `s` (n: its normal into
    the fluid): 0 <= along < LENGTH and 0 < behind <= depth."""
    p0, t = s[[P0X, P0Z]], s[[TX, TZ]]
    corners = np.array([p0, p0 + s[LENGTH] * t, p0 - depth * n, p0 + s[LENGTH] * t - depth * n])
    x, z = lattice_points(origin, dp, corners.min(axis=0) - dp, corners.max(axis=0) + dp)
    rel = np.stack([x - p0[0], z - p0[1]])
    along, behind = t @ rel, -(n @ rel)
    keep = (along >= 0.0) & (along < s[LENGTH]) & (behind > 0.0) & (behind <= depth + 1e-9 * dp)
    return np.stack([x[keep], z[keep]])


def lattice_rows(spec_row: np.ndarray, origin, dp: float) -> int:
    """How many lattice points of one buffer layer lie along an inlet's segment, as
    `buffer_particles` places them."""
    return int(band_points(spec_row, spec_row[[NX, NZ]], origin, dp, dp).shape[1])


def flux_consistent_speeds(inlet_spec: np.ndarray, origin, dp: float) -> np.ndarray:
    """The inlet spec with every fixed-speed inlet's speed set so that its lattice carries
    the prescribed volume flux: a column of N buffer particles, each dp wide, moving at v
    passes N dp v per unit width, so for a segment of length L prescribed at speed u,

        v = u L / (N dp),

    N = `lattice_rows` (round(L / dp) on an aligned lattice). A depth that is not a whole
    number of spacings (0.042 m at dp = 9 mm: 5 rows, 0.045 m) otherwise passes up to
    dp / (2 L) more or less flow than the scene's q (+7.1 % there, measured on the case-1
    jump). Level and flow inlets (LEVEL_MODE != 0) set their speed from the fluid and
    are left as they are. ValueError when a fixed inlet's segment holds no lattice point.
    """
    out = np.array(inlet_spec, dtype=float, copy=True)
    for row in out:
        if row[LEVEL_MODE] != 0.0:
            continue
        rows = lattice_rows(row, origin, dp)
        if rows == 0:
            raise OpenBoundaryError(f"inlet length={row[LENGTH]:g} m is not allowed at dp={dp:g} m: "
                                    "no lattice point along it (at least one spacing)")
        row[SPEED] *= row[LENGTH] / (rows * dp)
    return out


def from_geometry(geometry) -> tuple[tuple[Inlet, ...], tuple[Outlet, ...], tuple]:
    """Inlets, outlets and initial region velocities a scene geometry records.

    Reads the INLET / OUTLET boundary polylines (one `Inlet` / `Outlet` per segment) and
    ``parameters["derived"]`` as `geometry.hydraulic_jump` (and the OpenFOAM case, see
    foam_cases.case.open_boundaries) read it: ``inlet = {"kind": "velocity", "depth": d1,
    "velocity": v1}``, ``{"kind": "level", "level": H, "velocity": q / H}`` (or
    ``"mean_speed"`` instead of ``"velocity"``) or ``{"kind": "flow", "level": H,
    "velocity": q / H}`` (q through the segment, H only the initial level), ``outlet_level`` (None: extrapolated
    outflow), ``outlet_mean_speed`` (q / level), ``outlet_speed_known`` (the flow is
    prescribed upstream: u_ext stays q / level) and ``initial_velocity = {region: vx}``.
    """
    from geometry.model import BoundaryKind  # noqa: PLC0415

    derived = dict(geometry.parameters.get("derived") or {})
    inlets, outlets = [], []
    inlet_lines = geometry.boundaries_of(BoundaryKind.INLET)
    if inlet_lines:
        spec = derived.get("inlet")
        if not isinstance(spec, dict) or not ("velocity" in spec or spec.get("kind") == "level"):
            raise OpenBoundaryError(f"scene {geometry.scene!r} has an inlet but its parameters "
                                    f"give neither an inlet velocity nor a level: {spec!r}")
        surface = float(spec["depth"] if "depth" in spec else spec["level"])
        # a level inlet (tank, reservoir) lets the downstream control set the flow; its
        # design speed (q / H) is only the first estimate of the fluid's mean speed
        level_inlet = spec.get("kind") == "level"
        flow_inlet = spec.get("kind") == "flow"  # a pump: q in, the level free
        speed = None if level_inlet else float(spec["velocity"])
        mean = level_inlet_speed(spec) if level_inlet else 0.0
        for b in inlet_lines:
            pts = np.asarray(b.points, float)
            for a, c in zip(pts[:-1], pts[1:]):
                inlets.append(Inlet(tuple(a), tuple(c), speed, surface, mean, flow_inlet))
    level = derived.get("outlet_level")
    out_mean = float(derived.get("outlet_mean_speed", 0.0))
    out_fixed = bool(derived.get("outlet_speed_known", False))
    for b in geometry.boundaries_of(BoundaryKind.OUTLET):
        pts = np.asarray(b.points, float)
        for a, c in zip(pts[:-1], pts[1:]):
            outlets.append(Outlet(tuple(a), tuple(c), None if level is None else float(level),
                                  out_mean, out_fixed and level is not None))
    velocity = tuple((name, (float(v), 0.0)) for name, v in (derived.get("initial_velocity") or {}).items())
    return tuple(inlets), tuple(outlets), velocity


def buffer_floor(inlets, outlets, origin, dp: float, wall_layers: int, touches_wall,
                 held_outlets: bool) -> np.ndarray:
    """Fixed-wall lattice points (2, k) under the buffers, for every inlet / outlet
    segment whose lower end touches a wall (`touches_wall(point)`): the wall continued
    below the buffer band (wall_layers rows past that end, one band depth plus a spacing
    behind the segment). Without them the fluid in the corner between the bed and an
    inlet slips under the buffer and falls out of the domain (measured on the spillway's
    reservoir).

    Outlets get a floor only where they hold a level and `held_outlets` (Adami walls,
    whose wall particles take their pressure from the held column's hydrostatic band as
    from the fluid, `sph.walls`). Without it the bed ends at the segment and the band's
    bottom row stands over nothing: the fluid in the corner ran into that hole as a jet
    along the bed, under tension, and the energy it carried out was booked short (case 5,
    inflow, ci, with the wall function, 2026-12-25: the crossings below z = 0.025 m at
    0.65 m/s with p / rho = -0.28 J/kg where the column's is 1.7; the energy budget's
    dissipation 0.210 m of head against the inlet-to-tailwater drop 0.187 m; with the
    floor the crossings run at 0.50-0.52 m/s at every height, p / rho + g z within 0.2 J/kg
    of the column's, and the budget's 0.176 m lies under that drop). Not under DBC walls:
    a floor behind the held column of the case-5 DBC tank run (2026-12-23) drew the fluid
    at the column's foot down into the corner, 0.992 rho0 at 0.1 s, and cut the time step
    at 0.15 s from 7.9e-5 s to 1.2e-5 s. A free outlet's particles leave one band depth
    past the segment and need none."""
    out = [np.zeros((2, 0))]
    # behind the segment: against n at an inlet (n points into the fluid), along it at an
    # outlet (n points out of the fluid)
    floored = [(s, -1.0) for s in inlets] + [(s, 1.0) for s in outlets
                                             if held_outlets and s[LEVEL_MODE] == HELD]
    for s, behind in floored:
        p0 = s[[P0X, P0Z]]
        t = s[[TX, TZ]]
        n = s[[NX, NZ]]
        p1 = p0 + s[LENGTH] * t
        foot, down = (p0, -t) if p0[1] <= p1[1] else (p1, t)
        if not touches_wall(foot):
            continue
        behind_dir = behind * n
        corners = np.array([foot, foot + wall_layers * dp * down, foot + (s[DEPTH] + dp) * behind_dir,
                            foot + wall_layers * dp * down + (s[DEPTH] + dp) * behind_dir])
        x, z = lattice_points(origin, dp, corners.min(axis=0) - dp, corners.max(axis=0) + dp)
        rel = np.stack([x - foot[0], z - foot[1]])
        past = down @ rel
        behind = behind_dir @ rel
        keep = (past > 0.0) & (past <= wall_layers * dp) & (behind > 0.0) & (behind <= s[DEPTH] + dp)
        out.append(rel[:, keep] + foot[:, None])
    return np.concatenate(out, axis=1)
