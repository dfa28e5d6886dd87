"""A 2D scene as an OpenFOAM mesh one cell thick: gmsh extrusion -> gmshToFoam -> patch types.

The scene's gmsh model is rebuilt from its `SceneGeometry` with geometry's own builder
(`geometry.gmsh_model.add_planar_model`: same points, shared curves, boundary names)
at the requested cell size, meshed with quadrilaterals and extruded one layer with
recombination, which gives hexahedra (prisms where a triangle survives):

* structured (`MeshStyle.STRUCTURED`, chosen when every region is rectilinear --
  edges along x or z, as in the dam-break and tank scenes): the regions are cut into
  rectangles by the grid of all their vertex coordinates (pieces of one region keep
  its name), each rectangle a transfinite surface with round(length / cell_size)
  cells along each side; the mesh is orthogonal;
* staircase (`MeshStyle.STAIRCASE`, chosen for a curved or sloping bed, the spillway,
  or a curved gate lip, the jump's tank layout): the domain replaced by its staircase
  on a Cartesian grid of spacing about cell_size (a cell whose centre lies outside the
  domain, below the bed or inside the gate, is solid, the wall follows the cell faces;
  `foam_cases.staircase`), then meshed as the structured style: orthogonal; one
  cellZone ``fluid``, initial fields per cell centre;
* bed-following (`MeshStyle.BED`, only on request: interFoam v1912 blows up on its
  sheared cells, see below): 4-sided transfinite blocks whose lower edges follow the bed and whose
  upper edges are straight (`foam_cases.bed_mesh`); the mesh does not follow every
  water region (one cellZone ``fluid``, `ExtrudedMesh.conforming` False), so the
  initial fields are set per cell centre;
* unstructured (`MeshStyle.UNSTRUCTURED`, any other polygon): Frontal-Delaunay for
  quads with recombination.

interFoam v1912 and non-orthogonal meshes (measured 2026-12-15, see docs/openfoam.md):

* with ``corrected`` snGrad / laplacian schemes a tank at rest on gmsh's unstructured
  quads (cell 0.02 m, non-orthogonality up to 35 degrees, the level on a mesh line)
  blows up in ~20 steps; with ``limited corrected 0.33`` (`foam_cases.case.fv_schemes`)
  or ``uncorrected`` it stays at rest (max Co 1.6e-9 after 0.3 s). The explicit
  non-orthogonal correction acts on p_rgh and rho, which jump at the free surface. On
  an orthogonal mesh the correction is zero, so the rectilinear cases are unchanged.
* OpenFOAM's own damBreak tutorial blows up too once its points are moved IN THE PLANE
  by 1 % of a cell (front/back exactly planar; non-orthogonality max 1.2 degrees;
  `scripts/foam_perturbed_dambreak.py`), with or without surface tension, gravity or
  interface compression, and so does interIsoFoam: the installed v1912 solvers fail on
  any non-orthogonal cells under a free surface; it is not spillbench's set-up;
* a free surface that crosses sheared cells still blows up within 2-3 steps, whatever
  the non-orthogonal treatment (corrected with 2 correctors, limited, uncorrected),
  momentum predictor, outer correctors, skew-corrected interpolation, least-squares
  gradients, surface tension or hRef: on the spillway's bed mesh, a still level at
  z = 0.25 m (through the sheared crest/chute block) reaches 1300 m/s in the air after
  one step, only in the sheared block, while the same level on the reservoir's and
  basin's orthogonal blocks stays put, and a still level on a mesh line (z = the cut
  level) stays at rest (max Co 8.8e-8 after 0.05 s).

Coordinates: gmsh carries the scene's z on its y axis (geometry convention); the
extruded mesh is rotated so that OpenFOAM sees the scene in the x-z plane, one cell
thick in y (0 <= y <= thickness), gravity along -z.

Physical groups of the extruded model (tags unique over all dimensions, because
gmshToFoam keys names by tag):

* one volume per region, named after the region -> a cellZone (``water_column``,
  ``air``, ...), which setFields uses for the initial alpha.water;
* one surface group per boundary name, the extrusion of its curves -> a patch;
* ``front`` (y = 0) and ``back`` (y = thickness) -> ``empty`` patches.

A SOLID region (the lifting gate) is meshed as cells like any other region (its
cellZone holds air at t = 0); its MOVING_WALL curves lie between it and the fluid,
so they are internal faces and become no patch (a moving wall on the domain boundary
is refused). `foam_cases.gate` makes it solid with a momentum sink.

After gmshToFoam the patch types in constant/polyMesh/boundary are set from the
boundary kinds (`PATCH_TYPES`) with foamlib.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path

import numpy as np

from geometry.gmsh_model import BoundarySpec, RegionSpec, add_planar_model, gmsh_session, \
    write_msh_atomic
from geometry.model import BoundaryKind, RegionKind, SceneGeometry
from geometry.particles import points_in_polygon
from foam_cases.bed_mesh import FLUID_ZONE, add_bed_blocks, bed_layout
from foam_cases.foamio import read_foam_file, write_foam_file
from foam_cases.gate import unsupported_solids
from foam_cases.domain import column_domain
from foam_cases.staircase import staircase, staircase_specs

FRONT = "front"
BACK = "back"
PATCH_TYPES = {
    BoundaryKind.WALL: "wall",
    BoundaryKind.MOVING_WALL: "wall",
    BoundaryKind.INLET: "patch",
    BoundaryKind.OUTLET: "patch",
    BoundaryKind.ATMOSPHERE: "patch",
}
"""OpenFOAM patch type of each boundary kind; front and back are ``empty``."""


class MeshStyle(StrEnum):
    """How the 2D scene is meshed (see the module docstring)."""

    STRUCTURED = "structured"
    STAIRCASE = "staircase"
    BED = "bed"
    UNSTRUCTURED = "unstructured"


@dataclass(frozen=True)
class ExtrudedMesh:
    """What `write_extruded_msh` wrote: the .msh file and its groups."""

    msh_path: Path
    thickness: float
    zones: dict[str, RegionKind]  # cellZone name -> what fills it at t = 0
    patches: dict[str, BoundaryKind | None]  # patch name -> kind (None: front/back)
    n_hex: int
    n_prism: int
    style: MeshStyle = MeshStyle.STRUCTURED

    @property
    def n_cells(self) -> int:
        return self.n_hex + self.n_prism

    @property
    def conforming(self) -> bool:
        """True when the cellZones are the scene's regions (a cell is all water or all
        air at t = 0); False for a bed or staircase mesh (initial fields from the cell
        centres)."""
        return self.style not in (MeshStyle.BED, MeshStyle.STAIRCASE)


@dataclass(frozen=True)
class FoamMesh:
    """An OpenFOAM polyMesh made from a scene (constant/polyMesh of `case_dir`)."""

    case_dir: Path
    cell_size: float
    thickness: float
    n_cells: int
    zones: dict[str, RegionKind]
    patch_types: dict[str, str]  # name -> wall / patch / empty
    patch_kinds: dict[str, BoundaryKind | None] = field(default_factory=dict)
    patch_faces: dict[str, int] = field(default_factory=dict)
    conforming: bool = True  # cellZones are the scene's regions (see ExtrudedMesh)

    @property
    def y_mid(self) -> float:
        """The mid-plane of the one-cell-thick slab, where probes sample."""
        return 0.5 * self.thickness


def check_supported(geometry: SceneGeometry) -> None:
    """Raise NotImplementedError for what the OpenFOAM cases do not model yet: scenes
    that are not 2D, and moving walls / solid bodies other than one lifting gate
    (`foam_cases.gate`: a rectangle lifted straight up, modelled as a penalized solid)."""
    if geometry.dim != 2:
        raise NotImplementedError(f"scene {geometry.scene!r}: only 2D scenes (dim = 2) have an "
                                  f"OpenFOAM case so far, got dim = {geometry.dim}")
    reasons = unsupported_solids(geometry)
    if reasons:
        raise NotImplementedError(
            f"scene {geometry.scene!r}: the OpenFOAM case models only one lifting gate (an "
            "axis-aligned rectangle moving straight up, GateSpec) as a moving solid: "
            + "; ".join(reasons) + "; run it with the SPH solver")


def _specs(geometry: SceneGeometry) -> tuple[list[RegionSpec], list[BoundarySpec]]:
    """RegionSpec / BoundarySpec rebuilt from the extracted polygons and polylines."""
    regions = [RegionSpec(r.name, r.kind, tuple(map(tuple, np.asarray(r.polygon, float))),
                          velocity=r.velocity, travel=r.travel) for r in geometry.regions]
    segments: dict[str, list] = {}
    kinds: dict[str, BoundaryKind] = {}
    for b in geometry.boundaries:
        pts = [tuple(p) for p in np.asarray(b.points, float)]
        segments.setdefault(b.name, []).extend(zip(pts[:-1], pts[1:]))
        kinds[b.name] = b.kind
    bounds = [BoundarySpec(name, kinds[name], tuple(segs)) for name, segs in segments.items()]
    return regions, bounds


def _rectilinear(poly: np.ndarray, tol: float) -> bool:
    d = np.roll(poly, -1, axis=0) - poly
    return bool(np.all((np.abs(d[:, 0]) <= tol) | (np.abs(d[:, 1]) <= tol)))


def _merged(values: np.ndarray, tol: float) -> np.ndarray:
    v = np.sort(values)
    keep = np.concatenate([[True], np.diff(v) > tol])
    return v[keep]


def rectangle_pieces(regions: list[RegionSpec], points: np.ndarray | None = None,
                     tol: float = 1e-9) -> tuple[list[RegionSpec], dict[str, str]] | None:
    """Rectilinear regions cut into rectangles by the grid of all vertex coordinates
    and of `points` (e.g. the ends of boundary segments), so that no piece has a
    T-junction: neighbouring pieces share whole edges and every piece has exactly 4
    corner points. Returns the pieces and {piece name: region name}; None if a region
    is not rectilinear."""
    polys = [np.asarray(r.polygon, float) for r in regions]
    scale = max(float(np.abs(np.concatenate(polys)).max()), 1.0)
    tol = tol * scale
    if not all(_rectilinear(p, tol) for p in polys):
        return None
    pts = np.concatenate(polys + ([np.asarray(points, float).reshape(-1, 2)]
                                  if points is not None else []))
    xs = _merged(pts[:, 0], tol)
    zs = _merged(pts[:, 1], tol)
    pieces, owner = [], {}
    for x0, x1 in zip(xs[:-1], xs[1:]):
        for z0, z1 in zip(zs[:-1], zs[1:]):
            cx, cz = np.array([0.5 * (x0 + x1)]), np.array([0.5 * (z0 + z1)])
            hits = [r for r, p in zip(regions, polys) if points_in_polygon(p, cx, cz)[0]]
            if not hits:
                continue  # outside the domain
            r = hits[0]
            name = f"{r.name}#{len(pieces)}"
            owner[name] = r.name
            pieces.append(RegionSpec(name, r.kind, ((x0, z0), (x1, z0), (x1, z1), (x0, z1)),
                                     velocity=r.velocity, travel=r.travel))
    return pieces, owner


def cut_points(bounds: list[BoundarySpec], bands: tuple[tuple[float, float], ...] = ()
               ) -> np.ndarray:
    """Where the structured mesher cuts the regions besides their own vertices: the ends
    of the boundary segments, and a point on every finite band top (so that each piece
    lies in one band)."""
    cuts = _ends(bounds)
    if bands:
        x0 = float(cuts[:, 0].min())
        cuts = np.concatenate([cuts, [(x0, z) for z, _ in bands if math.isfinite(z)]])
    return cuts


def structured_pieces(geometry: SceneGeometry, bands: tuple[tuple[float, float], ...] = ()
                      ) -> tuple[list[RegionSpec], dict[str, str]] | None:
    """The rectangles the structured mesher meshes (`rectangle_pieces` of the scene's
    regions at `cut_points`), and {piece: region}; None if a region is not rectilinear.
    The gate's rows (`foam_cases.gate.gate_of`) are cut from the same pieces."""
    regions, bounds = _specs(geometry)
    return rectangle_pieces(regions, cut_points(bounds, check_bands(bands)))


