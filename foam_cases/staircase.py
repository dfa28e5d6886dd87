"""Staircase (orthogonal) version of a domain with a curved bed or ceiling, on a Cartesian grid.

interFoam v1912 blows up on non-orthogonal cells under a free surface (docs/openfoam.md), so a curved crest, a sloping chute or a round gate lip cannot be meshed with
body-following quads. The staircase keeps every cell a rectangle: the fluid domain (a
`ColumnDomain`: vertical ends, a bed below -- the spillway's crest and chute -- and a
ceiling above -- a flat top, or the jump tank's top and the round-lipped gate hanging
into the flow) is laid on a grid of spacing about `cell_size`, every cell whose centre
lies outside the domain polygon (below the bed, inside the gate) is solid and dropped,
and the walls follow the cell faces. Every column must be fluid in one run of cells
(from its bed row up to its ceiling row), and neighbouring columns must share a row.

Grid lines (`grid_lines`): x from the inlet end to the outlet end, z from the lowest
bed point to the highest ceiling point, each interval between two *key* coordinates
split into round(length / cell_size) equal cells, so the keys lie on grid lines
exactly (`_grid_keys`): in z the levels where the end sections change boundary (the
reservoir floor and level, the inlet's top, a tank's top), the basin floor, the bed's
highest point (the spillway crest, so the staircase crest has the crest's elevation,
not a level up to half a cell off, which would change the head over it by up to 5 %),
the ceiling's lowest point (the gate's lip: the opening under it is exact) and its
horizontal runs; in x the two ends and the ceiling's vertical runs (the gate's faces).
Spacing in each interval is within a few per cent of `cell_size`.

The staircase polygon runs along the bed (horizontal treads at the lower face of each
column's lowest fluid cell, vertical risers between columns), up the outlet end, along
the ceiling (the upper face of each column's highest fluid cell) and down the inlet
end. Its edges are split at the end points of the scene's boundary segments that lie on
them (the inlet's top), and each piece takes the name and kind of the scene boundary
nearest its midpoint (bed treads and risers: the walls; under the lip: the gate; the
ends and the top lie on their own boundaries): `staircase_specs`.

The polygon is rectilinear with its vertices on grid lines, so the structured mesher of
`foam_cases.mesh` (rectangle pieces, each transfinite) meshes it orthogonally; the
region is one cellZone (`foam_cases.bed_mesh.FLUID_ZONE`) and the initial alpha.water,
U and p_rgh are set per cell centre, as on the bed mesh.

What it costs: a curved wall is displaced by up to half a cell normal to itself (area-
preserving on average, since a cell is solid exactly when its centre is outside), the
crest is a flat tread a few cells wide instead of the WES curve (the flow over it is
then that of a slightly broad-crested, stepped weir, measured in docs/openfoam.md), and the
round lip a stepped one whose lowest tread is the opening's exact height.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from geometry.gmsh_model import BoundarySpec, RegionSpec
from geometry.model import BoundaryKind, RegionKind, SceneGeometry
from geometry.particles import points_in_polygon
from foam_cases.bed_mesh import FLUID_ZONE
from foam_cases.domain import ColumnDomain, column_domain


@dataclass(frozen=True)
class Staircase:
    """The staircase domain: grid lines, each column's lowest and highest fluid row, the
    polygon (counter-clockwise, vertices on grid lines) and its named edges."""

    xs: np.ndarray  # (nx + 1,) grid lines in x
    zs: np.ndarray  # (nz + 1,) grid lines in z
    first_row: np.ndarray  # (nx,) index of each column's lowest fluid cell
    polygon: np.ndarray  # (m, 2)
    edges: tuple[tuple[str, BoundaryKind, tuple[tuple[float, float], tuple[float, float]]], ...]
    last_row: np.ndarray  # (nx,) index of each column's highest fluid cell

    @property
    def n_cells(self) -> int:
        return int(np.sum(self.last_row - self.first_row + 1))

    @property
    def area(self) -> float:
        """Fluid area: the sum of the fluid cells' areas."""
        dx = np.diff(self.xs)
        return float(np.sum(dx * (self.zs[self.last_row + 1] - self.zs[self.first_row])))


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


