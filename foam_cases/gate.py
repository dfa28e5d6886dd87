"""A lifting gate (a SOLID region moving up, `geometry.dam_break.GateSpec`) in interFoam:
an immersed, penalized solid on the fixed structured mesh.

The gate's rectangle [x0, x1] x [z0, z1] is meshed as ordinary fluid cells (the
structured mesher cuts it like any other rectilinear region; its MOVING_WALL curves
are internal faces there, so they become no patch), holding air (alpha.water = 0) at
t = 0: the water volume is that of the WATER regions, as in the SPH case. Its cells
are grouped in horizontal rows (one cellSet per row, made by topoSet ``boxToCell``
around the row's cell centres), and each row carries a momentum sink, a stock
``vectorSemiImplicitSource`` fvOption on U (the v1912 name: v1912's libfvOptions
registers ``scalar/vector/...SemiImplicitSource``; the untemplated
``semiImplicitSource`` is OpenFOAM.org v8+). This is Brinkman penalization (Angot,
Bruneau & Fabrie 1999, Numer. Math. 81, 497-520)::

    d(rho U)/dt + div(rho phi U) = -grad p_rgh + ... - K U     (in the row's cells)

with K [kg/(m^3 s)] = `PENALTY` (``volumeMode specific``, Su = 0, Sp = -K). interFoam
adds fvOptions(rho, U) to its rho U equation, and SemiImplicitSource ignores rho, so
Sp is per unit volume of the rho U equation. The term is implicit in U: it enters the
diagonal A of the momentum matrix and hence rAU = 1/A of the pressure equation, so
the face fluxes between two penalized cells scale with 1 / (rho/dt + K) and the gate
acts as a wall (a Darcy medium of permeability mu/K: a head difference rho_w g h
across a gate of thickness s leaks at about u = rho_w g h / (K s)).

The gate moves up at speed v from z0 (its bottom at t = 0): z_b(t) = z0 + v t until it
has travelled `travel`. A row whose centre z_c lies below the final bottom z0 + travel
is open from t_open = (z_c - z0) / v on: its sink is switched off then by the time
window of every cellSetOption (``timeStart 0; duration t_open``). The open height
of the gate at time t is thereby z_b(t) to within half a row (a staircase centred on
the exact opening). Rows above z0 + travel stay closed. The gate's top rises too, but
the gate is taller than the water (GateSpec: column height < gate height), so the top
only ever meets air and is not moved.

Only one rectangle moving straight up is modelled (`unsupported_solids` / `gate_of`
give the reason for anything else), and only on the structured mesh (rows must be
whole cells).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from geometry.model import BoundaryKind, RegionKind, SceneGeometry
from foam_cases.monitor import topo_set_sizes
from foam_cases.porous_zones import FV_OPTION_TYPE, RHO_REF, box_zone_actions, fixed_coeff_source

PENALTY = 1.0e9
"""K of the gate's momentum sink -K U [kg/(m^3 s)]: about 500 rho_w / dt at the ci
time step (dt ~ 5e-4 s), so the diagonal of the penalized cells is K to 0.2 %; the
Darcy estimate of the leak under the Janosi column (h = 0.15 m, s = 0.01 m) is
rho_w g h / (K s) = 1.5e-4 m/s. Measured (gate held shut 0.1 s, ci mesh): 1.4e-6 m^2
per metre of width enters the gate's upstream cell column, nothing measurable
(1e-9 m^2) crosses it (tests/test_foam_gate.py, docs/openfoam.md)."""

TOPO_SET = "system/topoSetDict"
FV_OPTIONS = "constant/fvOptions"


@dataclass(frozen=True)
class GateRow:
    """One horizontal row of gate cells: its cellSet name, z range and opening time
    (None: never opens -- above the gate's final bottom)."""

    name: str
    z0: float
    z1: float
    t_open: float | None

    @property
    def z_centre(self) -> float:
        return 0.5 * (self.z0 + self.z1)


@dataclass(frozen=True)
class Gate:
    """The gate of a scene as the OpenFOAM case models it (see the module docstring);
    `n_across`: cells across its thickness (the size of every row's cellSet)."""

    name: str
    x0: float
    x1: float
    z0: float
    z1: float
    speed: float
    travel: float
    rows: tuple[GateRow, ...]
    n_across: int

    def open_height(self, t: float) -> float:
        """Height of the opening under the gate at time t [m] (the exact one; the
        mesh opens it row by row, to within half a row)."""
        return min(max(t, 0.0) * self.speed, self.travel)


def _rectangle(poly: np.ndarray, tol: float) -> tuple[float, float, float, float] | None:
    """(x0, x1, z0, z1) if `poly` is an axis-aligned rectangle, else None."""
    if len(poly) != 4:
        return None
    x0, z0 = poly.min(axis=0)
    x1, z1 = poly.max(axis=0)
    on_x = np.isclose(poly[:, 0], x0, atol=tol) | np.isclose(poly[:, 0], x1, atol=tol)
    on_z = np.isclose(poly[:, 1], z0, atol=tol) | np.isclose(poly[:, 1], z1, atol=tol)
    return (float(x0), float(x1), float(z0), float(z1)) if on_x.all() and on_z.all() else None


def _tol(poly: np.ndarray) -> float:
    return 1e-9 * max(1.0, float(np.abs(poly).max()))


def unsupported_solids(geometry: SceneGeometry) -> list[str]:
    """Why the scene's SOLID regions / MOVING_WALL boundaries cannot be modelled
    (empty: there is at most one solid, a supported gate -- an axis-aligned rectangle
    lifted straight up at a constant speed, every MOVING_WALL curve one of its faces)."""
    reasons = []
    solids = {r.name: r for r in geometry.regions_of(RegionKind.SOLID)}
    if len(solids) > 1:
        reasons.append(f"{len(solids)} solid regions {sorted(solids)} (only one gate is modelled)")
    for r in solids.values():
        poly = np.asarray(r.polygon, float)
        vx, vz = (float(v) for v in r.velocity)
        if _rectangle(poly, _tol(poly)) is None:
            reasons.append(f"{r.name}: a solid that is not an axis-aligned rectangle")
        elif vx != 0.0 or not vz > 0.0:
            reasons.append(f"{r.name}: a solid moving with velocity {(vx, vz)}, not straight up "
                           "(only a lifting gate, velocity (0, v > 0), is modelled)")
        elif not r.travel >= 0.0:
            reasons.append(f"{r.name}: travel = {r.travel!r} (a lifting gate travels >= 0 m)")
    for b in geometry.boundaries_of(BoundaryKind.MOVING_WALL):
        if b.name not in solids:
            reasons.append(f"{b.name}: a moving wall that bounds no solid region "
                           "(only the faces of a lifting gate are modelled)")
            continue
        poly = np.asarray(solids[b.name].polygon, float)
        rect = _rectangle(poly, _tol(poly))
        if rect is None:
            continue
        x0, x1, z0, z1 = rect
        pts = np.asarray(b.points, float)
        t = _tol(poly)
        on_edge = ((np.abs(pts[:, 0] - x0) <= t) | (np.abs(pts[:, 0] - x1) <= t)
                   | (np.abs(pts[:, 1] - z0) <= t) | (np.abs(pts[:, 1] - z1) <= t))
        if not on_edge.all():
            reasons.append(f"{b.name}: a moving wall off the faces of solid {b.name!r}")
    return reasons


def gate_of(geometry: SceneGeometry, cell_size: float,
            bands: tuple[tuple[float, float], ...] = ()) -> Gate | None:
    """The scene's gate with its rows on the structured mesh of `cell_size` and vertical
    `bands` (None: no SOLID region). The rows repeat the mesher's cut
    (`foam_cases.mesh.structured_pieces` and its round(length / size) cells per edge):
    the gate's rectangle pieces, each split into round(height / (cell_size * the band's
    factor)) (>= 1) equal rows. NotImplementedError (the reason, before any meshing): a
    solid `unsupported_solids` names, or a scene that is not meshed structured."""
    from foam_cases.mesh import band_factor, check_bands, structured_pieces  # noqa: PLC0415

    solids = geometry.regions_of(RegionKind.SOLID)
    if not solids:
        return None
    reasons = unsupported_solids(geometry)
    if reasons:
        raise NotImplementedError(f"scene {geometry.scene!r}: " + "; ".join(reasons))
    if not (isinstance(cell_size, (int, float)) and math.isfinite(cell_size) and cell_size > 0):
        raise ValueError(f"cell_size must be a finite number > 0, got {cell_size!r}")
    solid = solids[0]
    bands = check_bands(bands)
    split = structured_pieces(geometry, bands)
    if split is None:
        raise NotImplementedError(f"scene {geometry.scene!r}: the gate needs the structured "
                                  "mesh (rectilinear regions), and this scene has none")
    pieces, owner = split
    poly = np.asarray(solid.polygon, float)
    x0, x1, z0, z1 = _rectangle(poly, _tol(poly))
    speed = float(solid.velocity[1])
    travel = float(solid.travel)
    mine = [np.asarray(p.polygon, float) for p in pieces if owner[p.name] == solid.name]
    cuts = sorted({(float(q[:, 1].min()), float(q[:, 1].max())) for q in mine})
    xcuts = sorted({(float(q[:, 0].min()), float(q[:, 0].max())) for q in mine})
    n_across = sum(max(1, int(round((b - a) / cell_size))) for a, b in xcuts)
    rows = []
    for a, b in cuts:
        n = max(1, int(round((b - a) / (cell_size * band_factor(bands, 0.5 * (a + b))))))
        for k in range(n):
            lo, hi = a + (b - a) * k / n, a + (b - a) * (k + 1) / n
            zc = 0.5 * (lo + hi)
            t_open = (zc - z0) / speed if zc < z0 + travel else None
            rows.append(GateRow(f"{solid.name}_row{len(rows)}", lo, hi, t_open))
    return Gate(solid.name, x0, x1, z0, z1, speed, travel, tuple(rows), n_across)


def topo_set_dict(gate: Gate, thickness: float) -> dict:
    """system/topoSetDict: per row a cellSet, ``boxToCell`` over the gate's width
    (widened by 1e-6 of its scale) and the middle half of the row's height, through the
    whole slab thickness (cells are picked by their centres, which lie at mid-row; the
    margins keep neighbouring rows out; ``boxes`` is a list of (min) (max) pairs), and
    a cellZone of the same name from it (``setToCellZone``: the porosity model
    selects cellZones only)."""
    if not (isinstance(thickness, (int, float)) and math.isfinite(thickness) and thickness > 0):
        raise ValueError(f"thickness must be a finite number > 0, got {thickness!r}")
    eps = 1e-6 * max(1.0, abs(gate.x1))
    actions = []
    for r in gate.rows:
        q = 0.25 * (r.z1 - r.z0)
        actions += box_zone_actions(r.name, (gate.x0 - eps, -thickness, r.z0 + q),
                                    (gate.x1 + eps, 2.0 * thickness, r.z1 - q))
    return {"actions": actions}


def fv_options(gate: Gate, penalty: float = PENALTY, rho_ref: float = RHO_REF) -> dict:
    """constant/fvOptions: per row an ``explicitPorositySource`` with the porosity
    model ``fixedCoeff`` on that row's cellZone, active until the row opens
    (``timeStart 0; duration t_open``; always for rows that never open).

    fixedCoeff adds -rho_ref (alpha + beta |U|) U to the momentum equation of a
    solver whose U equation is rho U (interFoam: ``dimForce``), with beta = 0 and
    alpha = K / rho_ref isotropic: the Brinkman term -K U of the module docstring,
    K independent of the phase in the cell. v1912 puts tr(Cd) = 3K on the diagonal
    (implicit) and -2K U_old into the source (explicit), which sums to -K U and
    damps (the step multiplies U by (1 + 2a) / (1 + 3a) < 1, a = K dt / rho)."""
    for name, v in (("penalty", penalty), ("rho_ref", rho_ref)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
    a = float(penalty) / float(rho_ref)
    return {r.name: fixed_coeff_source(r.name, (a, a, a), rho_ref=rho_ref, duration=r.t_open)
            for r in gate.rows}


def check_topo_set_log(log: str | Path, gate: Gate) -> None:
    """Every row's cellSet holds `gate.n_across` cells (from topoSet's ``cellSet NAME
    now size N`` lines); ValueError names the first row that does not."""
    sizes = topo_set_sizes(Path(log).read_text(errors="replace"), "cellSet")
    for r in gate.rows:
        if sizes.get(r.name) != gate.n_across:
            raise ValueError(f"topoSet: cellSet {r.name} (z {r.z0:g}..{r.z1:g} m) has "
                             f"{sizes.get(r.name)} cells, the gate is {gate.n_across} across "
                             f"(see {log})")


def applied_sources(log_text: str) -> dict[str, int]:
    """{fvOption name: cells selected} from a solver log (``Source: NAME`` followed by
    ``- selected N cell(s)``), i.e. the fvOptions the solver actually built."""
    out = {}
    for m in re.finditer(r"Source:\s*(\S+)\s*\n(?:.*\n){0,3}?\s*- selected\s+(\d+)\s+cell",
                         log_text):
        out[m.group(1)] = int(m.group(2))
    return out


__all__ = ["FV_OPTIONS", "FV_OPTION_TYPE", "PENALTY", "TOPO_SET", "Gate", "GateRow",
           "applied_sources", "check_topo_set_log", "fv_options", "gate_of", "topo_set_dict",
           "unsupported_solids"]