def mesh_style(value) -> MeshStyle | None:
    """A mesh style from its name (None or "auto": chosen by the scene's shape);
    ValueError naming the allowed values otherwise."""
    if value is None or value == "auto":
        return None
    try:
        return MeshStyle(value)
    except ValueError:
        raise ValueError(f"mesh = {value!r}: must be one of auto, "
                         + ", ".join(m.value for m in MeshStyle)) from None


def _ends(bounds: list[BoundarySpec]) -> np.ndarray:
    return np.array([p for b in bounds for seg in b.segments for p in seg], float)


def check_bands(bands) -> tuple[tuple[float, float], ...]:
    """Vertical bands as ((z_top, factor), ...) with z_top increasing and factor > 0
    (z_top None or inf: up to the top; `bands_record` writes it as None, since JSON has
    no infinity); ValueError naming the entry otherwise."""
    out = []
    for i, band in enumerate(bands or ()):
        try:
            z_top, factor = (math.inf if v is None else float(v) for v in band)
        except (TypeError, ValueError):
            raise ValueError(f"bands[{i}] = {band!r}: must be a pair (z_top [m], cell height "
                             "factor)") from None
        if math.isnan(z_top) or not (math.isfinite(factor) and factor > 0):
            raise ValueError(f"bands[{i}] = {band!r}: z_top must be a number (inf: up to "
                             "the top) and the factor finite and > 0")
        if out and z_top <= out[-1][0]:
            raise ValueError(f"bands[{i}]: z_top {z_top!r} must be above the previous band's "
                             f"{out[-1][0]!r}")
        out.append((z_top, factor))
    return tuple(out)


