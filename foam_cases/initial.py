"""Initial p_rgh of a scene at rest: the hydrostatic pressure of its water regions.

interFoam's p = p_rgh + rho g (hRef - z). Started from p_rgh = 0, the first pressure
solve makes the field hydrostatic anyway, but the written t = 0 state (what the
probes read at t = 0) would show p = rho g (hRef - z), which is no pressure at all. So
the initial p_rgh is set to the hydrostatic state of the initial regions, as the SPH
side initialises its particles:

* a cell in a WATER region R (by its centre) at height z under R's top z_s(x) (the
  highest point of R's polygon on the vertical through x): p = rho_w g (z_s - z) +
  rho_a g (hRef - z_s), hence p_rgh = (rho_a - rho_w) g (hRef - z_s);
* any other cell (air): p = rho_a g (hRef - z), p_rgh = 0.

With rho = alpha rho_w + (1 - alpha) rho_a from the (already set) alpha.water.

On a mesh that does not follow the regions (the bed mesh, `foam_cases.bed_mesh`, and the
staircase, `foam_cases.staircase`) the
initial alpha.water and U are set the same way, per cell centre (`region_fields`): a
cell is water when its centre lies in a WATER region, and moves with that region's
initial velocity; the water level is then right to half a cell, which the held levels
at the open boundaries settle.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from geometry.model import RegionKind, SceneGeometry
from geometry.particles import points_in_polygon
from foam_cases.foamio import read_foam_file


def top_at(poly: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Highest z of the polygon's edges over each x (nan where no edge spans x)."""
    top = np.full(x.shape, -np.inf)
    for a, b in zip(poly, np.roll(poly, -1, axis=0)):
        x0, x1 = sorted((a[0], b[0]))
        span = (x >= x0) & (x <= x1)
        if not np.any(span):
            continue
        if b[0] == a[0]:
            z = np.full(x.shape, max(a[1], b[1]))
        else:
            z = a[1] + (x - a[0]) * (b[1] - a[1]) / (b[0] - a[0])
        top = np.where(span, np.maximum(top, z), top)
    return np.where(np.isfinite(top), top, np.nan)


def hydrostatic_p_rgh(geometry: SceneGeometry, centres: np.ndarray, *, h_ref: float,
                      rho_water: float, rho_air: float, gravity: float) -> np.ndarray:
    """p_rgh per cell (see the module docstring); centres (n, 3) in (x, y, z)."""
    x, z = centres[:, 0], centres[:, 2]
    p_rgh = np.zeros(len(centres))
    for region in geometry.regions_of(RegionKind.WATER):
        poly = np.asarray(region.polygon, float)
        inside = points_in_polygon(poly, x, z)
        zs = top_at(poly, x[inside])
        p_rgh[inside] = (rho_air - rho_water) * gravity * (h_ref - zs)
    return p_rgh


def cell_centres(case_dir: str | Path, time: str = "0") -> np.ndarray:
    """Cell centres written by ``postProcess -func writeCellCentres`` (0/C)."""
    return np.asarray(read_foam_file(Path(case_dir) / time / "C")["internalField"], float)


def region_fields(geometry: SceneGeometry, centres: np.ndarray,
                  velocities: dict[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """(alpha.water, U) per cell centre: 1 in a WATER region, 0 elsewhere; U = (u, 0, 0)
    in the regions named in `velocities` (region -> u [m/s]), at rest elsewhere."""
    x, z = centres[:, 0], centres[:, 2]
    alpha = np.zeros(len(centres))
    u = np.zeros((len(centres), 3))
    for region in geometry.regions:
        inside = points_in_polygon(np.asarray(region.polygon, float), x, z)
        if region.kind == RegionKind.WATER:
            alpha[inside] = 1.0
        if region.name in velocities:
            u[inside, 0] = float(velocities[region.name])
    return alpha, u
