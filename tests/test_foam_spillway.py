"""The spillway chute in OpenFOAM: the bed-following block mesh, the held-level inlet,
and the ci run against the WES crest rating.

* no OpenFOAM needed: the channel layout of the spillway's domain
  (`foam_cases.bed_mesh.bed_layout`), the extruded bed mesh (hexahedra only, wall nodes
  on the WES / quadrant / chute profile, no cell edge longer than the cell size, at
  least 3 cells across the lossless toe depth d1), the held-level inlet's boundary
  conditions (static pressure of the reservoir level, as the tailwater outlet);
* the staircase mesh, the default (`foam_cases.staircase`): orthogonal, every wall face
  on a grid line, within one cell of the analytic bed both ways, the initial water
  within 2 % of the scene's water area;
* OpenFOAM needed, slow: the ci run (3 cells across d1, 4 s, last 1.5 s) on the
  staircase: stable with the head within 3 %; its crest flow rate against the WES
  rating q = C He^1.5 (5 %) is a strict xfail with the measured figure (the bed-
  following mesh blows up within the first steps on interFoam v1912, see
  docs/openfoam.md).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from foam_cases.bed_mesh import FLUID_ZONE, bed_layout
from foam_cases.boundaries import OpenBoundaries, bc
from foam_cases.initial import region_fields
from foam_cases.mesh import MeshStyle, mesh_style, write_extruded_msh
from foam_cases.staircase import staircase
from geometry.gmsh_model import polygon_area
from geometry.model import BoundaryKind, RegionKind
from geometry.spillway import build_spillway_chute, upstream_quadrant, wes_profile

from ci_runs import ci_run, window_bound
from gmsh_helpers import group_quads, open_msh

G = 9.81
RHO_W, RHO_A = 1000.0, 1.0


@pytest.fixture(scope="module")
def spillway():
    return build_spillway_chute()


def bed_curve(d: dict) -> np.ndarray:
    """The spillway's bed from its defining formulas, densely (not from its polyline):
    the vertical face, the USACE quadrant (`upstream_quadrant` with many points), the
    WES profile, the chute of slope S to the toe, the basin floor."""
    hd, zc = d["head"], d["crest_z"]
    xt, zt = d["tangent_point"]
    quad = upstream_quadrant(hd, 4000) + (0.0, zc)
    face = np.column_stack([np.full(200, quad[0, 0]), np.linspace(d["reservoir_floor_z"],
                                                                  quad[0, 1], 200)])
    xs = np.linspace(0.0, xt, 4000)
    wes = np.column_stack([xs, zc + wes_profile(xs, hd)])
    s = np.linspace(0.0, 1.0, 4000)[:, None]
    chute = (1 - s) * np.array([xt, zt]) + s * np.array([d["toe_x"], 0.0])
    basin = np.column_stack([np.linspace(d["toe_x"], d["end_x"], 4000), np.zeros(4000)])
    return np.vstack([face, quad, wes, chute, basin])


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    t = float(np.clip((p - a) @ ab / (ab @ ab), 0.0, 1.0))
    return float(np.hypot(*(a + t * ab - p)))


def distance_to(curve: np.ndarray, pts: np.ndarray) -> np.ndarray:
    return np.array([np.min(np.hypot(*(curve - p).T)) for p in pts])


def test_spillway_domain_is_a_channel_over_a_bed(spillway):
    lay = bed_layout(spillway)
    d = spillway.parameters["derived"]
    assert lay is not None
    assert math.isclose(lay.x_left, d["inlet_x"]) and math.isclose(lay.x_right, d["end_x"])
    assert math.isclose(lay.top, d["height"])
    # columns: reservoir floor | quadrant to the crest | crest to the toe | basin
    starts = [float(lay.bed[i0, 0]) for i0, _ in lay.columns]
    assert len(lay.columns) == 4 and len(lay.steps) == 1
    assert math.isclose(starts[0], d["inlet_x"]) and math.isclose(starts[2], 0.0, abs_tol=1e-12)
    assert math.isclose(starts[3], d["toe_x"], rel_tol=1e-9)
    # every column is cut at the reservoir level (the inlet's top); the reservoir's
    # column also at the top of the upstream face's steep part
    assert all(math.isclose(lv[0 if k else 1], d["reservoir_level"])
               for k, lv in enumerate(lay.levels))
    s0, s1 = lay.steps[0]
    assert lay.bed[s0, 1] == pytest.approx(0.0) and lay.bed[s1, 1] > d["face_top"][1]


def test_bed_mesh_follows_the_profile(spillway, tmp_path):
    import gmsh

    d = spillway.parameters["derived"]
    dp = d["d1_lossless"] / 3  # ci
    ext = write_extruded_msh(spillway, tmp_path / "s.msh", cell_size=dp, style="bed")
    assert ext.style == MeshStyle.BED and not ext.conforming
    assert ext.n_prism == 0 and ext.zones == {FLUID_ZONE: RegionKind.AIR}
    assert ext.patches == {"walls": BoundaryKind.WALL, "inlet": BoundaryKind.INLET,
                           "outlet": BoundaryKind.OUTLET, "atmosphere": BoundaryKind.ATMOSPHERE,
                           "front": None, "back": None}
    with open_msh(ext.msh_path) as groups:
        _, xyz = gmsh.model.mesh.getNodesForPhysicalGroup(*groups["walls"])
        quads = group_quads(groups["front"])
        node_tags, node_xyz, _ = gmsh.model.mesh.getNodes()
    walls = np.asarray(xyz).reshape(-1, 3)
    # the nodes of the dam's face, crest, chute and basin (x at or past the face)
    bed = walls[walls[:, 0] > d["face_top"][0] - 1e-9][:, [0, 2]]
    assert len(bed) > 2 * (d["end_x"] - d["face_top"][0]) / dp  # both faces of the slab
    # exactly on the scene's own bed polyline (what the SPH walls follow too) ...
    poly = np.asarray(spillway.domain_polygon, float)
    on_poly = np.array([min(_segment_distance(p, a, b) for a, b in zip(poly, np.roll(poly, -1, 0)))
                        for p in bed])
    assert on_poly.max() < 1e-9, on_poly.max()
    # ... which is the analytic profile to its sampling's chord error: 0.52 mm at most,
    # on the 4 mm R3 arc of the quadrant sampled by 2 segments; well within a cell
    err = distance_to(bed_curve(d), bed)
    assert err.max() < 0.1 * dp, err.max()
    # every cell edge of the front face at most about a cell long
    pos = dict(zip(np.asarray(node_tags, int), np.asarray(node_xyz).reshape(-1, 3)))
    corners = np.array([[pos[n] for n in q] for q in quads])
    edges = np.linalg.norm(corners - np.roll(corners, -1, axis=1), axis=2)
    assert len(quads) == ext.n_hex and edges.max() < 1.05 * dp, edges.max()
    # at least 3 cells across d1 at the chute toe (the ci resolution's promise): the
    # nodes on the block edge x = toe_x, from the bed up
    xyz_all = np.array(list(pos.values()))
    on_toe = xyz_all[(np.abs(xyz_all[:, 0] - d["toe_x"]) < 1e-9) & (np.abs(xyz_all[:, 1]) < 1e-12)]
    z = np.sort(on_toe[:, 2])
    assert z[0] == pytest.approx(0.0, abs=1e-12) and np.sum(z < d["d1_lossless"]) >= 4
    assert np.diff(z).max() <= d["d1_lossless"] / 3 * 1.05


@pytest.fixture(scope="module")
def stair_mesh(spillway, tmp_path_factory):
    """The default (staircase) mesh of the spillway at ci, and its wall quads' corners."""
    import gmsh

    dp = spillway.parameters["derived"]["d1_lossless"] / 3
    ext = write_extruded_msh(spillway, tmp_path_factory.mktemp("stair") / "s.msh", cell_size=dp)
    with open_msh(ext.msh_path) as groups:
        node_tags, node_xyz, _ = gmsh.model.mesh.getNodes()
        pos = dict(zip(np.asarray(node_tags, int), np.asarray(node_xyz).reshape(-1, 3)))
        faces = {name: np.array([[pos[n] for n in q] for q in group_quads(groups[name])])
                 for name in ("walls", "inlet", "outlet", "atmosphere", "front")}
    return dp, ext, faces