def bands_record(bands) -> list[list[float | None]]:
    """Bands as JSON-safe lists: [[z_top, factor], ...], None for an infinite top."""
    return [[z if math.isfinite(z) else None, f] for z, f in check_bands(bands)]


def band_factor(bands: tuple[tuple[float, float], ...], z: float) -> float:
    """The cell height factor at level z: that of the first band whose top is above z
    (1 above the last band's top)."""
    for z_top, factor in bands:
        if z < z_top:
            return factor
    return 1.0


def _make_transfinite(cell_size: float, bands: tuple[tuple[float, float], ...] = (),
                      grid: tuple[np.ndarray, np.ndarray] | None = None) -> None:
    """Every curve split into round(length / cell_size) (>= 1) equal cells, every
    surface transfinite (the pieces are rectangles with 4 corners). With `bands`, a
    vertical curve (the pieces are cut at the band tops, so each lies in one band) gets
    cells of height cell_size * its band's factor instead. With `grid` (xs, zs: a
    staircase's grid lines), a curve gets one cell per grid interval it spans, so the
    mesh is the staircase's grid (the keys' intervals are not all cell_size long)."""
    import gmsh

    geo = gmsh.model.geo
    for _, c in gmsh.model.getEntities(1):
        (_, a), (_, b) = gmsh.model.getBoundary([(1, c)], oriented=False)
        pa = gmsh.model.getValue(0, abs(a), [])
        pb = gmsh.model.getValue(0, abs(b), [])
        size = cell_size
        vertical = abs(pa[0] - pb[0]) <= 1e-9 * max(1.0, abs(pa[0]))  # gmsh y = scene z
        if bands and vertical:
            size = cell_size * band_factor(bands, 0.5 * (pa[1] + pb[1]))
        n = max(1, int(round(math.dist(pa, pb) / size)))
        if grid is not None:
            lines, lo, hi = (grid[1], *sorted((pa[1], pb[1]))) if vertical else \
                (grid[0], *sorted((pa[0], pb[0])))
            half = 0.5 * float(np.diff(lines).min())  # gmsh's points are not bit-exact
            n = max(1, int(np.sum((lines > lo + half) & (lines <= hi + half))))
        geo.mesh.setTransfiniteCurve(c, n + 1)
    for _, s in gmsh.model.getEntities(2):
        geo.mesh.setTransfiniteSurface(s)
    geo.synchronize()


