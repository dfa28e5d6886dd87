"""Boundary conditions of the interFoam patches, per boundary kind (OpenFOAM v1912).

`bc` gives the entry of one field on one patch: walls no-slip (``noSlip``,
``fixedFluxPressure``, ``zeroGradient``; free slip, ``slip``, with ``no_slip=False``);
the atmosphere open (``pressureInletOutletVelocity``, ``totalPressure`` p0 = 0,
``inletOutlet`` alpha = 0 inflow); front/back ``empty``; a prescribed supercritical inflow per face (alpha.water
and U ``fixedValue`` below d1, p_rgh ``fixedFluxPressure``); and a patch that holds a
still-water level by its static pressure p (``prghPressure``; the tailwater outlet). A
reservoir's level inlet holds the same level by its total pressure
(``prghTotalPressure``, below). Why p and not p_rgh is held: see `foam_cases.case`.
`OpenBoundaries` carries the values per face (`foam_cases.case.open_boundaries` builds it
from the scene's parameters).
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from geometry.model import BoundaryKind

ALPHA = "alpha.water"


@dataclass(frozen=True)
class OpenBoundaries:
    """What the inflow and outflow patches hold, from the scene's parameters
    (`open_boundaries`), with the face heights of every INLET / OUTLET patch.

    inlet_depth, inlet_velocity: the prescribed inflow (water below inlet_depth at
    (inlet_velocity, 0, 0), air at rest above); outlet_level: the water level held at
    the outlet (None: a free outfall, the outlet's own lowest point); h_ref: hRef of
    p = p_rgh + rho g (hRef - z) (the top of the domain); inlet_level: the still-water
    level an inlet holds (None: the prescribed inflow); inlet_speed: that inlet's
    expected mean inflow speed q / depth (its total pressure, `level_inlet_bc`)."""

    inlet_depth: float | None
    inlet_velocity: float | None
    outlet_level: float | None
    h_ref: float
    rho_water: float
    rho_air: float
    gravity: float
    face_z: Mapping[str, np.ndarray]  # patch -> z of its face centres, in face order
    inlet_level: float | None = None
    inlet_speed: float = 0.0

    def wet(self, patch: str, level: float) -> np.ndarray:
        """1.0 on the faces of `patch` whose centre lies below `level`, else 0.0."""
        return (np.asarray(self.face_z[patch], float) < level).astype(float)

    def outlet_p(self, patch: str, level: float | None = None) -> np.ndarray:
        """p on the faces of a patch that holds a level (default: the outlet's):
        hydrostatic under the held level plus the air column above it (the same
        hydrostatic state as `foam_cases.initial`, so p = 0 at the top of the domain):
        ``rho_w g (d2 - z) + rho_a g (hRef - d2)`` below d2, ``rho_a g (hRef - z)``
        above."""
        z = np.asarray(self.face_z[patch], float)
        level = self.outlet_level if level is None else level
        level = float(np.min(z)) if level is None else level
        g = self.gravity
        return np.where(z < level,
                        self.rho_water * g * (level - z) + self.rho_air * g * (self.h_ref - level),
                        self.rho_air * g * (self.h_ref - z))

    def outlet_p_rgh(self, patch: str, level: float | None = None) -> np.ndarray:
        """The p_rgh that goes with `outlet_p` where the face holds water below the
        level and air above: p - rho g (hRef - z)."""
        z = np.asarray(self.face_z[patch], float)
        level = self.outlet_level if level is None else level
        level = float(np.min(z)) if level is None else level
        rho = np.where(z < level, self.rho_water, self.rho_air)
        return self.outlet_p(patch, level) - rho * self.gravity * (self.h_ref - z)


def _patch_value(values: np.ndarray, what: str):
    """A face list as foamlib should write it: one value when all faces agree (also
    avoids foamlib's reading of 3 scalars as a vector), else the array."""
    values = np.asarray(values, float)
    first = values[0] if values.ndim == 2 else values.flat[0]
    if np.all(values == first):
        return first if values.ndim == 2 else float(first)
    if values.ndim == 1 and values.shape in ((3,), (6,), (9,)):
        raise ValueError(f"{what}: a nonuniform list of {values.size} scalars cannot be "
                         "written unambiguously; use a finer mesh")
    return values


def _typed_list(values: np.ndarray) -> tuple:
    """A nonuniform scalar face list under a keyword foamlib does not know as a field
    (prghPressure's ``p``): written with its ``List<scalar> N`` prefix, which OpenFOAM
    reads either way but VTK's OpenFOAM reader (the report's renders) requires."""
    values = np.asarray(values, float)
    return ("nonuniform", "List<scalar>", values.size, values)


def bc(kind: BoundaryKind | None, field_name: str, patch: str = "",
        open_: OpenBoundaries | None = None, no_slip: bool = True) -> dict:
    """The boundary condition of `field_name` on a patch of this kind (None: empty);
    INLET and OUTLET need `open_` (their values per face). A wall is no-slip, U = 0, or
    with ``no_slip=False`` free slip (zero normal velocity, zero tangential stress)."""
    if kind is None:
        return {"type": "empty"}
    if kind == BoundaryKind.WALL:
        return {"U": {"type": "noSlip" if no_slip else "slip"},
                "p_rgh": {"type": "fixedFluxPressure", "value": 0.0},
                ALPHA: {"type": "zeroGradient"}}[field_name]
    if kind == BoundaryKind.ATMOSPHERE:
        return {"U": {"type": "pressureInletOutletVelocity", "value": np.zeros(3)},
                "p_rgh": {"type": "totalPressure", "p0": ("uniform", 0.0)},
                ALPHA: {"type": "inletOutlet", "inletValue": 0.0, "value": 0.0}}[field_name]
    if kind in (BoundaryKind.INLET, BoundaryKind.OUTLET) and open_ is None:
        raise ValueError(f"patch {patch!r} ({kind.value}): no inflow/outflow values "
                         "(open_boundaries gave none)")
    if kind == BoundaryKind.INLET and open_.inlet_level is not None:
        return level_inlet_bc(field_name, patch, open_)
    if kind == BoundaryKind.INLET:
        # supercritical inflow: water at (v1, 0, 0) on the faces below d1, air at rest above
        wet = open_.wet(patch, open_.inlet_depth)
        if field_name == "U":
            u = np.outer(wet * open_.inlet_velocity, [1.0, 0.0, 0.0])
            return {"type": "fixedValue", "value": _patch_value(u, f"0/U {patch}")}
        if field_name == "p_rgh":
            return {"type": "fixedFluxPressure", "value": 0.0}
        return {"type": "fixedValue", "value": _patch_value(wet, f"0/{ALPHA} {patch}")}
    if kind == BoundaryKind.OUTLET:
        # tailwater held by the static pressure p (not p_rgh) of the level d2: see
        # `prghPressure` in the module docstring
        return _held_level_bc(field_name, patch, open_, open_.outlet_level)
    raise NotImplementedError(f"boundary kind {kind.value!r}: the OpenFOAM case has no boundary "
                              "conditions for it")


def held_level_bcs(patch: str, open_: OpenBoundaries, level: float) -> dict[str, dict]:
    """p_rgh and alpha.water of a patch that holds `level` (a controlled outlet's new
    level, `foam_cases.controlled`); U (pressureInletOutletVelocity) does not depend on it."""
    return {name: _held_level_bc(name, patch, open_, level) for name in ("p_rgh", ALPHA)}


def level_inlet_bc(field_name: str, patch: str, open_: OpenBoundaries) -> dict:
    """A reservoir's (or tank's) level inlet: the level H = ``open_.inlet_level`` held
    by the total pressure of the water that enters at its expected speed u = q / depth
    (``open_.inlet_speed``), ``prghTotalPressure`` with

        p0 = rho_w g (H - z) + rho_a g (hRef - H) + rho_w u^2 / 2   below H,
        p0 = rho_a g (hRef - z)                                      above,

    so the static pressure p = p0 - rho |U|^2 / 2 (OpenFOAM's prghTotalPressure) is the
    hydrostatic one of the level H when the water enters at u (the SPH level inlet's
    Flather condition holds H around the same external speed q / depth), and a face
    cannot drive water in faster than its total head allows. Holding the static p of H
    instead (``prghPressure``, as the outlets do) pushed the interface cells at the inlet
    with the full hydrostatic pressure wherever the surface dipped below H: a surface jet
    grew in the spillway's reservoir (the two water cells under the surface at up to
    0.9 m/s next to the inlet from 4 s, at the head gauge 0.2-0.3 m/s at 4 s and
    0.6-0.8 m/s from 8 s, against 0.14-0.19 m/s below them) and carried the crest
    flow from -6.0 % of the WES rating at 4 s to +0.1 % at 16 s, never steady
    (2026-12-24, ci; with the total pressure, p0 without the u^2 term: no jet, the
    crest flow steady from 3 s at -6.7 %). U and alpha.water as for any held level."""
    if field_name != "p_rgh":
        return _held_level_bc(field_name, patch, open_, open_.inlet_level)
    level = open_.inlet_level
    dynamic = 0.5 * open_.rho_water * open_.inlet_speed ** 2 * open_.wet(patch, level)
    return {"type": "prghTotalPressure", "rho": "rho",
            "p0": _typed_list(open_.outlet_p(patch, level) + dynamic),
            "value": _patch_value(open_.outlet_p_rgh(patch, level), f"0/p_rgh {patch}")}


def _held_level_bc(field_name: str, patch: str, open_: OpenBoundaries,
                   level: float | None) -> dict:
    """A patch that holds the still-water `level` by its static pressure p (not p_rgh;
    see `prghPressure` in the module docstring): the tailwater outlet and the
    reservoir's level inlet. None: a free outfall (p of an empty section)."""
    wet = open_.wet(patch, -math.inf if level is None else level)
    if field_name == "U":
        return {"type": "pressureInletOutletVelocity", "value": np.zeros(3)}
    if field_name == "p_rgh":
        return {"type": "prghPressure", "rho": "rho",
                "p": _typed_list(open_.outlet_p(patch, level)),
                "value": _patch_value(open_.outlet_p_rgh(patch, level), f"0/p_rgh {patch}")}
    w = _patch_value(wet, f"0/{ALPHA} {patch}")
    return {"type": "inletOutlet", "inletValue": w, "value": w}
