"""Staircase (orthogonal) version of a channel over a curved bed, on a Cartesian grid.

interFoam v1912 blows up on non-orthogonal cells under a free surface (README, OpenFOAM
side), so a curved crest and a sloping chute cannot be meshed with bed-following quads.
The staircase keeps every cell a rectangle: the fluid domain (a channel: vertical ends,
a flat top, a bed that is a function of x, `foam_cases.bed_mesh.bed_layout`) is laid on
a grid of spacing about `cell_size`, every cell whose centre lies below the bed (outside
the domain polygon) is solid and dropped, and the wall follows the cell faces.

Grid lines (`grid_lines`): x from the inlet end to the outlet end, z from the lowest
bed point to the top, each interval between two *key* coordinates split into
round(length / cell_size) equal cells, so the keys lie on grid lines exactly: in z the
levels where the end sections change boundary (the reservoir floor and level, the inlet's
top), the basin floor and the bed's highest point (the spillway crest, so the staircase
crest has the crest's elevation, not a level up to half a cell off, which would change
the head over it by up to 5 %); in x the two ends. Spacing in each interval is within
a few per cent of `cell_size`.

The staircase polygon runs along the bed (horizontal treads at the lower face of each
column's lowest fluid cell, vertical risers between columns), up the outlet end, along
the top and down the inlet end. Its edges are split at the end points of the scene's
boundary segments that lie on them (the inlet's top), and each piece takes the name and
kind of the scene boundary nearest its midpoint (bed treads and risers: the walls; the
ends and the top lie on their own boundaries): `staircase_specs`.

The polygon is rectilinear with its vertices on grid lines, so the structured mesher of
`foam_cases.mesh` (rectangle pieces, each transfinite) meshes it orthogonally; the
region is one cellZone (`foam_cases.bed_mesh.FLUID_ZONE`) and the initial alpha.water,
U and p_rgh are set per cell centre, as on the bed mesh.

What it costs: the bed is displaced by up to half a cell normal to itself (area-
preserving on average, since a cell is solid exactly when its centre is below the bed),
and the crest is a flat tread a few cells wide instead of the WES curve; the flow over
it is then that of a slightly broad-crested, stepped weir (measured in the README).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from geometry.gmsh_model import BoundarySpec, RegionSpec
from geometry.model import BoundaryKind, RegionKind, SceneGeometry
from geometry.particles import points_in_polygon
from foam_cases.bed_mesh import FLUID_ZONE, bed_layout


@dataclass(frozen=True)
class Staircase:
    """The staircase domain: grid lines, the bed's lowest fluid row per column, the
    polygon (counter-clockwise, vertices on grid lines) and its named edges."""

    xs: np.ndarray  # (nx + 1,) grid lines in x
    zs: np.ndarray  # (nz + 1,) grid lines in z
    first_row: np.ndarray  # (nx,) index of each column's lowest fluid cell
    polygon: np.ndarray  # (m, 2)
    edges: tuple[tuple[str, BoundaryKind, tuple[tuple[float, float], tuple[float, float]]], ...]

    @property
    def n_cells(self) -> int:
        return int(np.sum(len(self.zs) - 1 - self.first_row))

    @property
    def area(self) -> float:
        """Fluid area: the sum of the fluid cells' areas."""
        dx, dz = np.diff(self.xs), np.diff(self.zs)
        top = np.concatenate([[0.0], np.cumsum(dz)])
        return float(np.sum(dx * (top[-1] - top[self.first_row])))


def grid_lines(lo: float, hi: float, keys, cell_size: float, tol: float) -> np.ndarray:
    """Grid lines from lo to hi through every key in between: each interval between two
    consecutive keys cut into max(1, round(length / cell_size)) equal cells."""
    k = np.unique(np.clip(np.asarray(sorted({lo, hi, *keys}), float), lo, hi))
    k = k[np.concatenate([[True], np.diff(k) > tol])]
    k[-1] = hi
    out = [np.array([k[0]])]
    for a, b in zip(k[:-1], k[1:]):
        n = max(1, int(round((b - a) / cell_size)))
        out.append(np.linspace(a, b, n + 1)[1:])
    return np.concatenate(out)


def _nearest_boundary(geometry: SceneGeometry, p: np.ndarray) -> tuple[str, BoundaryKind]:
    _, b = geometry.nearest_boundary(p)
    return b.name, b.kind