def _group_entities(dim: int) -> dict[int, str]:
    """{entity tag: physical name} of the physical groups of dimension `dim`."""
    import gmsh

    out = {}
    for d, tag in gmsh.model.getPhysicalGroups(dim):
        name = gmsh.model.getPhysicalName(d, tag)
        for e in gmsh.model.getEntitiesForPhysicalGroup(d, tag):
            out[int(e)] = name
    return out


def write_extruded_msh(geometry: SceneGeometry, path: str | Path, *, cell_size: float,
                       thickness: float | None = None,
                       style: MeshStyle | None = None,
                       bands: tuple[tuple[float, float], ...] = ()) -> ExtrudedMesh:
    """Mesh the scene with quads of size `cell_size`, extrude one layer of `thickness`
    (default `cell_size`) in y, write MSH 2.2 to `path` (atomically).

    style (a MeshStyle or its name; None or "auto": by shape): None picks STRUCTURED
    when every region is rectilinear, else STAIRCASE when the domain lies between two
    vertical ends, a bed and a ceiling (`foam_cases.domain.column_domain`: a channel
    over a curved bed, a tank behind a round-lipped gate), else UNSTRUCTURED; BED (bed-following,
    non-orthogonal: interFoam v1912 blows up on it) only when asked for; asking for
    STRUCTURED, STAIRCASE or BED on other shapes is a ValueError.

    bands ((z_top, factor), ...; structured meshes only): vertical grading -- below the
    first z_top the cells are cell_size * factor high, and so on up, cell_size above the
    last top (the cells stay cell_size long in x). The regions are cut at every z_top so
    that each piece lies in one band; e.g. finer cells across a thin jet and taller ones
    in the air above a channel's water.
    """
    import gmsh

    check_supported(geometry)
    if not cell_size > 0:
        raise ValueError(f"cell_size must be > 0, got {cell_size!r}")
    t = float(cell_size if thickness is None else thickness)
    if not t > 0:
        raise ValueError(f"thickness must be > 0, got {thickness!r}")
    if style is not None and not isinstance(style, MeshStyle):
        style = mesh_style(style)
    bands = check_bands(bands)
    regions, bounds = _specs(geometry)
    split = structured_pieces(geometry, bands) if style in (None, MeshStyle.STRUCTURED) else None
    if style == MeshStyle.STRUCTURED and split is None:
        raise ValueError(f"scene {geometry.scene!r}: style structured needs rectilinear regions")
    if bands and split is None:
        raise ValueError(f"scene {geometry.scene!r}: vertical bands need a structured mesh "
                         "(rectilinear regions)")
    stair = style == MeshStyle.STAIRCASE or (style is None and split is None
                                              and column_domain(geometry) is not None)
    grid = None
    if stair:  # the default for a curved bed or gate lip (see the module docstring)
        steps = staircase(geometry, float(cell_size))
        grid = (steps.xs, steps.zs)
        regions, bounds = staircase_specs(steps)
        split = rectangle_pieces(regions, _ends(bounds))
    kinds = {b.name: b.kind for b in bounds}
    owner = {r.name: r.name for r in regions}
    layout = bed_layout(geometry) if split is None and style != MeshStyle.UNSTRUCTURED else None
    if style == MeshStyle.BED and layout is None:
        raise ValueError(f"scene {geometry.scene!r}: style bed needs a channel over a bed "
                         "(vertical ends, a flat top, a bed that is a function of x)")
    region_kind = {r.name: r.kind for r in regions}
    if split is not None:
        regions, owner = split
        used = MeshStyle.STAIRCASE if stair else MeshStyle.STRUCTURED
    elif layout is not None:
        owner = {FLUID_ZONE: FLUID_ZONE}
        region_kind = {FLUID_ZONE: RegionKind.AIR}  # not by zone: set from cell centres
        used = MeshStyle.BED
    else:
        used = MeshStyle.UNSTRUCTURED
    with gmsh_session(f"{geometry.scene}_foam"):
        if used == MeshStyle.BED:
            add_bed_blocks(layout, geometry, float(cell_size))
        else:
            add_planar_model(regions, bounds, mesh_size=float(cell_size))
        surf_name = {s: owner[n] for s, n in _group_entities(2).items()}
        curve_name = _group_entities(1)
        gmsh.model.removePhysicalGroups()
        for name in set(owner) | set(curve_name.values()):
            gmsh.model.removePhysicalName(name)
        base = sorted(surf_name)
        geo = gmsh.model.geo
        if used in (MeshStyle.STRUCTURED, MeshStyle.STAIRCASE):
            _make_transfinite(float(cell_size), bands, grid)
        for s in base:
            geo.mesh.setRecombine(2, s)
        gmsh.option.setNumber("Mesh.Algorithm", 8)  # Frontal-Delaunay for quads
        gmsh.option.setNumber("Mesh.RecombineAll", 1)
        geo.extrude([(2, s) for s in base], 0.0, 0.0, t, numElements=[1], recombine=True)
        geo.synchronize()

        zone_vols: dict[str, list[int]] = {}
        for _, v in gmsh.model.getEntities(3):
            below = [int(s) for s in gmsh.model.getAdjacencies(3, v)[1]]
            src = [s for s in below if s in surf_name]
            if len(src) != 1:
                raise RuntimeError(f"extruded volume {v} does not come from one scene surface")
            zone_vols.setdefault(surf_name[src[0]], []).append(v)
        patch_surfs: dict[str, list[int]] = {}
        tops = []
        for _, s in gmsh.model.getEntities(2):
            if s in surf_name:
                continue
            up = gmsh.model.getAdjacencies(2, s)[0]
            named = [curve_name[abs(int(c))] for c in gmsh.model.getAdjacencies(2, s)[1]
                     if abs(int(c)) in curve_name]
            if len(up) != 1:
                continue  # an internal face (water/air interface): no patch
            if named:
                patch_surfs.setdefault(named[0], []).append(s)
            else:
                tops.append(s)
        tag = 1
        zones = {}
        for name, vols in zone_vols.items():
            gmsh.model.addPhysicalGroup(3, vols, tag=tag, name=name)
            zones[name] = region_kind[name]
            tag += 1
        moving = sorted(n for n in patch_surfs if kinds[n] == BoundaryKind.MOVING_WALL)
        if moving:  # a gate face on the domain boundary would become a fixed wall
            raise NotImplementedError(
                f"scene {geometry.scene!r}: moving wall {moving} lies on the domain boundary; "
                "the gate model (foam_cases.gate) needs its faces inside the mesh")
        patches: dict[str, BoundaryKind | None] = {}
        for name, surfs in patch_surfs.items():
            gmsh.model.addPhysicalGroup(2, sorted(surfs), tag=tag, name=name)
            patches[name] = kinds[name]
            tag += 1
        # extrusion runs along gmsh +z: base surfaces at gmsh z = 0, tops at z = t
        gmsh.model.addPhysicalGroup(2, sorted(tops), tag=tag, name=FRONT)
        gmsh.model.addPhysicalGroup(2, base, tag=tag + 1, name=BACK)
        patches[FRONT] = patches[BACK] = None
        gmsh.model.mesh.generate(3)
        # rotate: (x, y, z)_gmsh -> (x, t - z, y): scene z up, slab 0 <= y <= t,
        # base (gmsh z = 0) at y = t (back), tops at y = 0 (front)
        gmsh.model.mesh.affineTransform([1, 0, 0, 0, 0, 0, -1, t, 0, 1, 0, 0])
        counts = {}
        for etype in gmsh.model.mesh.getElementTypes(3):
            name = gmsh.model.mesh.getElementProperties(etype)[0]
            counts[name.split()[0]] = len(gmsh.model.mesh.getElementsByType(etype)[0])
        other = set(counts) - {"Hexahedron", "Prism"}
        if other:
            raise RuntimeError(f"extrusion produced unexpected 3D elements {sorted(other)}")
        msh = write_msh_atomic(path)
    return ExtrudedMesh(msh_path=Path(msh), thickness=t, zones=zones, patches=patches,
                        n_hex=counts.get("Hexahedron", 0), n_prism=counts.get("Prism", 0),
                        style=used)


