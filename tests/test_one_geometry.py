"""One geometry object feeds both solvers (issue 3, first "Done when" bullet).

For every scene the `SceneGeometry` is built ONCE (its gmsh model saved as .msh); from
that one object

* the SPH particles are sampled (`geometry.particles.sample_particles`, spacing dp);
* the OpenFOAM mesh is made (`foam_cases.run.build_mesh`: gmsh extrusion one cell thick,
  gmshToFoam, patch types; cell size = dp, as `benchmarks.scenes.foam_options` runs it,
  or 2 dp for the two biggest meshes -- a conforming mesh holds the same water at any size),
  and the real ``setFields`` runs on the case writer's own ``system/setFieldsDict``
  (`foam_cases.case.set_fields_dict`: alpha.water = 1 in every WATER cellZone); cell
  volumes and centres come from ``postProcess -funcs '(writeCellVolumes
  writeCellCentres)'`` and are read back with foamlib.

Checks, per scene:

* water volume: SPH fluid count x dp^2 against the OpenFOAM cells with alpha.water = 1
  (sum of V / slab thickness), within 2 %; the OpenFOAM water is also the geometry's
  water area to round-off (conforming mesh, alpha only 0 or 1);
* walls, OpenFOAM: the wall patches are exactly the WALL boundaries of the geometry and
  every wall face (its centre from writeCellCentres, and its points) lies on a polyline
  of that name (distance < 1e-9 of the domain size); the faces cover each polyline
  (lengths equal to 1e-7);
* walls, SPH: the first wall layer lies within dp of every wall: from every point of
  every WALL polyline (sampled at dp / 8) and from every OpenFOAM wall-face centre the
  nearest fixed-wall particle is within dp -- tested apart within dp of an OPEN wall end
  (where a wall meets an inlet, outlet or the atmosphere), where the sampler runs the
  band dp/2 past the end; every fluid
  particle is strictly on the fluid side of the walls (signed distance > 0, fluid on the
  polylines' left) and inside the domain polygon (winding number, independent of the
  sampler's crossing rule);
* the checks can fail: the same check functions reject a wall layer moved out by one
  spacing, fluid moved through a wall, and a wet bed whose depth is not a multiple of dp
  (3.6 spacings: the lattice rounds the bed to 4 rows, +4 % of all water).

Resolutions: the dam-break scenes at the `ci` ladder step (50 spacings per column
height), the tank at its `ci` step (25 per depth), the jump at the thesis's dp = gate
opening / 5, the spillway at dp = 5 mm. The spillway is not rectilinear and is meshed
unstructured (quads and a few prisms) -- fine for this geometric test. The measured
figures are printed (``pytest -s``).

Needs OpenFOAM (marker ``openfoam``; FAILS, not skips, when it is missing).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np
import pytest
from foamlib import DimensionSet, FoamFile

from foam_cases.case import ALPHA, CaseFile, CaseSettings, control_dict, fv_schemes, \
    fv_solution, set_fields_dict, write_case
from foam_cases.foamio import read_foam_file
from foam_cases.mesh import FoamMesh
from foam_cases.run import build_mesh
from foam_cases.runner import run_utility
from geometry.dam_break import build_dam_break, build_hydrostatic
from geometry.hydraulic_jump import build_hydraulic_jump
from geometry.model import BoundaryKind, RegionKind, SceneGeometry
from geometry.particles import ParticleKind, SampledParticles, sample_particles
from geometry.spillway import build_spillway_chute

pytestmark = pytest.mark.openfoam

VOLUME_TOL = 0.02  # |SPH / OpenFOAM - 1|, the 2 %
ON_LINE_TOL = 1e-9  # OpenFOAM wall faces on the polylines, relative to the domain size
# covered / polyline length - 1: a sum over hundreds of faces whose points OpenFOAM writes
# with 10 digits (one missing face would be ~ 1e-3)
COVER_TOL = 1e-7


@dataclass(frozen=True)
class SceneSpec:
    build: Callable[[Path], SceneGeometry]
    dp: float
    cells_per_dp: float = 1.0  # OpenFOAM cell size = dp / cells_per_dp
    style: str | None = None  # the mesh style (None: what a run uses)


JANOSI = dict(tank_length=2.0, tank_height=0.3, column_width=0.38, column_height=0.15,
              wet_bed_depth=0.018)  # the Janosi preset, without its gate

SCENES = {
    "lobovsky": SceneSpec(lambda out: build_dam_break(
        tank_length=1.61, tank_height=0.6, column_width=0.6, column_height=0.3,
        out_dir=out), 0.3 / 50),
    "wet_bed": SceneSpec(lambda out: build_dam_break(**JANOSI, out_dir=out), 0.15 / 50, 0.5),
    "hydrostatic": SceneSpec(lambda out: build_hydrostatic(
        tank_length=1.0, tank_height=0.8, water_depth=0.5, out_dir=out), 0.5 / 25),
    "jump_inflow": SceneSpec(lambda out: build_hydraulic_jump(layout="inflow", out_dir=out),
                             0.036 / 5),
    "jump_tank": SceneSpec(lambda out: build_hydraulic_jump(layout="tank", out_dir=out),
                           0.036 / 5),
    # the conforming (unstructured) mesh of the curved bed: a run uses the staircase, whose
    # cells do not follow the bed or the water regions (tests/test_foam_spillway.py checks it)
    "spillway": SceneSpec(lambda out: build_spillway_chute(out_dir=out), 0.005, 0.5, "unstructured"),
}


# ------------------------------------------------------------------ the two sides

@dataclass(frozen=True, eq=False)
class Both:
    """One scene's geometry, its particles and its OpenFOAM mesh with alpha.water."""

    name: str
    geometry: SceneGeometry
    particles: SampledParticles
    mesh: FoamMesh
    alpha: np.ndarray  # (n_cells,)
    volume: np.ndarray  # (n_cells,) [m^3]
    face_centres: dict[str, np.ndarray]  # wall patch -> (n, 3) from writeCellCentres
    face_points: dict[str, list[np.ndarray]]  # wall patch -> per face its points (m, 3)

    @property
    def dp(self) -> float:
        return self.particles.dp

    @property
    def scale(self) -> float:
        poly = np.asarray(self.geometry.domain_polygon, float)
        return float(np.ptp(poly, axis=0).max())

    def walls(self, name: str | None = None) -> list[np.ndarray]:
        return [np.asarray(b.points, float) for b in self.geometry.boundaries_of(BoundaryKind.WALL)
                if name is None or b.name == name]

    def of_kind(self, kind: ParticleKind) -> np.ndarray:
        return self.particles.pos[:, self.particles.kind == kind]


