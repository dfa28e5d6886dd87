"""Block-structured 2D mesh of a channel over a bed: quads that follow the bed.

For scenes whose fluid domain is a channel -- vertical ends at x_l and x_r, a horizontal
top, and a bed below that is a function of x apart from steep steps (the spillway: the
reservoir floor, the dam's upstream face, the ogee crest, the chute, the basin) -- the
domain is cut into 4-sided blocks, each a transfinite surface with recombined quads:

* columns between the bed's break points: where two regions meet on the bed (the
  reservoir ends at the crest section), the ends of steep runs (bed segments steeper
  than 45 degrees, e.g. the upstream face with the quadrant's R3 / lower R2 arc), kinks
  of more than `KINK_DEGREES` (the chute toe), and the ends of differently named
  boundary pieces;
* in each column, horizontal cuts at the levels where the sides change boundary (the
  inlet's top, the reservoir level) and at the tops of the steps on the column's low
  side; every cut lies above the column's bed;
* the lowest block of a column has the bed as its lower edge (one polyline, the bed's
  own vertices, so the wall is the scene's profile exactly) and a straight upper edge;
  a steep run is the side of the column on its low side.

Along a column: max(round(bed length / cell_size), round(width / cell_size)) cells,
the bed nodes equally spaced in arc length and the nodes of every cut line above them
at the same x (each piece between two nodes is its own one-cell curve), so the grid
lines across the flow are vertical. Up the sides: round(length / cell_size) cells,
made equal on the opposite sides of every block (transfinite interpolation needs it)
by taking the largest count over each chain of sides that must agree (union-find): no
cell is longer than about cell_size, and cells over a high bed (the crest) are flatter
than cell_size, by the ratio of the local depth to the deepest block of the layer. The
lines along the flow follow the bed and flatten linearly to the cut level, so the
cells are non-orthogonal where the bed slopes (up to the chute angle at the chute's
bed, 38.7 degrees at S = 0.8; checkMesh at ci: max 38.3, mean 6.8 degrees, skewness
0.73).

The blocks need not follow the water regions (a reservoir level, a tailwater level
meeting the chute), so the mesh is not conforming: the initial fields are set per cell
from its centre (`foam_cases.initial`), not by cellZone. `bed_layout` returns None for
a domain of another shape (the caller then meshes it unstructured).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from geometry.model import SceneGeometry
from foam_cases.domain import column_domain, domain_tolerance

KINK_DEGREES = 20.0
"""A bed vertex where the direction turns by more than this starts a new column."""

FLUID_ZONE = "fluid"
"""The one cellZone of a bed mesh (the blocks do not follow the water regions)."""


@dataclass(frozen=True)
class BedLayout:
    """The channel's shape: ends, top, bed polyline and its columns and cut levels."""

    x_left: float
    x_right: float
    top: float
    bed: np.ndarray  # (n, 2) from (x_left, z) to (x_right, z)
    columns: tuple[tuple[int, int], ...]  # bed vertex index ranges [i0, i1] of each column
    levels: tuple[tuple[float, ...], ...]  # per column: cut levels, increasing, ending at top
    steps: tuple[tuple[int, int], ...]  # steep runs between columns [i0, i1], one per gap


def _boundary_name_at(geometry: SceneGeometry, p: np.ndarray, tol: float) -> str | None:
    """The boundary within `tol` of the point p (the nearest one), or None."""
    dist, b = geometry.nearest_boundary(p)
    return b.name if b is not None and dist <= tol else None


def _side_breaks(geometry: SceneGeometry, x: float, z0: float, z1: float,
                 tol: float) -> set[float]:
    """Levels strictly between z0 and z1 where a boundary segment on the side x ends."""
    out = set()
    for b in geometry.boundaries:
        for px, pz in np.asarray(b.points, float):
            if abs(px - x) <= tol and z0 + tol < pz < z1 - tol:
                out.add(round(float(pz), 12))
    return out