def staircase(geometry: SceneGeometry, cell_size: float) -> Staircase:
    """The staircase of the scene's channel domain on a grid of spacing ~`cell_size`
    (module docstring). ValueError for a bad cell_size or a domain that is not a channel
    over a bed (vertical ends, flat top, the bed a function of x)."""
    if not (isinstance(cell_size, (int, float)) and math.isfinite(cell_size) and cell_size > 0):
        raise ValueError(f"cell_size must be a finite number > 0, got {cell_size!r}")
    lay = bed_layout(geometry)
    if lay is None:
        raise ValueError(f"scene {geometry.scene!r}: mesh=staircase needs a channel over a bed "
                         "(vertical ends, a flat top, a bed that is a function of x)")
    bed = lay.bed
    z_lo = float(bed[:, 1].min())
    scale = max(lay.x_right - lay.x_left, lay.top - z_lo)
    tol = 1e-9 * scale
    if cell_size > 0.5 * (lay.top - float(bed[:, 1].max())):
        raise ValueError(f"cell_size = {cell_size!r} m: must be at most half the depth above "
                         f"the bed's highest point, {lay.top - float(bed[:, 1].max()):.6g} m")
    # levels where an end section changes boundary, the floor at both ends, the bed's top
    side_z = {float(pz) for b in geometry.boundaries for px, pz in np.asarray(b.points, float)
              if abs(px - lay.x_left) <= tol or abs(px - lay.x_right) <= tol}
    zs = grid_lines(z_lo, lay.top, side_z | {float(bed[0, 1]), float(bed[-1, 1]),
                                             float(bed[:, 1].max())}, cell_size, tol)
    xs = grid_lines(lay.x_left, lay.x_right, (), cell_size, tol)
    xc, zc = 0.5 * (xs[:-1] + xs[1:]), 0.5 * (zs[:-1] + zs[1:])
    X, Z = np.meshgrid(xc, zc, indexing="ij")
    poly = np.asarray(geometry.domain_polygon, float)
    fluid = points_in_polygon(poly, X.ravel(), Z.ravel()).reshape(X.shape)
    first = np.argmax(fluid, axis=1)
    for i in range(len(xc)):
        if not fluid[i, first[i]:].all():
            raise ValueError(f"scene {geometry.scene!r}: the staircase column at x = "
                             f"{xc[i]:.6g} m is not fluid from its bed up to the top")
    verts = [(xs[0], zs[first[0]])]
    for i in range(len(xc)):
        z = zs[first[i]]
        if verts[-1][1] != z:
            verts.append((xs[i], z))
        verts.append((xs[i + 1], z))
    verts += [(xs[-1], zs[-1]), (xs[0], zs[-1])]
    pts = np.array(verts, float)
    # drop repeated and collinear vertices
    keep = []
    n = len(pts)
    for k in range(n):
        a, b, c = pts[k - 1], pts[k], pts[(k + 1) % n]
        if np.allclose(a, b, atol=tol):
            continue
        if abs((b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])) <= tol * tol:
            continue
        keep.append(b)
    pts = np.array(keep)
    ends = np.array([p for b in geometry.boundaries for p in np.asarray(b.points, float)])
    edges = []
    for a, b in zip(pts, np.roll(pts, -1, axis=0)):
        ab = b - a
        L2 = float(ab @ ab)
        s = (ends - a) @ ab / L2
        off = np.linalg.norm(a + s[:, None] * ab - ends, axis=1)
        cuts = np.unique(s[(off <= 10 * tol) & (s > 1e-9) & (s < 1 - 1e-9)])
        knots = [a, *(a + t * ab for t in cuts), b]
        for p, q in zip(knots[:-1], knots[1:]):
            name, kind = _nearest_boundary(geometry, 0.5 * (p + q))
            edges.append((name, kind, (tuple(map(float, p)), tuple(map(float, q)))))
    return Staircase(xs=xs, zs=zs, first_row=first, polygon=pts, edges=tuple(edges))


def staircase_specs(st: Staircase) -> tuple[list[RegionSpec], list[BoundarySpec]]:
    """The staircase as gmsh input: one region `FLUID_ZONE` (filled per cell centre, so
    its kind is AIR, as the bed mesh's zone) and one BoundarySpec per boundary name."""
    segs: dict[str, list] = {}
    kinds: dict[str, BoundaryKind] = {}
    for name, kind, seg in st.edges:
        segs.setdefault(name, []).append(seg)
        kinds[name] = kind
    region = RegionSpec(FLUID_ZONE, RegionKind.AIR, tuple(map(tuple, st.polygon)))
    return [region], [BoundarySpec(n, kinds[n], tuple(s)) for n, s in segs.items()]


__all__ = ["Staircase", "grid_lines", "staircase", "staircase_specs"]