def _grid_keys(geometry: SceneGeometry, dom: ColumnDomain, tol: float) -> tuple[set, set]:
    """The coordinates the staircase's grid lines must pass through (module docstring):
    z -- the levels where an end section changes boundary (and the floor and top at
    each end), the bed's highest point, the ceiling's lowest point and its horizontal
    runs; x -- the ceiling's vertical runs (a gate's faces)."""
    ends = {float(pz) for b in geometry.boundaries for px, pz in np.asarray(b.points, float)
            if abs(px - dom.x_left) <= tol or abs(px - dom.x_right) <= tol}
    up = dom.upper
    d = np.diff(up, axis=0)
    flat = np.abs(d[:, 1]) <= tol
    upright = np.abs(d[:, 0]) <= tol
    zkeys = ends | {float(dom.lower[0, 1]), float(dom.lower[-1, 1]),
                    float(dom.lower[:, 1].max()), float(up[:, 1].min())}
    zkeys |= {float(z) for z in up[:-1][flat, 1]}
    xkeys = {float(x) for x in up[:-1][upright, 0]}
    return zkeys, xkeys


def staircase(geometry: SceneGeometry, cell_size: float) -> Staircase:
    """The staircase of the scene's domain on a grid of spacing ~`cell_size` (module
    docstring). ValueError for a bad cell_size or a domain whose columns are not fluid
    in one contiguous run each (a channel over a bed, or one with a gate hanging into it)."""
    if not (isinstance(cell_size, (int, float)) and math.isfinite(cell_size) and cell_size > 0):
        raise ValueError(f"cell_size must be a finite number > 0, got {cell_size!r}")
    dom = column_domain(geometry)
    if dom is None:
        raise ValueError(f"scene {geometry.scene!r}: mesh=staircase needs a domain between two "
                         "vertical ends, a bed below and a ceiling above (a channel over a "
                         "bed, a tank with a gate)")
    z_lo, z_hi = float(dom.lower[:, 1].min()), float(dom.upper[:, 1].max())
    scale = max(dom.x_right - dom.x_left, z_hi - z_lo)
    tol = 1e-9 * scale
    gap = float(dom.upper[:, 1].min()) - float(dom.lower[:, 1].max())
    if cell_size > 0.5 * gap:
        raise ValueError(f"cell_size = {cell_size!r} m: must be at most half the depth between "
                         f"the bed's highest and the ceiling's lowest point, {gap:.6g} m")
    zkeys, xkeys = _grid_keys(geometry, dom, tol)
    zs = grid_lines(z_lo, z_hi, zkeys, cell_size, tol)
    xs = grid_lines(dom.x_left, dom.x_right, xkeys, cell_size, tol)
    xc, zc = 0.5 * (xs[:-1] + xs[1:]), 0.5 * (zs[:-1] + zs[1:])
    X, Z = np.meshgrid(xc, zc, indexing="ij")
    poly = np.asarray(geometry.domain_polygon, float)
    fluid = points_in_polygon(poly, X.ravel(), Z.ravel()).reshape(X.shape)
    first = np.argmax(fluid, axis=1)
    last = len(zc) - 1 - np.argmax(fluid[:, ::-1], axis=1)
    for i in range(len(xc)):
        if not fluid[i, first[i]:last[i] + 1].all() or not fluid[i].any():
            raise ValueError(f"scene {geometry.scene!r}: the staircase column at x = "
                             f"{xc[i]:.6g} m is not fluid in one run from its bed up")
        if i and max(first[i - 1], first[i]) > min(last[i - 1], last[i]):
            raise ValueError(f"scene {geometry.scene!r}: the staircase columns at x = "
                             f"{xc[i - 1]:.6g} and {xc[i]:.6g} m share no fluid row (a gap "
                             "closed at this cell size)")
    verts = [(xs[0], zs[first[0]])]
    for i in range(len(xc)):  # the bed, left to right
        z = zs[first[i]]
        if verts[-1][1] != z:
            verts.append((xs[i], z))
        verts.append((xs[i + 1], z))
    for i in reversed(range(len(xc))):  # the ceiling, right to left
        z = zs[last[i] + 1]
        if verts[-1] != (xs[i + 1], z):
            verts.append((xs[i + 1], z))
        verts.append((xs[i], z))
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
    return Staircase(xs=xs, zs=zs, first_row=first, polygon=pts, edges=tuple(edges),
                     last_row=last)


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


__all__ = ["ColumnDomain", "Staircase", "column_domain", "grid_lines", "staircase",
           "staircase_specs"]