def bed_layout(geometry: SceneGeometry) -> BedLayout | None:
    """The channel layout of the scene's domain (module docstring), or None when the
    domain is not a channel over a bed (no vertical ends, no flat top, a bed that runs
    backwards, a side boundary change below the bed's top, ...)."""
    poly = np.asarray(geometry.domain_polygon, float)
    tol = domain_tolerance(poly)
    dom = column_domain(geometry)
    if dom is None:
        return None
    bed, top = dom.lower, float(poly[:, 1].max())
    x_l, x_r = dom.x_left, dom.x_right
    # the rest of the polygon: (x_r, top), (x_l, top) -- vertical ends and a flat top
    if len(poly) != len(bed) + 2 or len(dom.upper) != 2 or not np.all(np.abs(dom.upper[:, 1] - top) <= tol):
        return None
    d = np.diff(bed, axis=0)
    if np.any(d[:, 0] < -tol) or len(bed) < 2:
        return None  # the bed runs backwards
    steep = np.abs(d[:, 1]) > np.abs(d[:, 0])
    names = [_boundary_name_at(geometry, 0.5 * (a + b), 10 * tol)
             for a, b in zip(bed[:-1], bed[1:])]
    if any(n is None for n in names):
        return None
    breaks = {0, len(bed) - 1}
    polys = [np.asarray(r.polygon, float) for r in geometry.regions]
    for i in range(1, len(bed) - 1):
        shared = sum(np.min(np.linalg.norm(q - bed[i], axis=1)) <= 10 * tol for q in polys)
        if shared >= 2:
            breaks.add(i)  # where two regions meet on the bed (the reservoir's end at the crest)
        a, b = d[i - 1], d[i]
        turn = math.degrees(abs(math.atan2(a[0] * b[1] - a[1] * b[0], a @ b)))
        if steep[i - 1] != steep[i] or turn > KINK_DEGREES or names[i - 1] != names[i]:
            breaks.add(i)
    breaks = sorted(breaks)
    columns, steps = [], []
    for i0, i1 in zip(breaks[:-1], breaks[1:]):
        if steep[i0:i1].all():
            if not (np.all(d[i0:i1, 1] > 0) or np.all(d[i0:i1, 1] < 0)):
                return None  # a steep run must rise or fall throughout
            steps.append((i0, i1))
        elif not steep[i0:i1].any():
            columns.append((i0, i1))
        else:
            return None
    if not columns:
        return None
    # a step must lie between two columns
    col_of_start = {c[0]: k for k, c in enumerate(columns)}
    col_of_end = {c[1]: k for k, c in enumerate(columns)}
    if any(s0 not in col_of_end or s1 not in col_of_start for s0, s1 in steps):
        return None
    levels = [{top} for _ in columns]
    bed_top = float(bed[:, 1].max())
    for x, (z0, z1) in ((x_l, (bed[0, 1], top)), (x_r, (bed[-1, 1], top))):
        for z in _side_breaks(geometry, x, z0, z1, tol):
            if z <= bed_top + tol:
                return None  # a side break below the bed's top: cannot cut across
            for lv in levels:
                lv.add(z)
    for s0, s1 in steps:
        left, right = col_of_end[s0], col_of_start[s1]
        if bed[s1, 1] > bed[s0, 1]:  # rising: the columns to its left are cut at its top
            for k in range(left + 1):
                levels[k].add(float(bed[s1, 1]))
        else:
            for k in range(right, len(columns)):
                levels[k].add(float(bed[s0, 1]))
    for (i0, i1), lv in zip(columns, levels):
        if min(lv) <= bed[i0:i1 + 1, 1].max() + tol:
            return None
    return BedLayout(x_left=float(x_l), x_right=float(x_r), top=float(top), bed=bed,
                     columns=tuple(columns), levels=tuple(tuple(sorted(lv)) for lv in levels),
                     steps=tuple(steps))


class _UnionFind:
    def __init__(self):
        self.parent: dict[int, int] = {}

    def find(self, a: int) -> int:
        self.parent.setdefault(a, a)
        while self.parent[a] != a:
            self.parent[a] = self.parent[self.parent[a]]
            a = self.parent[a]
        return a

    def union(self, a: int, b: int) -> None:
        self.parent[self.find(a)] = self.find(b)


