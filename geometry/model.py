"""Solver-neutral description of a scene's geometry.

A `SceneGeometry` is what both solvers stand on: it is extracted from the scene's gmsh
model (the single source of truth, saved as ``.msh``) and holds

* the initial water regions, the air region and moving solids (a gate) as polygons in
  the x-z plane (2D) -- counter-clockwise, not closed (first vertex not repeated);
* the named boundary curves (walls, moving walls, inlet, outlet, atmosphere) as
  polylines, each with its physical-group name from the gmsh model;
* the probes (depth gauges, flow sections, pressure sensors, depth profiles);
* the fluid domain polygon (everything water or air may occupy) and a bounding box.

Conventions (DESIGN.md): SI units, x downstream, z up, 2D scenes in the x-z plane.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path

import numpy as np

from geometry.probes import Probe


class RegionKind(StrEnum):
    """What fills a region at t = 0."""

    WATER = "water"
    AIR = "air"
    SOLID = "solid"  # a rigid body inside the domain, e.g. a gate (moves if it has a motion)


class BoundaryKind(StrEnum):
    """Type of a named boundary curve (becomes an OpenFOAM patch type)."""

    WALL = "wall"
    MOVING_WALL = "moving_wall"
    INLET = "inlet"
    OUTLET = "outlet"
    ATMOSPHERE = "atmosphere"


@dataclass(frozen=True, eq=False)
class Region:
    """A named surface of the gmsh model: polygon (n, 2) in (x, z), counter-clockwise."""

    name: str
    kind: RegionKind
    polygon: np.ndarray
    # Prescribed rigid motion of a SOLID region: constant velocity (vx, vz) [m/s]
    # starting at t = 0 and stopping once the body has travelled `travel` metres.
    velocity: tuple[float, float] = (0.0, 0.0)
    travel: float = float("inf")

    @property
    def area(self) -> float:
        """Shoelace area of the polygon [m^2]."""
        x, z = self.polygon[:, 0], self.polygon[:, 1]
        return 0.5 * float(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1)))


@dataclass(frozen=True, eq=False)
class Boundary:
    """A named boundary curve of the gmsh model (physical group), polyline (n, 2)."""

    name: str
    kind: BoundaryKind
    points: np.ndarray


def level_inlet_speed(inlet) -> float:
    """The design speed q / depth a level inlet's record in ``parameters["derived"]``
    carries (``"mean_speed"``: the spillway's reservoir; ``"velocity"``: the jump's
    tank), 0.0 when it gives none. Only an estimate: the downstream control (crest,
    gate) sets the flow; the SPH level inlet starts its external speed at it and the
    interFoam one adds its dynamic pressure to the held total pressure."""
    return float(inlet.get("mean_speed", inlet.get("velocity", 0.0)))


@dataclass(frozen=True, eq=False)
class SceneGeometry:
    """Everything geometric both solvers need for one scene."""

    scene: str
    dim: int
    regions: tuple[Region, ...]
    boundaries: tuple[Boundary, ...]
    probes: tuple[Probe, ...]
    domain_polygon: np.ndarray  # water + air + solids: the closed fluid container
    bbox: tuple[float, float, float, float]  # (xmin, zmin, xmax, zmax) the SPH domain
    msh_path: Path | None = None
    parameters: dict = field(default_factory=dict)

    def regions_of(self, kind: RegionKind) -> tuple[Region, ...]:
        return tuple(r for r in self.regions if r.kind == kind)

    def boundaries_of(self, *kinds: BoundaryKind) -> tuple[Boundary, ...]:
        return tuple(b for b in self.boundaries if b.kind in kinds)

    def nearest_boundary(self, point) -> tuple[float, "Boundary | None"]:
        """(distance [m], boundary) of the boundary polyline nearest to `point` (x, z);
        the first one on a tie; (inf, None) without boundaries."""
        p = np.asarray(point, float)
        best, out = math.inf, None
        for b in self.boundaries:
            pts = np.asarray(b.points, float)
            for a, c in zip(pts[:-1], pts[1:]):
                ab = c - a
                L2 = float(ab @ ab)
                s = 0.0 if L2 == 0 else float(np.clip((p - a) @ ab / L2, 0.0, 1.0))
                dist = float(np.linalg.norm(a + s * ab - p))
                if dist < best:
                    best, out = dist, b
        return best, out

    @property
    def water_area(self) -> float:
        return sum(r.area for r in self.regions_of(RegionKind.WATER))
