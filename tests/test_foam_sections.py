"""Flow sections from interFoam's phase flux (`foam_cases.sections`, issue 3).

* no OpenFOAM needed: the face line a section is put on (snapped to the nearest one,
  refused without a full line of faces), the topoSet actions and function objects as
  foamlib writes and reads them, the time integration of a synthetic per-step flux
  output (variable steps, a restart) against its exact integral, and the faceZone's
  area check;
* OpenFOAM needed (marker ``openfoam``; FAIL, not skip, when it is missing): a dam
  break's case has no faceZones and no function objects; a short jump run (0.06 s of
  case 5 on a 2 cm mesh) writes ``Q_up:volume`` whose mean flow is the prescribed
  inflow q (the jet fills the section from t = 0) within 1 %, and agrees with the
  cell-centred section flux there within 1 %; every face of the faceZones is flipped
  exactly where its normal points upstream, and the function object's sum at the last
  step is the oriented sum of the alphaPhi0.water written then (the faces' flip applied:
  on the ci jump the upper, air-filled faces of Q_up are flipped).
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from benchmarks.analytic import CHACHEREAU_CHANSON_CASES
from benchmarks.metrics import counted_flow_rate
from foam_cases.case import CaseSettings, case_files
from foam_cases.foamio import read_foam_file, write_foam_file
from foam_cases.mesh import read_points
from foam_cases.run import build_mesh, run_case
from foam_cases.sections import (FLUX_FIELD, OUTPUT_FILE, SectionPlan, check_topo_set_log,
                                 function_objects, integrate_flux, plan_sections, read_flux,
                                 read_volumes, topo_set_actions)
from geometry.dam_break import build_hydrostatic
from geometry.hydraulic_jump import build_hydraulic_jump
from geometry.model import SceneGeometry
from geometry.probes import FlowSection, VelocityProfile
from geometry.series import read_series

CASE5 = CHACHEREAU_CHANSON_CASES[4]
B = 0.01  # slab thickness of the synthetic meshes [m]


def grid_points(xs, zs, b=B) -> np.ndarray:
    """The points of a one-cell-thick structured mesh with node lines xs, zs."""
    X, Z = np.meshgrid(xs, zs, indexing="ij")
    plane = np.column_stack([X.ravel(), np.zeros(X.size), Z.ravel()])
    return np.concatenate([plane, plane + [0.0, b, 0.0]])


def scene(*sections: FlowSection, length=1.0, height=0.3) -> SceneGeometry:
    """A rectangle with the given flow sections (only what plan_sections reads)."""
    poly = np.array([(0.0, 0.0), (length, 0.0), (length, height), (0.0, height)])
    return SceneGeometry(scene="test", dim=2, regions=(), boundaries=(), probes=tuple(sections),
                         domain_polygon=poly, bbox=(0.0, 0.0, length, height))


# ------------------------------------------------------------------ no OpenFOAM needed

def test_section_goes_on_the_nearest_face_line():
    xs = np.linspace(0.0, 1.0, 11)  # face lines every 0.1 m
    zs = np.linspace(0.0, 0.3, 7)  # 0.05 m rows
    geo = scene(FlowSection("Q_up", x=0.23, z0=0.0, z1=0.3),
                FlowSection("Q_top", x=0.5, z0=0.12, z1=0.3))
    plan = plan_sections(geo, grid_points(xs, zs), cell_size=0.1, thickness=B)
    up, top = plan.sections
    assert (up.x_face, up.z_lo, up.z_hi, up.n_faces) == (pytest.approx(0.2), 0.0, 0.3, 6)
    assert plan.meta()["flux_sections"]["Q_up"]["shift"] == pytest.approx(-0.03)
    # faces whose centres lie in [0.12, 0.3]: those from z = 0.1 up (centre 0.125)
    assert (top.z_lo, top.z_hi, top.n_faces) == (pytest.approx(0.1), 0.3, 4)
    assert plan.skipped == {}


def test_section_without_a_line_of_faces_is_skipped_with_the_reason():
    xs = np.linspace(0.0, 1.0, 11)
    pts = grid_points(xs, np.linspace(0.0, 0.3, 7))
    # an 'unstructured' line: only the bottom and top points at x = 0.5 remain
    gone = (np.abs(pts[:, 0] - 0.5) < 1e-9) & (pts[:, 2] > 0.01) & (pts[:, 2] < 0.29)
    geo = scene(FlowSection("Q_mid", x=0.5, z0=0.0, z1=0.3),
                FlowSection("Q_far", x=2.5, z0=0.0, z1=0.3))
    plan = plan_sections(geo, pts[~gone], cell_size=0.05, thickness=B)
    assert plan.sections == ()
    assert "not a line of faces" in plan.skipped["Q_mid"]
    assert "no face line within a cell" in plan.skipped["Q_far"]
    assert "flux_sections_skipped" in plan.meta()


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan])
def test_plan_refuses_a_bad_cell_size(bad):
    with pytest.raises(ValueError, match="cell_size must be a finite number > 0"):
        plan_sections(scene(), grid_points([0.0, 1.0], [0.0, 1.0]), cell_size=bad, thickness=B)


def test_topo_set_and_function_objects_round_trip_through_foamlib(tmp_path):
    geo = scene(FlowSection("Q_up", x=0.2, z0=0.0, z1=0.3))
    plan = plan_sections(geo, grid_points(np.linspace(0, 1, 11), np.linspace(0, 0.3, 7)),
                         cell_size=0.1, thickness=B)
    actions = topo_set_actions(plan, 0.1)
    write_foam_file(tmp_path / "topoSetDict", {"actions": actions})
    back = read_foam_file(tmp_path / "topoSetDict")["actions"]
    face_set, zone = back
    assert (face_set["type"], face_set["source"], zone["source"]) == (
        "faceSet", "boxToFace", "setAndNormalToFaceZone")
    assert zone["faceSet"] == face_set["name"] == "section_Q_up"
    np.testing.assert_allclose(zone["normal"], [1.0, 0.0, 0.0])  # +x: downstream is positive
    lo, hi = np.asarray(face_set["boxes"], float)
    # the box holds the centres of the line's faces (x = 0.2, z 0.025..0.275), not those
    # of the neighbouring lines (0.1 m away) nor the horizontal faces (centres at x = 0.15, 0.25)
    assert lo[0] < 0.2 < hi[0] and hi[0] - lo[0] < 0.01
    assert lo[2] < 0.025 and hi[2] > 0.275 and lo[1] < 0 and hi[1] > B
    write_foam_file(tmp_path / "controlDict", {"functions": function_objects(plan)})
    fo = read_foam_file(tmp_path / "controlDict")["functions"]["sectionFlux_Q_up"]
    assert (fo["type"], fo["regionType"], fo["name"], fo["operation"], fo["writeControl"],
            fo["writeInterval"]) == ("surfaceFieldValue", "faceZone", "section_Q_up", "sum",
                                     "timeStep", 1)
    assert list(fo["fields"]) == [FLUX_FIELD] == ["alphaPhi0.water"]
    assert function_objects(SectionPlan()) == {} and topo_set_actions(SectionPlan(), 0.1) == []


def test_topo_set_log_must_hold_every_face(tmp_path):
    plan = plan_sections(scene(FlowSection("Q_up", x=0.2, z0=0.0, z1=0.3)),
                         grid_points(np.linspace(0, 1, 11), np.linspace(0, 0.3, 7)),
                         cell_size=0.1, thickness=B)
    log = tmp_path / "log.topoSet"
    log.write_text("    faceSet section_Q_up now size 6\n    faceZoneSet section_Q_up now size 6\n")
    check_topo_set_log(log, plan)
    log.write_text("    faceSet section_Q_up now size 6\n    faceZoneSet section_Q_up now size 5\n")
    with pytest.raises(ValueError, match="faceZoneSet section_Q_up .* has 5 faces, the line has 6"):
        check_topo_set_log(log, plan)


def test_integration_is_exact_for_a_linear_flux_on_variable_steps():
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(1e-4, 1e-3, 500))
    # F_n is the step's flux: the mean of F(t) = a + c t over [t_{n-1}, t_n] (exact for
    # the midpoint), so sum dt_n F_n is the exact integral a t + c t^2 / 2
    a, c = 0.09, 0.02
    t_prev = np.concatenate(([0.0], t[:-1]))
    v = integrate_flux(t, a + c * 0.5 * (t + t_prev))
    np.testing.assert_allclose(v, a * t + 0.5 * c * t ** 2, rtol=1e-12)
    with pytest.raises(ValueError, match="times must rise"):
        integrate_flux([0.1, 0.1], [1.0, 1.0])
    with pytest.raises(ValueError, match="one shape"):
        integrate_flux([0.1, 0.2], [1.0])


def _write_output(path, rows, area):
    path.parent.mkdir(parents=True, exist_ok=True)
    head = ["# Region type : faceZone section_Q", "# Faces : 3", f"# Area : {area:.12e}",
            "# Scale factor : 1", "# Time \tsum(alphaPhi0.water)"]
    path.write_text("\n".join(head + [f"{t:.10g}\t{f:.12e}" for t, f in rows]) + "\n")


def test_volumes_from_synthetic_output_with_a_restart(tmp_path):
    plan = SectionPlan(plan_sections(scene(FlowSection("Q", x=0.2, z0=0.0, z1=0.3)),
                                     grid_points([0.0, 0.2, 0.4], [0.0, 0.1, 0.2, 0.3]),
                                     cell_size=0.1, thickness=B).sections, {}, B)
    flux = 0.1 * B  # 0.1 m^2/s through the slab [m^3/s]
    root = tmp_path / "postProcessing" / "sectionFlux_Q"
    steps = np.round(np.cumsum(np.full(20, 0.005)), 10)  # steps to t = 0.1
    # the first run went to 0.06 and wrote 0.065 before it was killed; the restart from
    # 0.06 writes 0.065 onwards (different flux: its rows replace the old ones)
    _write_output(root / "0" / OUTPUT_FILE, [(t, flux) for t in steps[:13]], 0.3 * B)
    _write_output(root / "0.06" / OUTPUT_FILE, [(t, 2 * flux) for t in steps[12:]], 0.3 * B)
    t, f, area = read_flux(root / "0" / OUTPUT_FILE)
    assert (t.size, area) == (13, pytest.approx(0.3 * B))
    t_out = np.array([0.0, 0.05, 0.06, 0.1, 0.15])
    vol = read_volumes(tmp_path, plan, t_out)["Q:volume"]
    np.testing.assert_allclose(vol[:4], [0.0, 0.005, 0.006, 0.006 + 0.2 * 0.04], rtol=1e-9)
    assert np.isnan(vol[4])  # past the last step
    assert counted_flow_rate(t_out[:4], vol[:4], 0.06) == pytest.approx(0.2)
    _write_output(root / "0" / OUTPUT_FILE, [(t, flux) for t in steps], 0.2 * B)
    (root / "0.06" / OUTPUT_FILE).unlink()
    with pytest.raises(ValueError, match="faceZone section_Q has area"):
        read_volumes(tmp_path, plan, t_out)


# ------------------------------------------------------------------ OpenFOAM needed

@pytest.mark.openfoam
def test_a_dam_break_case_has_no_face_zones(openfoam, tmp_path):
    geo = build_hydrostatic(tank_length=0.2, tank_height=0.15, water_depth=0.1)
    mesh = build_mesh(geo, tmp_path, cell_size=0.02)
    files = {f.path: f for f in case_files(geo, mesh, CaseSettings(end_time=0.1,
                                                                    output_interval=0.05))}
    assert "system/topoSetDict" not in files
    assert "functions" not in files["system/controlDict"].entries


@pytest.mark.openfoam
def test_jump_counts_the_prescribed_inflow(openfoam, tmp_path):
    geo = build_hydraulic_jump(layout="inflow", d1=0.04, q=CASE5.q, width=CASE5.width,
                               profile_stations=11)
    res = run_case(geo, cell_size=0.02, end_time=0.06, output_interval=0.02, out_dir=tmp_path)
    assert res.stable, res.cause
    meta, t, cols = read_series(res.series_path)
    assert set(meta["flux_sections"]) == {"Q_up", "Q_down", "Q_d2"}
    # the momentum flux int alpha U_x^2 dz of the tailwater at rest state q / d2: q^2 / d2
    # (the initial fields are uniform per zone: beta = 1 exactly)
    d2 = geo.parameters["derived"]["d2"]
    assert meta["units"]["Q_d2:momentum"] == "m^3/s^2"
    assert cols["Q_d2:momentum"][0] == pytest.approx(CASE5.q ** 2 / d2, rel=1e-9)
    assert cols["Q_d2"][0] * cols["d2"][0] == pytest.approx(CASE5.q * d2, rel=1e-9)
    # the velocity profiles at t = 0: in the tailwater (the stations past the toe) the
    # water moves at q / d2 below d2, and there is no water above the interface cell
    for pr in (pr for pr in geo.probes if isinstance(pr, VelocityProfile) and pr.x > 1.6):
        fraction, velocity = pr.columns()
        a = np.array([cols[k][0] for k in fraction])
        au = np.array([cols[k][0] for k in velocity])
        z = np.array(pr.points())
        assert meta["units"][fraction[0]] == "-" and meta["units"][velocity[0]] == "m/s"
        np.testing.assert_allclose(a[z < d2 - 0.02], 1.0)
        np.testing.assert_allclose(a[z > d2 + 0.02], 0.0)
        np.testing.assert_allclose(au[a > 0] / a[a > 0], CASE5.q / d2, rtol=1e-9)
    assert abs(meta["flux_sections"]["Q_up"]["shift"]) <= 0.5 * 0.02 + 1e-9
    assert meta["units"]["Q_up:volume"] == "m^2"
    assert cols["Q_up:volume"][0] == 0.0
    q_count = counted_flow_rate(t, cols["Q_up:volume"], 0.0)
    assert q_count == pytest.approx(CASE5.q, rel=0.01)  # inlet at 0.04 m * v1: q
    q_cells = float(np.mean(cols["Q_up"][1:]))
    assert q_count == pytest.approx(q_cells, rel=0.01)
    case = res.case_dir
    poly = case / "constant" / "polyMesh"
    points, faces = read_points(case), read_foam_file(poly / "faces")[None]
    phi = np.asarray(read_foam_file(case / "0.06" / FLUX_FIELD)["internalField"], float)
    for name, zone in read_foam_file(poly / "faceZones")[None]:
        labels = np.asarray(_list(zone["faceLabels"]), int)
        flip = np.broadcast_to(np.asarray(_list(zone["flipMap"]), bool), labels.shape)
        nx = [np.cross(*(points[np.asarray(faces[i])][1:3] - points[faces[i][0]]))[0]
              for i in labels]
        np.testing.assert_array_equal(flip, np.asarray(nx) < 0, err_msg=name)
        fo = f"sectionFlux_{name.removeprefix('section_')}"
        t_fo, f_fo, _ = read_flux(case / "postProcessing" / fo / "0" / OUTPUT_FILE)
        assert t_fo[-1] == pytest.approx(0.06)
        assert f_fo[-1] == pytest.approx(float(np.sum(np.where(flip, -1.0, 1.0) * phi[labels])),
                                         rel=1e-9, abs=1e-15)


def _list(value):
    """foamlib's typed list ('List<label>', [...]) or a plain list / uniform value."""
    return value[-1] if isinstance(value, tuple) else value
