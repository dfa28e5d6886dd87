"""Small helpers around the gmsh Python API: the gmsh model is the single source of truth.

A scene builder describes its 2D geometry as named polygons (`RegionSpec`) and named
boundary segments (`BoundarySpec`); `build_scene_model` turns them into one gmsh model
with the built-in ``gmsh.model.geo`` kernel, meshes it, writes the ``.msh`` file and then
reads the polygons and polylines of the returned `Region`/`Boundary` objects BACK FROM
THE GMSH MODEL (points, curves, oriented surface boundaries, physical groups), so what the
SPH sampler sees and what OpenFOAM meshes come from the same entities.

Conventions
-----------
* Scenes live in the x-z plane; gmsh's y axis carries z (gmsh z = 0).
* Shared edges: every polygon vertex and boundary-segment end point becomes one gmsh
  point (coincident within ``tol`` are merged), every polygon edge is split at all
  points lying on it (T-junctions), and one gmsh line is created per pair of points and
  reused (with a negative tag) by the neighbouring surface. Adjacent regions therefore
  share curves and the mesh is conforming across water/air interfaces.
* Physical groups: each region is a physical surface named after the region, each
  boundary a physical curve named after the boundary; the gmsh lines that belong to a
  boundary are those lying on one of its segments. Physical tags are unique across
  dimensions (surfaces 1..n, curves n+1..), because gmshToFoam keys names by tag.
  Internal interfaces (water/air) get no group; an outer curve (one bounded by exactly
  one surface) without a group is an error (it would become OpenFOAM's defaultFaces).
* Extracted region polygons are counter-clockwise, not closed, with collinear vertices
  removed and starting at the vertex with the smallest (z, x). Only the outer loop of a
  surface is kept (holes are not supported).
* Extracted boundaries: the curves of one physical group are chained into polylines;
  each CONNECTED chain is a separate `Boundary` entry with the same name (so a boundary
  made of two disconnected pieces appears twice in `SceneGeometry.boundaries`). A
  polyline is oriented with the fluid (a non-SOLID region) on its LEFT, i.e. it follows
  the counter-clockwise boundary of the fluid domain (a curve that touches only a solid,
  e.g. the bed under a gate, follows the domain's boundary); a closed chain repeats its
  first point at the end. Collinear interior vertices are removed.
* The ``.msh`` file is MSH 2.2 (what gmshToFoam reads), written atomically: to a
  temporary ``.<name>.<pid>.tmp.msh`` in the same folder, then `os.replace`.

gmsh is a process-wide singleton: sessions do not nest and are not thread-safe.
"""
from __future__ import annotations

import math
import os
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator, Sequence

import numpy as np

from geometry.model import Boundary, BoundaryKind, Region, RegionKind

Point2 = tuple[float, float]


@dataclass(frozen=True)
class RegionSpec:
    """Input for one region: a simple polygon [(x, z), ...] (any orientation, not closed)."""

    name: str
    kind: RegionKind
    polygon: tuple[Point2, ...]
    velocity: tuple[float, float] = (0.0, 0.0)
    travel: float = float("inf")


@dataclass(frozen=True)
class BoundarySpec:
    """Input for one named boundary: straight segments ((x0, z0), (x1, z1)) it covers."""

    name: str
    kind: BoundaryKind
    segments: tuple[tuple[Point2, Point2], ...]


@dataclass(frozen=True, eq=False)
class ExtractedModel:
    """What `build_scene_model` read back from the gmsh model."""

    regions: tuple[Region, ...]
    boundaries: tuple[Boundary, ...]
    domain_polygon: np.ndarray  # outer loop of the union of all surfaces, CCW
    msh_path: Path | None
    n_nodes: int = 0  # mesh statistics (0 when not meshed)
    n_elements_2d: int = 0


@contextmanager
def gmsh_session(model_name: str = "spillbench") -> Iterator[None]:
    """Initialise gmsh quietly (General.Terminal = 0), add a model, finalise on exit."""
    import gmsh

    if gmsh.isInitialized():
        raise RuntimeError("gmsh is already initialised: gmsh sessions cannot nest")
    gmsh.initialize(readConfigFiles=False, interruptible=False)
    try:
        gmsh.option.setNumber("General.Terminal", 0)
        gmsh.model.add(model_name)
        yield
    finally:
        gmsh.finalize()