def add_bed_blocks(layout: BedLayout, geometry: SceneGeometry, cell_size: float) -> list[int]:
    """Build the blocks in the current gmsh model (geo kernel, scene z on gmsh y):
    points, curves (transfinite), surfaces (transfinite, recombined), the physical
    group `FLUID_ZONE` of all surfaces and one physical curve group per boundary name
    (by the curve's midpoint). Returns the surface tags."""
    import gmsh

    geo = gmsh.model.geo
    bed = layout.bed
    scale = max(layout.x_right - layout.x_left, layout.top - float(bed[:, 1].min()))
    tol = 1e-9 * scale
    points: dict[tuple[float, float], int] = {}

    def pt(x: float, z: float) -> int:
        key = (round(x / tol) * tol, round(z / tol) * tol)
        if key not in points:
            points[key] = geo.addPoint(float(x), float(z), 0.0)
        return points[key]

    curves: dict[tuple[int, int], int] = {}
    lengths: dict[int, float] = {}
    mids: dict[int, np.ndarray] = {}

    def curve(xz: np.ndarray) -> int:
        """A curve through the points xz (a line, or one polyline); signed tag from the
        first to the last point, reused (negated) when it exists the other way."""
        xz = np.asarray(xz, float)
        tags = [pt(*p) for p in xz]
        key = (tags[0], tags[-1])
        if key in curves:
            return curves[key]
        if key[::-1] in curves:
            return -curves[key[::-1]]
        c = geo.addLine(*tags) if len(tags) == 2 else geo.addPolyline(tags)
        curves[key] = c
        seg = np.linalg.norm(np.diff(xz, axis=0), axis=1)
        lengths[c] = float(seg.sum())
        k = int(np.searchsorted(np.cumsum(seg), 0.5 * seg.sum()))
        mids[c] = 0.5 * (xz[k] + xz[k + 1])
        return c

    def side(col: int, right: bool) -> list[np.ndarray]:
        """Corner points up the column's side: the bed point, then the steep run (as one
        polyline piece) if the column is on its low side, then the cut levels."""
        i0, i1 = layout.columns[col]
        i = i1 if right else i0
        pieces: list[np.ndarray] = []
        x, z = bed[i]
        for s0, s1 in layout.steps:
            if right and s0 == i and bed[s1, 1] > bed[s0, 1]:
                pieces.append(bed[s0:s1 + 1])
                x, z = bed[s1]
            if not right and s1 == i and bed[s0, 1] > bed[s1, 1]:
                pieces.append(bed[s0:s1 + 1][::-1])
                x, z = bed[s0]
        prev = (x, z) if pieces else tuple(bed[i])
        for lv in layout.levels[col]:
            if lv <= prev[1] + tol:
                continue
            pieces.append(np.array([prev, (x, lv)], float))
            prev = (x, lv)
        return pieces

    uf = _UnionFind()
    single: set[int] = set()  # the pieces between two nodes along a column: one cell each
    blocks = []  # (bottom curves, right, top curves, left, corner points)
    for k, (i0, i1) in enumerate(layout.columns):
        left, right = side(k, False), side(k, True)
        if len(left) != len(right):
            raise RuntimeError(f"bed mesh: column {k} has {len(left)} left and {len(right)} "
                               "right pieces")
        pts = bed[i0:i1 + 1]
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
        width = max(float(rp[-1][0] - lp[-1][0]) for lp, rp in zip(left, right))
        n = max(1, int(round(arc[-1] / cell_size)), int(round(width / cell_size)))
        s_nodes = np.linspace(0.0, arc[-1], n + 1)
        nodes = np.column_stack([np.interp(s_nodes, arc, pts[:, 0]),
                                 np.interp(s_nodes, arc, pts[:, 1])])
        nodes[0], nodes[-1] = pts[0], pts[-1]
        frac = (nodes[:, 0] - nodes[0, 0]) / (nodes[-1, 0] - nodes[0, 0])  # x of the nodes
        bottom = []
        for a0, a1, p0, p1 in zip(s_nodes[:-1], s_nodes[1:], nodes[:-1], nodes[1:]):
            inner = pts[(arc > a0 + tol) & (arc < a1 - tol)]
            c = curve(np.vstack([p0, inner, p1]))
            bottom.append(c)
            single.add(abs(c))
        for lp, rp in zip(left, right):
            r, lf = curve(rp), curve(lp)
            (xl, zl), (xr, _) = lp[-1], rp[-1]
            row = np.column_stack([xl + frac * (xr - xl), np.full(n + 1, zl)])
            row[0], row[-1] = lp[-1], rp[-1]
            top = [curve(row[j:j + 2]) for j in range(n)]
            single.update(abs(c) for c in top)
            corners = [pt(*lp[0]), pt(*rp[0]), pt(*rp[-1]), pt(*lp[-1])]
            blocks.append((bottom, r, [-c for c in reversed(top)], -lf, corners))
            uf.union(abs(r), abs(lf))
            bottom = top
    counts: dict[int, int] = {}
    for c, L in lengths.items():
        if c in single:
            continue
        root = uf.find(c)
        counts[root] = max(counts.get(root, 1), max(1, int(round(L / cell_size))))
    for c in lengths:
        geo.mesh.setTransfiniteCurve(c, 2 if c in single else counts[uf.find(c)] + 1)
    surfaces = []
    for bottom, r, top, lf, corners in blocks:
        loop = geo.addCurveLoop([*bottom, r, *top, lf])
        s = geo.addPlaneSurface([loop])
        geo.mesh.setTransfiniteSurface(s, cornerTags=corners)
        geo.mesh.setRecombine(2, s)
        surfaces.append(s)
    geo.synchronize()
    gmsh.model.addPhysicalGroup(2, surfaces, tag=1, name=FLUID_ZONE)
    owners = {}
    for (a, b), c in curves.items():
        edges = gmsh.model.getAdjacencies(1, c)[0]
        if len(edges) != 1:
            continue  # internal curve
        name = _boundary_name_at(geometry, mids[c], 10 * tol)
        if name is None:
            raise RuntimeError(f"bed mesh: outer curve at {mids[c]} lies on no boundary")
        owners.setdefault(name, []).append(c)
    for tag, (name, cs) in enumerate(sorted(owners.items()), start=2):
        gmsh.model.addPhysicalGroup(1, cs, tag=tag, name=name)
    return surfaces


__all__ = ["BedLayout", "FLUID_ZONE", "KINK_DEGREES", "add_bed_blocks", "bed_layout"]