def alpha_field(mesh: FoamMesh) -> CaseFile:
    """0/alpha.water = 0 with a plain condition per patch: setFields only needs the field
    to exist (`foam_cases.case.case_files` cannot write the jump's and the spillway's
    fields yet: it has no inlet / outlet conditions)."""
    return CaseFile(f"0/{ALPHA}", {
        "dimensions": DimensionSet(),
        "internalField": 0.0,
        "boundaryField": {p: {"type": "empty" if t == "empty" else "zeroGradient"}
                          for p, t in mesh.patch_types.items()},
    }, "volScalarField")


def make_both(name: str, root: Path) -> Both:
    spec = SCENES[name]
    geo = spec.build(root / "gmsh")  # the one model: .msh saved, polygons read back
    assert geo.msh_path is not None and geo.msh_path.is_file()
    particles = sample_particles(geo, spec.dp)
    case = root / "case"
    mesh = build_mesh(geo, case, cell_size=spec.dp / spec.cells_per_dp, style=spec.style)
    settings = CaseSettings(end_time=1.0, output_interval=1.0)  # writePrecision 10
    write_case(case, [control_dict(geo, mesh, settings), set_fields_dict(mesh),
                      alpha_field(mesh), fv_schemes(), fv_solution(settings)])
    run_utility(case, "setFields")
    run_utility(case, "postProcess", ["-funcs", "(writeCellVolumes writeCellCentres)",
                                      "-time", "0"], log_name="cellFields")
    alpha = np.asarray(read_foam_file(case / "0" / ALPHA)["internalField"], float)
    volume = np.asarray(read_foam_file(case / "0" / "V")["internalField"], float)
    if alpha.ndim == 0:  # setFields left a uniform field: no water cell at all
        alpha = np.full(mesh.n_cells, float(alpha))
    centres = read_foam_file(case / "0" / "C")["boundaryField"]
    walls = [p for p, t in mesh.patch_types.items() if t == "wall"]
    poly = case / "constant" / "polyMesh"
    points = np.asarray(read_foam_file(poly / "points")[None], float)
    faces = FoamFile(poly / "faces")[None]  # (as_dict deep-copies: slow for big lists)
    ranges = {p: (int(d["startFace"]), int(d["nFaces"]))
              for p, d in read_foam_file(poly / "boundary")[None]}
    return Both(
        name=name, geometry=geo, particles=particles, mesh=mesh, alpha=alpha, volume=volume,
        face_centres={p: np.asarray(centres[p]["value"], float).reshape(-1, 3) for p in walls},
        face_points={p: [points[np.asarray(faces[i], int)]
                         for i in range(ranges[p][0], ranges[p][0] + ranges[p][1])]
                     for p in walls})