def polygon_area(poly: np.ndarray) -> float:
    """Signed shoelace area of an (n, 2) polygon (positive when counter-clockwise)."""
    x, z = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1)))


def default_mesh_size(regions: Sequence[RegionSpec]) -> float:
    """min(width, height) of the bounding box of all regions / 20: coarse and fast."""
    pts = np.array([p for r in regions for p in r.polygon], dtype=float)
    ext = pts.max(axis=0) - pts.min(axis=0)
    return float(ext.min()) / 20.0


def add_planar_model(regions: Sequence[RegionSpec], boundaries: Sequence[BoundarySpec],
                     *, mesh_size: float, tol: float | None = None) -> None:
    """Build regions and boundaries in the current gmsh model (see module conventions)."""
    import gmsh

    geo = gmsh.model.geo
    allpts = np.array([p for r in regions for p in r.polygon], dtype=float)
    scale = float(np.abs(allpts).max()) if allpts.size else 1.0
    tol = 1e-9 * max(scale, 1.0) if tol is None else tol

    coords: list[Point2] = []
    tags: list[int] = []

    def point(p: Point2) -> int:
        for c, t in zip(coords, tags):
            if abs(c[0] - p[0]) <= tol and abs(c[1] - p[1]) <= tol:
                return t
        coords.append((float(p[0]), float(p[1])))
        tags.append(geo.addPoint(float(p[0]), float(p[1]), 0.0, mesh_size))
        return tags[-1]

    polys = []
    for r in regions:
        poly = np.asarray(r.polygon, dtype=float)
        if poly.ndim != 2 or poly.shape[0] < 3 or poly.shape[1] != 2:
            raise ValueError(f"region {r.name!r}: polygon must have >= 3 (x, z) vertices")
        area = polygon_area(poly)
        if abs(area) <= tol * tol:
            raise ValueError(f"region {r.name!r}: degenerate polygon (area {area})")
        polys.append(poly if area > 0 else poly[::-1])
    for poly in polys:
        for p in poly:
            point(tuple(p))
    for b in boundaries:
        for a, c in b.segments:
            point(a), point(c)
    xy = np.array(coords)

    lines: dict[tuple[int, int], int] = {}

    def line(ta: int, tb: int) -> int:
        key = (min(ta, tb), max(ta, tb))
        if key not in lines:
            lines[key] = geo.addLine(*key)  # created from key[0] to key[1]
        return lines[key] if ta == key[0] else -lines[key]

    surfaces = []
    for r, poly in zip(regions, polys):
        loop = []
        for a, c in zip(poly, np.roll(poly, -1, axis=0)):
            d = c - a
            t = ((xy - a) @ d) / float(d @ d)
            dist = np.abs((xy[:, 0] - a[0]) * d[1] - (xy[:, 1] - a[1]) * d[0]) / math.hypot(*d)
            on = np.nonzero((dist <= tol) & (t > 1e-12) & (t < 1 - 1e-12))[0]
            chain = [point(tuple(a))] + [tags[i] for i in on[np.argsort(t[on])]] + [point(tuple(c))]
            loop += [line(p, q) for p, q in zip(chain[:-1], chain[1:])]
        surfaces.append(geo.addPlaneSurface([geo.addCurveLoop(loop)]))
    geo.synchronize()

    for i, (r, s) in enumerate(zip(regions, surfaces), start=1):
        gmsh.model.addPhysicalGroup(2, [s], tag=i, name=r.name)
    next_tag = len(regions) + 1
    assigned: set[int] = set()
    for b in boundaries:
        members = []
        for (ta, tb), ltag in lines.items():
            pa, pb = xy[tags.index(ta)], xy[tags.index(tb)]
            if any(_on_segment(pa, s0, s1, tol) and _on_segment(pb, s0, s1, tol)
                   for s0, s1 in b.segments):
                members.append(ltag)
        if not members:
            raise ValueError(f"boundary {b.name!r}: its segments cover no curve of the model")
        gmsh.model.addPhysicalGroup(1, sorted(members), tag=next_tag, name=b.name)
        next_tag += 1
        assigned.update(members)
    for (ta, tb), ltag in lines.items():
        if len(gmsh.model.getAdjacencies(1, ltag)[0]) == 1 and ltag not in assigned:
            (xa, za), (xb, zb) = xy[tags.index(ta)], xy[tags.index(tb)]
            raise ValueError(f"outer curve ({xa:g}, {za:g}) -> ({xb:g}, {zb:g}) belongs to "
                             "no boundary: every outer curve needs a boundary name")