def test_staircase_is_the_default_orthogonal_mesh(spillway, stair_mesh):
    """The spillway meshes as a staircase by default: hexahedra only, one cell per fluid
    cell of the grid, every cell edge of the front face along x or z (orthogonal), and
    every wall face on a grid line of the staircase (a tread at a z line or a riser at
    an x line)."""
    dp, ext, faces = stair_mesh
    st = staircase(spillway, dp)
    assert ext.style == MeshStyle.STAIRCASE and not ext.conforming
    assert ext.n_prism == 0 and ext.n_hex == st.n_cells
    assert ext.zones == {FLUID_ZONE: RegionKind.AIR}
    assert set(ext.patches) == {"walls", "inlet", "outlet", "atmosphere", "front", "back"}
    spacing = np.concatenate([np.diff(st.xs), np.diff(st.zs)])
    assert spacing.min() > 0.9 * dp and spacing.max() < 1.1 * dp
    front = faces["front"][:, :, [0, 2]]
    edge = front - np.roll(front, -1, axis=1)
    assert np.all(np.min(np.abs(edge), axis=2) < 1e-9), "a non-orthogonal cell edge"
    walls = faces["walls"][:, :, [0, 2]]
    tread = np.ptp(walls[:, :, 1], axis=1) < 1e-9
    riser = np.ptp(walls[:, :, 0], axis=1) < 1e-9
    assert np.all(tread | riser)
    assert np.all(np.min(np.abs(walls[tread, 0, 1][:, None] - st.zs[None]), axis=1) < 1e-9)
    assert np.all(np.min(np.abs(walls[riser, 0, 0][:, None] - st.xs[None]), axis=1) < 1e-9)
    # the patches keep their places: the inlet from the reservoir floor to its level
    d = spillway.parameters["derived"]
    inlet = faces["inlet"][:, :, [0, 2]]
    assert np.allclose(inlet[:, :, 0], d["inlet_x"])
    assert inlet[:, :, 1].min() == pytest.approx(d["reservoir_floor_z"], abs=1e-9)
    assert inlet[:, :, 1].max() == pytest.approx(d["reservoir_level"], abs=1e-9)
    assert np.allclose(faces["outlet"][:, :, 0], d["end_x"])
    assert np.allclose(faces["atmosphere"][:, :, 2], d["height"])