def patch_type(kind: BoundaryKind | None) -> str:
    return "empty" if kind is None else PATCH_TYPES[kind]


def set_patch_types(case_dir: str | Path, types: dict[str, str]) -> dict[str, int]:
    """Set ``type`` of each patch in constant/polyMesh/boundary (foamlib); return the
    face count of every patch. KeyError names a patch the mesh lacks; a patch of the
    mesh not in `types` (e.g. defaultFaces) with faces is an error."""
    path = Path(case_dir) / "constant" / "polyMesh" / "boundary"
    entries = read_foam_file(path)[None]
    present = {name for name, _ in entries}
    missing = set(types) - present
    if missing:
        raise KeyError(f"{path}: patches {sorted(missing)} missing (have {sorted(present)})")
    new, faces = [], {}
    for name, d in entries:
        d = dict(d)
        faces[name] = int(d["nFaces"])
        if name not in types:
            if faces[name]:
                raise ValueError(f"{path}: patch {name!r} ({faces[name]} faces) comes from no "
                                 "boundary of the scene")
            continue  # an empty leftover (0 faces): dropped, startFaces stay valid
        d["type"] = types[name]
        d.pop("physicalType", None)
        if types[name] == "wall":
            d["inGroups"] = ["wall"]
        new.append((name, d))
    write_foam_file(path, {None: new}, class_="polyBoundaryMesh",
                    location="constant/polyMesh", object_="boundary")
    return {name: faces[name] for name, _ in new}