def _on_segment(p: np.ndarray, a: Point2, b: Point2, tol: float) -> bool:
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    L2 = float(d @ d)
    t = float((p - a) @ d) / L2
    cross = abs((p[0] - a[0]) * d[1] - (p[1] - a[1]) * d[0]) / math.sqrt(L2)
    return cross <= tol and -1e-12 <= t <= 1 + 1e-12


def mesh_and_write(path: str | Path, *, recombine: bool = False) -> tuple[int, int]:
    """Mesh the current model in 2D and write it atomically as MSH 2.2.

    Returns (number of nodes, number of 2D elements).
    """
    import gmsh

    if recombine:
        gmsh.option.setNumber("Mesh.RecombineAll", 1)
        gmsh.option.setNumber("Mesh.Algorithm", 8)
    gmsh.model.mesh.generate(2)
    write_msh_atomic(path)
    n_nodes = len(gmsh.model.mesh.getNodes()[0])
    n_el = sum(len(t) for t in gmsh.model.mesh.getElements(2)[1])
    return n_nodes, n_el


def write_msh_atomic(path: str | Path) -> Path:
    """Write the current mesh as MSH 2.2 to `path` (must end in .msh) via a temp file."""
    import gmsh

    path = Path(path)
    if path.suffix != ".msh":
        raise ValueError(f"msh path must end in .msh, got {str(path)!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.stem}.{os.getpid()}.tmp.msh")
    gmsh.option.setNumber("Mesh.MshFileVersion", 2.2)
    try:
        gmsh.write(str(tmp))
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


# ---------------------------------------------------------------- extraction from gmsh

def _xy(ptag: int) -> tuple[float, float]:
    import gmsh

    v = gmsh.model.getValue(0, ptag, [])
    return float(v[0]), float(v[1])


def _ends(signed_curve: int) -> tuple[int, int]:
    import gmsh

    (_, a), (_, b) = gmsh.model.getBoundary([(1, signed_curve)], combined=False,
                                            oriented=True, recursive=False)
    return abs(a), abs(b)


def _chains(segs: list[tuple[int, int]]) -> list[tuple[list[int], bool]]:
    """Chain oriented point-tag segments into (point tags, closed) polylines."""
    succ: dict[int, int] = {}
    for a, b in segs:
        if a in succ:
            raise ValueError(f"curves branch at point {_xy(a)}: cannot chain into a polyline")
        succ[a] = b
    ends = set(succ.values())
    key = lambda t: (_xy(t)[1], _xy(t)[0])  # noqa: E731 -- lowest, then leftmost
    used: set[int] = set()

    def follow(start: int) -> list[int]:
        chain, cur = [start], start
        while cur in succ and cur not in used:
            used.add(cur)
            cur = succ[cur]
            chain.append(cur)
        return chain

    out = [(follow(h), False) for h in sorted((a for a in succ if a not in ends), key=key)]
    while len(used) < len(succ):
        out.append((follow(min((a for a in succ if a not in used), key=key)), True))
    return out


def _simplify(pts: np.ndarray, closed: bool, tol: float = 1e-9) -> np.ndarray:
    """Drop vertices where the polyline goes straight on (collinear, same direction)."""
    keep = []
    n = len(pts)
    for i in range(n):
        if not closed and i in (0, n - 1):
            keep.append(i)
            continue
        a, b, c = pts[i - 1], pts[i], pts[(i + 1) % n]
        u, v = b - a, c - b
        cross = u[0] * v[1] - u[1] * v[0]
        if abs(cross) > tol * math.hypot(*u) * math.hypot(*v) or u @ v < 0:
            keep.append(i)
    return pts[keep]


def _polygon_from_curves(signed: list[int]) -> np.ndarray:
    """Outer loop (largest area) of the oriented curves, CCW, from the lowest-left vertex."""
    loops = [c for c, closed in _chains([_ends(s) for s in signed]) if closed]
    polys = [np.array([_xy(t) for t in c[:-1]]) for c in loops]
    poly = max(polys, key=lambda p: abs(polygon_area(p)))
    if polygon_area(poly) < 0:
        poly = poly[::-1]
    poly = _simplify(poly, closed=True)
    start = min(range(len(poly)), key=lambda i: (poly[i, 1], poly[i, 0]))
    return np.roll(poly, -start, axis=0)