def test_staircase_lies_within_a_cell_of_the_bed(spillway, stair_mesh):
    """Both ways: every bed wall node of the mesh lies within one cell (the largest grid
    spacing) of the analytic bed (face, quadrant, WES, chute, basin), and every point of
    the analytic bed within one cell of a wall node; the staircase crest has the crest's
    elevation (a key grid line)."""
    dp, _, faces = stair_mesh
    d = spillway.parameters["derived"]
    st = staircase(spillway, dp)
    h = max(np.diff(st.xs).max(), np.diff(st.zs).max())
    nodes = faces["walls"][:, :, [0, 2]].reshape(-1, 2)
    bed_nodes = nodes[~((np.abs(nodes[:, 0] - d["inlet_x"]) < 1e-9)
                        & (nodes[:, 1] > d["reservoir_level"] - 1e-9))]  # not the end wall
    floor = np.column_stack([np.linspace(d["inlet_x"], d["face_top"][0], 2000),
                             np.full(2000, d["reservoir_floor_z"])])
    curve = np.vstack([floor, bed_curve(d)])
    assert distance_to(curve, bed_nodes).max() <= h
    assert distance_to(np.unique(bed_nodes, axis=0), curve[::20]).max() <= h
    assert bed_nodes[:, 1].max() == pytest.approx(d["crest_z"], abs=1e-9)


def test_staircase_holds_the_initial_water(spillway):
    """The water of the per-cell-centre initial state on the staircase (cells whose
    centre lies in the reservoir or the tailwater) is the scene's water area within 2 %
    (the half-cell errors at the bed and at the levels largely cancel), and the fluid
    area the domain polygon's within 2 %."""
    d = spillway.parameters["derived"]
    dp = d["d1_lossless"] / 3
    st = staircase(spillway, dp)
    xc, zc = 0.5 * (st.xs[:-1] + st.xs[1:]), 0.5 * (st.zs[:-1] + st.zs[1:])
    X, Z = np.meshgrid(xc, zc, indexing="ij")
    A = np.outer(np.diff(st.xs), np.diff(st.zs))
    fluid = np.arange(len(zc))[None, :] >= st.first_row[:, None]
    centres = np.column_stack([X[fluid], np.zeros(fluid.sum()), Z[fluid]])
    alpha, u = region_fields(spillway, centres, d["initial_velocity"])
    water = sum(abs(polygon_area(np.asarray(r.polygon, float)))
                for r in spillway.regions_of(RegionKind.WATER))
    assert float(alpha @ A[fluid]) == pytest.approx(water, rel=0.02)
    assert st.area == pytest.approx(abs(polygon_area(np.asarray(spillway.domain_polygon))),
                                    rel=0.02)
    assert float(A[fluid].sum()) == pytest.approx(st.area, rel=1e-12)
    assert np.all(u[alpha == 0, 0] == 0)


def test_mesh_style_names():
    assert mesh_style("auto") is None and mesh_style("staircase") == MeshStyle.STAIRCASE
    with pytest.raises(ValueError, match=r"mesh = 'stairs'.*auto, structured, staircase, bed"):
        mesh_style("stairs")