def count_cells(case_dir: str | Path) -> int:
    """nCells from the ``note`` of constant/polyMesh/owner (as written by OpenFOAM)."""
    path = Path(case_dir) / "constant" / "polyMesh" / "owner"
    with open(path, "rb") as f:
        head = f.read(4096).decode(errors="replace")
    m = re.search(r"nCells:\s*(\d+)", head)
    if not m:
        raise ValueError(f"{path}: no nCells in its header note")
    return int(m.group(1))


def read_points(case_dir: str | Path) -> np.ndarray:
    """(n_points, 3) mesh points from constant/polyMesh/points."""
    poly = Path(case_dir) / "constant" / "polyMesh"
    return np.asarray(read_foam_file(poly / "points")[None], float).reshape(-1, 3)


def patch_face_centres(case_dir: str | Path, patch: str) -> np.ndarray:
    """(n_faces, 3) centres of the faces of `patch`, in the patch's face order (the
    order of its ``value`` lists), from constant/polyMesh/{boundary, faces, points}:
    the mean of each face's points (exact for the planar quads of the extruded mesh,
    parallelograms). KeyError names a patch the mesh lacks."""
    poly = Path(case_dir) / "constant" / "polyMesh"
    boundary = dict(read_foam_file(poly / "boundary")[None])
    if patch not in boundary:
        raise KeyError(f"{poly / 'boundary'}: no patch {patch!r} (have {sorted(boundary)})")
    start, n = int(boundary[patch]["startFace"]), int(boundary[patch]["nFaces"])
    points = read_points(case_dir)
    faces = read_foam_file(poly / "faces")[None][start:start + n]
    return np.array([points[np.asarray(f, np.int64)].mean(axis=0) for f in faces],
                    float).reshape(n, 3)