_CACHE: dict[str, Both] = {}


def built(name: str, tmp_path_factory) -> Both:
    """Each scene built once per session, shared by all its checks."""
    if name not in _CACHE:
        _CACHE[name] = make_both(name, tmp_path_factory.mktemp(name))
    return _CACHE[name]


@pytest.fixture(params=list(SCENES))
def both(request, openfoam, tmp_path_factory) -> Both:
    return built(request.param, tmp_path_factory)


# ------------------------------------------------------------------ geometry helpers

def segments(polylines: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Start points and end points (m, 2) of all non-degenerate segments."""
    a = np.vstack([p[:-1] for p in polylines])
    b = np.vstack([p[1:] for p in polylines])
    keep = np.hypot(*(b - a).T) > 0
    return a[keep], b[keep]


def distance_to(points: np.ndarray, polylines: list[np.ndarray]) -> np.ndarray:
    """Euclidean distance of points (n, 2) to the union of the polylines."""
    a, b = segments(polylines)
    ab = b - a
    d = np.full(len(points), np.inf)
    for a0, v in zip(a, ab):
        t = np.clip((points - a0) @ v / (v @ v), 0.0, 1.0)
        d = np.minimum(d, np.hypot(*(points - a0 - t[:, None] * v).T))
    return d


def signed_distance(points: np.ndarray, polylines: list[np.ndarray]) -> np.ndarray:
    """Distance to the nearest polyline, positive on its LEFT (the fluid side by the
    geometry's convention); at a vertex the sign comes from the bisector of the two
    segments' normals (the 2D pseudo-normal, exact for the nearest vertex)."""
    best = np.full(len(points), np.inf)
    sign = np.zeros(len(points))
    for pl in polylines:
        seg = np.diff(pl, axis=0)
        ok = np.hypot(*seg.T) > 0
        a, seg = pl[:-1][ok], seg[ok]
        unit = seg / np.hypot(*seg.T)[:, None]
        normal = np.column_stack([-unit[:, 1], unit[:, 0]])  # left normal
        closed = len(a) > 2 and np.allclose(pl[0], pl[-1])
        for j, (a0, v, n) in enumerate(zip(a, seg, normal)):
            t = (points - a0) @ v / (v @ v)
            tc = np.clip(t, 0.0, 1.0)
            rel = points - a0 - tc[:, None] * v
            d = np.hypot(*rel.T)
            nrm = np.broadcast_to(n, points.shape).copy()
            for end, side in ((t <= 0.0, j - 1), (t >= 1.0, j + 1)):
                if 0 <= side < len(a) or closed:
                    nrm[end] = n + normal[side % len(a)]
            s = np.sign(np.einsum("ij,ij->i", rel, nrm))
            closer = d < best
            best[closer], sign[closer] = d[closer], s[closer]
    return best * sign


def winding_inside(poly: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Points strictly inside a closed polygon by the winding number (summed angles)."""
    rel = poly[None, :, :] - points[:, None, :]
    nxt = np.roll(rel, -1, axis=1)
    ang = np.arctan2(rel[..., 0] * nxt[..., 1] - rel[..., 1] * nxt[..., 0],
                     np.einsum("ijk,ijk->ij", rel, nxt))
    return np.abs(ang.sum(axis=1)) > math.pi


def nearest(points: np.ndarray, cloud: np.ndarray, chunk: int = 2048) -> np.ndarray:
    """Distance from each point (n, 2) to the nearest point of the cloud (m, 2)."""
    out = np.empty(len(points))
    for s in range(0, len(points), chunk):
        p = points[s:s + chunk]
        d2 = ((p[:, None, :] - cloud[None, :, :]) ** 2).sum(axis=2)
        out[s:s + chunk] = np.sqrt(d2.min(axis=1))
    return out


def _shoelace(poly: np.ndarray) -> float:
    x, z = poly[:, 0], poly[:, 1]
    return 0.5 * float(np.dot(x, np.roll(z, -1)) - np.dot(z, np.roll(x, -1)))


def along(polylines: list[np.ndarray], step: float) -> np.ndarray:
    """Points along every segment, end points included, at most `step` apart."""
    pts = []
    for a, b in zip(*segments(polylines)):
        n = max(1, math.ceil(math.dist(a, b) / step))
        s = np.linspace(0.0, 1.0, n + 1)[:, None]
        pts.append(a + s * (b - a))
    return np.vstack(pts)


# ------------------------------------------------------------------ measured figures

def water_areas(b: Both) -> tuple[float, float]:
    """(SPH fluid count x dp^2, OpenFOAM sum of V with alpha = 1 / thickness) [m^2]."""
    sph = b.particles.count(ParticleKind.FLUID) * b.dp ** 2
    foam = float(b.volume[b.alpha == 1.0].sum()) / b.mesh.thickness
    return sph, foam


def open_ends(b: Both) -> np.ndarray:
    """End points (k, 2) of the WALL polylines that no other WALL polyline shares: where a
    wall meets an inlet, an outlet or the atmosphere (the sampler adds no cap there)."""
    walls = b.walls()
    ends = [pl[i] for pl in walls if not np.allclose(pl[0], pl[-1]) for i in (0, -1)]
    tol = 1e-9 * b.scale
    out = [e for e in ends
           if sum(np.hypot(*(pl - e).T).min() <= tol for pl in walls) == 1]
    return np.array(out).reshape(-1, 2)


_GAPS: dict[str, tuple[float, float, float]] = {}


def sph_wall_gap(b: Both, wall: np.ndarray | None = None) -> tuple[float, float, float]:
    """Largest distance to the nearest fixed-wall particle, in units of dp, from the
    points of the WALL polylines (sampled at dp / 8) (a) farther than dp from an open end,
    (b) within dp of an open end, and (c) from the OpenFOAM wall-face centres."""
    if wall is None:
        if b.name not in _GAPS:
            _GAPS[b.name] = sph_wall_gap(b, b.of_kind(ParticleKind.FIXED_WALL).T)
        return _GAPS[b.name]
    pts = along(b.walls(), b.dp / 8)
    line = nearest(pts, wall)
    ends = open_ends(b)
    near_end = (nearest(pts, ends) < b.dp) if len(ends) else np.zeros(len(pts), bool)
    faces = nearest(np.vstack(list(b.face_centres.values()))[:, [0, 2]], wall)
    inner = float(line[~near_end].max()) / b.dp
    at_ends = float(line[near_end].max()) / b.dp if near_end.any() else 0.0
    return inner, at_ends, float(faces.max()) / b.dp


def fluid_side(b: Both, fluid: np.ndarray | None = None) -> tuple[float, bool]:
    """(min signed distance of the fluid particles to the walls / dp, all inside the
    domain polygon by winding number)."""
    fluid = b.of_kind(ParticleKind.FLUID).T if fluid is None else fluid
    sd = signed_distance(fluid, b.walls())
    poly = np.asarray(b.geometry.domain_polygon, float)
    inside = np.concatenate([winding_inside(poly, fluid[s:s + 4096])
                             for s in range(0, len(fluid), 4096)])
    return float(sd.min()) / b.dp, bool(inside.all())


def face_offsets(b: Both) -> dict[str, tuple[float, float, float]]:
    """Per wall patch: the max distance of its face centres and of its face points to the
    same-named WALL polylines, relative to the domain size, and the worst
    |covered length / length - 1| over those polylines (a face belongs to the polyline
    its centre lies on; a wall face is a 2D wall segment extruded in y, so its covered
    length is the distance between its two (x, z) ends)."""
    out = {}
    tol = ON_LINE_TOL * b.scale
    for patch, centres in b.face_centres.items():
        lines = b.walls(patch)
        xz = centres[:, [0, 2]]
        dc = distance_to(xz, lines).max()
        dpnt = distance_to(np.vstack(b.face_points[patch])[:, [0, 2]], lines).max()
        width = np.array([np.hypot(*np.ptp(f[:, [0, 2]], axis=0))
                          for f in b.face_points[patch]])
        cover = 0.0
        for pl in lines:
            on = distance_to(xz, [pl]) <= tol
            a, e = segments([pl])
            length = float(np.hypot(*(e - a).T).sum())
            cover = max(cover, abs(float(width[on].sum()) / length - 1.0))
        out[patch] = (dc / b.scale, dpnt / b.scale, cover)
    return out


# ------------------------------------------------------------------ tests

def test_openfoam_water_is_the_geometry_water(both):
    b = both
    assert set(np.unique(b.alpha)) <= {0.0, 1.0}  # conforming: a cell is water or air
    water_zones = {z for z, k in b.mesh.zones.items() if k == RegionKind.WATER}
    assert water_zones == {r.name for r in b.geometry.regions_of(RegionKind.WATER)}
    _, foam = water_areas(b)
    assert foam == pytest.approx(b.geometry.water_area, rel=1e-9)
    assert b.volume.sum() / b.mesh.thickness == pytest.approx(
        abs(_shoelace(np.asarray(b.geometry.domain_polygon, float))), rel=1e-9)


def test_water_volumes_agree(both):
    b = both
    sph, foam = water_areas(b)
    rel = sph / foam - 1.0
    print(f"\n{b.name}: dp = {b.dp:.5g} m, {b.particles.count(ParticleKind.FLUID)} fluid "
          f"particles, {b.mesh.n_cells} cells ({int(np.sum(b.alpha == 1))} water): "
          f"SPH {sph:.6g} m^2, OpenFOAM {foam:.6g} m^2, SPH / OpenFOAM - 1 = {rel:+.3%}")
    assert abs(rel) <= VOLUME_TOL, (b.name, sph, foam)


def test_openfoam_wall_faces_lie_on_the_wall_polylines(both):
    b = both
    assert set(b.face_centres) == {w.name for w in b.geometry.boundaries_of(BoundaryKind.WALL)}
    offsets = face_offsets(b)
    print(f"\n{b.name}: OpenFOAM wall faces (max centre, point distance / domain size; "
          f"max |covered / polyline length - 1|): " + ", ".join(
              f"{p} {c:.1e}, {q:.1e}; {cov:.1e}" for p, (c, q, cov) in offsets.items()))
    for patch, (centre, point, cover) in offsets.items():
        assert centre < ON_LINE_TOL and point < ON_LINE_TOL, (patch, centre, point)
        assert cover < COVER_TOL, (patch, cover)
        y = b.face_centres[patch][:, 1]
        np.testing.assert_allclose(y, 0.5 * b.mesh.thickness, rtol=1e-9)


def test_sph_wall_layer_within_dp_of_the_walls(both):
    """Along every wall (but its last dp before an open end) and at every OpenFOAM wall
    face the nearest fixed-wall particle is within dp."""
    b = both
    inner, at_ends, faces = sph_wall_gap(b)
    print(f"\n{b.name}: nearest fixed-wall particle, max along the WALL polylines "
          f"{inner:.3f} dp (within dp of an open end {at_ends:.3f} dp), from the OpenFOAM "
          f"wall-face centres {faces:.3f} dp")
    assert inner <= 1.0 and faces <= 1.0, (b.name, inner, faces)


@pytest.mark.parametrize("both", SCENES, indirect=True)
def test_sph_wall_layer_reaches_the_open_ends(both):
    """The same within dp of an open wall end (a wall meeting an inlet, an outlet or the
    atmosphere): the wall particles reach the end of the wall."""
    b = both
    _, at_ends, _ = sph_wall_gap(b)
    assert at_ends <= 1.0, (b.name, at_ends, open_ends(b).tolist())


def test_sph_fluid_stays_on_the_fluid_side(both):
    b = both
    gap, inside = fluid_side(b)
    print(f"\n{b.name}: fluid particles, min signed distance to the walls {gap:.3f} dp, "
          f"all inside the domain: {inside}")
    assert inside and gap > 0.0, (b.name, gap)
    wall = b.of_kind(ParticleKind.FIXED_WALL).T
    assert not winding_inside(np.asarray(b.geometry.domain_polygon, float), wall).any()


def test_the_checks_can_fail(openfoam, tmp_path_factory):
    """The same measures reject a wall layer one spacing out, fluid pushed through a
    wall, and the lattice rounding of a wet bed 3.6 spacings deep."""
    b = built("lobovsky", tmp_path_factory)
    wall = b.of_kind(ParticleKind.FIXED_WALL).T
    L = 1.61
    out = wall.copy()  # every layer one spacing further out (away from the tank centre)
    out[:, 0] += np.where(wall[:, 0] < 0.0, -b.dp, np.where(wall[:, 0] > L, b.dp, 0.0))
    out[:, 1] -= np.where(wall[:, 1] < 0.0, b.dp, 0.0)
    line, ends, faces = sph_wall_gap(b, out)
    assert line > 1.0 and ends > 1.0 and faces > 1.0, (line, ends, faces)
    fluid = b.of_kind(ParticleKind.FLUID).T - (b.dp, 0.0)  # the first column into the wall
    gap, inside = fluid_side(b, fluid)
    assert gap < 0.0 and not inside, (gap, inside)

    wet = built("wet_bed", tmp_path_factory)
    coarse = sample_particles(wet.geometry, 0.005)  # the bed 0.018 m = 3.6 dp deep
    rel = coarse.count(ParticleKind.FLUID) * 0.005 ** 2 / water_areas(wet)[1] - 1.0
    print(f"\nchecks fail: wall layer out by dp -> gap {line:.2f} dp / {faces:.2f} dp; fluid "
          f"shifted by dp -> signed distance {gap:.2f} dp; wet bed at dp = 5 mm -> "
          f"SPH / OpenFOAM - 1 = {rel:+.2%}")
    assert abs(rel) > VOLUME_TOL, rel