def test_held_level_inlet_is_the_hydrostatic_reservoir():
    """A level inlet (no prescribed velocity) holds the level H by its total pressure:
    p0 = rho_w g (H - z) + rho_a g (hRef - H) + rho_w u^2 / 2 below H, rho_a g (hRef - z)
    above (prghTotalPressure, u the design speed q / depth), so its static pressure is
    the hydrostatic one of H when the water enters at u; water enters below H, and U
    follows the pressure."""
    z = np.linspace(0.005, 0.395, 40)
    u = 0.19
    ob = OpenBoundaries(inlet_depth=None, inlet_velocity=None, outlet_level=0.15, h_ref=0.4,
                        rho_water=RHO_W, rho_air=RHO_A, gravity=G,
                        face_z={"inlet": z, "outlet": z}, inlet_level=0.3, inlet_speed=u)
    p = bc(BoundaryKind.INLET, "p_rgh", "inlet", ob)
    assert p["type"] == "prghTotalPressure" and p["rho"] == "rho"
    values = np.asarray(p["p0"][3])
    below = z < 0.3
    np.testing.assert_allclose(values[below], RHO_W * G * (0.3 - z[below]) + RHO_A * G * 0.1
                               + 0.5 * RHO_W * u * u)
    np.testing.assert_allclose(values[~below], RHO_A * G * (0.4 - z[~below]))
    # the initial p_rgh is the still state's: p - rho g (hRef - z) of the level H
    still = np.asarray(p["value"])
    np.testing.assert_allclose(still[below], (RHO_A - RHO_W) * G * (0.4 - 0.3))
    alpha = bc(BoundaryKind.INLET, "alpha.water", "inlet", ob)
    assert alpha["type"] == "inletOutlet"
    np.testing.assert_array_equal(np.asarray(alpha["inletValue"]), below.astype(float))
    assert bc(BoundaryKind.INLET, "U", "inlet", ob)["type"] == "pressureInletOutletVelocity"
    # the outlet still holds its own level
    out = np.asarray(bc(BoundaryKind.OUTLET, "p_rgh", "outlet", ob)["p"][3])
    np.testing.assert_allclose(out[z < 0.15], RHO_W * G * (0.15 - z[z < 0.15]) + RHO_A * G * 0.25)


@pytest.fixture(scope="module")
def ci_spillway_run(openfoam):
    """The ci matrix's OpenFOAM spillway run (`tests.ci_runs`; staircase mesh; 5 s, the
    last 2 s): (folder, summary)."""
    return ci_run("spillway-chute-vattenfall-openfoam-ci")


@pytest.fixture(scope="module")
def ci_spillway(ci_spillway_run):
    return ci_spillway_run[1]


@pytest.mark.openfoam
@pytest.mark.slow
def test_spillway_staircase_runs_and_holds_the_head(ci_spillway_run):
    """Stable on the staircase mesh (the bed-following mesh blew up after 2 steps), and
    the head over the crest at the gauge 3.5 Hd upstream within 3 % of the design head
    (the held level inlet; measured 2026-12-15: +0.4 %; 2026-12-24, the inlet's total
    pressure, 5 s: -0.1 %). The flow is continuous through the crest, the toe and the
    basin (time means) within 5 % plus twice the window mean's standard error
    (`ci_runs.window_bound`): the basin sloshes with a period of about 6 s (Q_down's 1 s
    means 0.045-0.079 m2/s in an 8 s run), so the 2 s window pins Q_down to a standard
    error of 2.7 % of q and Q_toe to 2.4 % (Q_crest 0.3 %; 2026-12-24: Q_toe -0.8 %,
    Q_down -5.9 % of Q_crest; 8 s, last 4 s: -2.1 %, -8.1 %, standard error of Q_down
    7 %)."""
    folder, summary = ci_spillway_run
    assert summary["stable"], summary["cause"]
    assert summary["mesh"]["n_cells"] > 10_000
    head = summary["metrics"]["head"]
    assert abs(head["error"]) <= 0.03, head
    m = summary["metrics"]
    for k in ("Q_toe", "Q_down"):
        bound, se, _ = window_bound(folder, summary, k, 0.05)
        assert abs(m[k]["value"] / m["Q_crest"]["value"] - 1.0) <= bound, (k, m[k], bound)
    # and continuity down the chute closes within 2 % of q once the water it stores is
    # counted (the phase flux integrated every step, the storage from the `chute` depth
    # profile; 2026-12-24: storage +1.75 % of q, balance +0.02 %), as in SPH
    assert m["chute_balance"]["passed"], (m["chute_balance"], m["chute_storage"])


@pytest.mark.openfoam
@pytest.mark.slow
@pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "the staircase ci run passes 6.7 % less than the WES rating at the measured head "
    "(2026-12-24, 5 s, last 2 s, the level inlet's total pressure: Q_crest 0.06190 m2/s), "
    "as much as SPH with conforming walls (0.06269 m2/s, -7.2 %); at 4 cells across d1 "
    "-8.4 % (8 s, last 4 s)"))
def test_spillway_crest_flow_against_the_wes_rating(ci_spillway):
    summary = ci_spillway
    q = summary["metrics"]["Q_crest"]
    assert abs(q["error"]) <= 0.05, q
