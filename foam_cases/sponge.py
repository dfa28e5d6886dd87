"""The absorbing layer ahead of a held-level outlet (`geometry.sponge`) in interFoam.

The outlet of a jump or a stilling basin holds its tailwater by a fixed static
pressure (`foam_cases.case`, ``prghPressure``): a node of the surface elevation that
reflects every wave reaching it, as SPH's held column does. SPH damps those waves in
the sponge layer of `geometry.sponge`; interFoam gets the same layer. The band
0 < s < L upstream of the outlet segment (s the distance from it, L = factor H) is
cut into `MAX_SLABS` slabs or fewer, each a whole number of cells wide, and each slab
carries a momentum sink on the velocity component along the segment,

    d(rho U)/dt + ... = - rho beta_k (U . t) t        (in slab k's cells),

beta_k = beta(s_k) of `geometry.sponge` at the slab's centre s_k (a staircase of the
quadratic ramp), t the segment's unit tangent. It is the ``fixedCoeff`` porosity
model of an ``explicitPorositySource`` (`foam_cases.porous_zones`, as the gate's rows) with
alpha = (beta_k, 0, 0) in a coordinate system whose first axis is t: per unit mass
beta_k in both phases. v1912 puts tr(Cd) = rho beta_k on the diagonal of every
component and takes it out again explicitly for the two components across t (with
the previous iteration's U), so the flow through the outlet is not damped; beta_k dt
is about 0.01 at the ci time step, so that lag is small.

Only axis-aligned segments (vertical or horizontal) are cut into slabs
(``boxToCell``); the scenes' held outlets are vertical.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from geometry.model import BoundaryKind, SceneGeometry
from geometry.sponge import sponge_length, sponge_rate
from foam_cases.porous_zones import box_zone_actions, fixed_coeff_source

MAX_SLABS = 8
"""Most slabs the ramp is cut into (each at least one cell wide)."""


@dataclass(frozen=True)
class SpongeSlab:
    """One slab of the layer: its cellSet / cellZone / fvOption name, its box
    (x0, z0) - (x1, z1) [m] and its damping rate [1/s] along `tangent` (x, z)."""

    name: str
    box: tuple[float, float, float, float]
    rate: float
    tangent: tuple[float, float]


def sponge_slabs(geometry: SceneGeometry, level: float | None, factor: float, gravity: float,
                 cell_size: float) -> tuple[SpongeSlab, ...]:
    """The slabs ahead of every OUTLET segment of `geometry` that holds `level` [m];
    () when nothing is held (level None) or factor is 0. NotImplementedError for a
    segment that is not axis-aligned."""
    if level is None or not factor > 0.0:
        return ()
    if not (math.isfinite(cell_size) and cell_size > 0):
        raise ValueError(f"cell_size must be a finite number > 0, got {cell_size!r}")
    xmin, zmin, xmax, zmax = geometry.bbox
    slabs: list[SpongeSlab] = []
    for b in geometry.boundaries_of(BoundaryKind.OUTLET):
        pts = np.asarray(b.points, float)
        for p0, p1 in zip(pts[:-1], pts[1:]):
            t = p1 - p0
            seg = float(np.hypot(*t))
            if seg == 0.0:
                continue
            t = t / seg
            if min(abs(t[0]), abs(t[1])) > 1e-9:
                raise NotImplementedError(
                    f"outlet {b.name!r}: the OpenFOAM sponge layer needs a vertical or horizontal "
                    f"segment, got {p0.tolist()} - {p1.tolist()}")
            inward = _inward_normal(p0, t, (xmin + xmax) / 2, (zmin + zmax) / 2)
            foot = min(p0[1], p1[1])
            held = level - foot
            if held <= 0.0:
                continue
            length = sponge_length(factor, held)
            width = max(1, math.ceil(length / (MAX_SLABS * cell_size))) * cell_size
            n = max(1, math.ceil(length / width - 1e-9))
            for k in range(n):
                s0, s1 = k * width, min((k + 1) * width, length)
                rate = sponge_rate(0.5 * (s0 + s1), length, held, gravity)
                corners = np.array([p + s * inward for p in (p0, p1) for s in (s0, s1)])
                x0, z0 = corners.min(axis=0)
                x1, z1 = corners.max(axis=0)
                box = (float(x0), float(z0), float(x1), float(z1))
                slabs.append(SpongeSlab(f"sponge_{b.name}_{len(slabs)}", box, rate,
                                        (float(t[0]), float(t[1]))))
    return tuple(slabs)


def _inward_normal(p0, t, xc, zc) -> np.ndarray:
    """The unit normal of the segment (tangent t) pointing into the domain."""
    n = np.array([-t[1], t[0]])
    return n if (np.array([xc, zc]) - p0) @ n > 0 else -n


def topo_set_actions(slabs: tuple[SpongeSlab, ...], thickness: float) -> list[dict]:
    """Per slab a cell zone (`foam_cases.porous_zones`) through the whole slab thickness."""
    actions = []
    for s in slabs:
        x0, z0, x1, z1 = s.box
        actions += box_zone_actions(s.name, (x0, -thickness, z0), (x1, 2.0 * thickness, z1))
    return actions


def fv_options(slabs: tuple[SpongeSlab, ...]) -> dict:
    """constant/fvOptions entries: per slab the fixedCoeff sink of the module docstring
    (mesh axes: x, y across the slab, z up; the segment's tangent (tx, tz) is the first
    axis of the porosity's coordinate system, y its second; rho_ref is unused:
    interFoam's U equation is rho U, the rho field)."""
    return {s.name: fixed_coeff_source(s.name, (s.rate, 0.0, 0.0),
                                       e1=(s.tangent[0], 0.0, s.tangent[1]))
            for s in slabs}


__all__ = ["MAX_SLABS", "SpongeSlab", "fv_options", "sponge_slabs", "topo_set_actions"]