def extract_regions(specs: Sequence[RegionSpec]) -> tuple[Region, ...]:
    """Regions from the physical surfaces of the current model; kinds/motion from specs."""
    import gmsh

    meta = {r.name: r for r in specs}
    out = []
    for dim, ptag in gmsh.model.getPhysicalGroups(2):
        name = gmsh.model.getPhysicalName(dim, ptag)
        signed = []
        for s in gmsh.model.getEntitiesForPhysicalGroup(dim, ptag):
            signed += [c for _, c in gmsh.model.getBoundary([(2, int(s))], combined=False,
                                                           oriented=True)]
        spec = meta[name]
        out.append(Region(name=name, kind=spec.kind, polygon=_polygon_from_curves(signed),
                          velocity=tuple(map(float, spec.velocity)), travel=float(spec.travel)))
    return tuple(out)


def extract_domain_polygon() -> np.ndarray:
    """Outer boundary of the union of all surfaces (water + air + solids), CCW."""
    import gmsh

    surfs = gmsh.model.getEntities(2)
    signed = [c for _, c in gmsh.model.getBoundary(surfs, combined=True, oriented=True)]
    return _polygon_from_curves(signed)


def extract_boundaries(specs: Sequence[BoundarySpec],
                       solid_regions: Sequence[str] = ()) -> tuple[Boundary, ...]:
    """Boundaries from the physical curves of the current model, fluid on the left."""
    import gmsh

    solid_surfs = set()
    for dim, ptag in gmsh.model.getPhysicalGroups(2):
        if gmsh.model.getPhysicalName(dim, ptag) in solid_regions:
            solid_surfs.update(int(s) for s in gmsh.model.getEntitiesForPhysicalGroup(dim, ptag))
    sign_in: dict[int, dict[int, int]] = {}  # surface -> {curve: orientation in its loop}
    for _, s in gmsh.model.getEntities(2):
        sign_in[s] = {abs(c): (1 if c > 0 else -1) for _, c in
                      gmsh.model.getBoundary([(2, s)], combined=False, oriented=True)}
    kinds = {b.name: b.kind for b in specs}
    out = []
    for dim, ptag in gmsh.model.getPhysicalGroups(1):
        name = gmsh.model.getPhysicalName(dim, ptag)
        segs = []
        for c in map(int, gmsh.model.getEntitiesForPhysicalGroup(dim, ptag)):
            up = [int(s) for s in gmsh.model.getAdjacencies(1, c)[0]]
            fluid = [s for s in up if s not in solid_surfs]
            if fluid:
                sign = sign_in[fluid[0]][c]
            elif up:  # touches only solids, e.g. the bed under a gate: domain on the left
                sign = sign_in[up[0]][c]
            else:
                sign = 1
            segs.append(_ends(sign * c))
        for chain, closed in _chains(segs):
            pts = _simplify(np.array([_xy(t) for t in chain]), closed=False)
            out.append(Boundary(name=name, kind=kinds[name], points=pts))
    return tuple(out)


def build_scene_model(regions: Sequence[RegionSpec], boundaries: Sequence[BoundarySpec], *,
                      mesh_size: float | None = None, msh_path: str | Path | None = None,
                      recombine: bool = False, model_name: str = "spillbench"
                      ) -> ExtractedModel:
    """Build the gmsh model, read the geometry back from it, mesh + write if `msh_path`.

    Meshing is skipped when `msh_path` is None (nothing would read the mesh).
    """
    h = default_mesh_size(regions) if mesh_size is None else float(mesh_size)
    if not h > 0:
        raise ValueError(f"mesh_size must be > 0, got {mesh_size!r}")
    solids = [r.name for r in regions if r.kind == RegionKind.SOLID]
    with gmsh_session(model_name):
        add_planar_model(regions, boundaries, mesh_size=h)
        regs = extract_regions(regions)
        bnds = extract_boundaries(boundaries, solid_regions=solids)
        domain = extract_domain_polygon()
        n_nodes = n_el = 0
        path = None
        if msh_path is not None:
            path = Path(msh_path)
            n_nodes, n_el = mesh_and_write(path, recombine=recombine)
    return ExtractedModel(regions=regs, boundaries=bnds, domain_polygon=domain,
                          msh_path=path, n_nodes=n_nodes, n_elements_2d=n_el)
