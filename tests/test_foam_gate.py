"""The Janosi lifting gate in OpenFOAM (`foam_cases.gate`): a Brinkman-penalized solid
on the fixed structured mesh, opened row by row.

* no OpenFOAM needed: the gate's rows on the structured mesh and their opening times,
  the topoSetDict and fvOptions dictionaries (written through foamlib and read back),
  the log checks, and the refusals of every other moving solid (a clear error before
  any meshing);
* OpenFOAM needed (marker ``openfoam``; FAIL, not skip, when it is missing): the
  closed gate holds the column back (the leak against the Darcy estimate); slow: the
  ci run of the ``janosi`` preset through the same path as ``spillbench run``, its
  bore speed against Stoker's solution within 5 %.
"""
from __future__ import annotations

import dataclasses
import json
import math

import meshio
import numpy as np
import pytest

from foam_cases.foamio import read_foam_file, write_foam_file
from foam_cases.gate import FV_OPTION_TYPE, PENALTY, RHO_REF, applied_sources, \
    check_topo_set_log, fv_options, gate_of, topo_set_dict, unsupported_solids
from foam_cases.mesh import check_supported, write_extruded_msh
from foam_cases.run import run_case
from geometry.dam_break import GATE_TRAVEL_FACTOR, GateSpec, build_dam_break
from geometry.model import BoundaryKind, RegionKind

from ci_runs import ci_run

G = 9.81
H0, HR = 0.15, 0.018  # Janosi: column and wet-bed depth [m]
GX, GT, GH, GV = 0.38, 0.01, 0.2, 1.5  # gate x, thickness, height [m], speed [m/s]


def janosi_geometry(speed: float = GV, **kw):
    return build_dam_break(tank_length=2.0, tank_height=0.3, column_width=0.38,
                           column_height=H0, wet_bed_depth=HR,
                           gate=GateSpec(x=GX, thickness=GT, height=GH, speed=speed),
                           profile_stations=kw.pop("profile_stations", 400), **kw)


def _with_region(geo, name, **changes):
    """The geometry with region `name` changed (dataclasses.replace)."""
    regions = tuple(dataclasses.replace(r, **changes) if r.name == name else r
                    for r in geo.regions)
    return dataclasses.replace(geo, regions=regions)


# ------------------------------------------------------------------ no OpenFOAM needed

def test_gate_rows_follow_a_vertically_graded_mesh(tmp_path):
    """With an air band (cells 3 dp tall above 0.18 m) the gate's rows are cut as the
    mesher cuts: dp below the band's foot, 3 dp above it; the mesh has a node level at
    every row boundary of the gate."""
    dp, foot = 0.003, 0.18
    bands = ((foot, 1.0), (math.inf, 3.0))
    geo = janosi_geometry()
    gate = gate_of(geo, dp, bands)
    heights = np.array([r.z1 - r.z0 for r in gate.rows])
    below = np.array([r.z1 <= foot + 1e-12 for r in gate.rows])
    np.testing.assert_allclose(heights[below], dp, rtol=1e-9)
    np.testing.assert_allclose(heights[~below], (GH - foot) / round((GH - foot) / (3 * dp)),
                               rtol=1e-9)
    assert below.sum() == round(foot / dp) and (~below).sum() == round((GH - foot) / (3 * dp))
    write_extruded_msh(geo, tmp_path / "g.msh", cell_size=dp, bands=bands)
    pts = meshio.read(tmp_path / "g.msh").points
    on_gate = np.isclose(pts[:, 0], GX)
    levels = np.unique(np.round(pts[on_gate, 2], 9))
    for r in gate.rows:
        assert np.isclose(levels, r.z0, atol=1e-9).any() and np.isclose(levels, r.z1, atol=1e-9).any()


def test_gate_rows_follow_the_mesh_and_open_at_the_gate_speed():
    dp = 0.003
    gate = gate_of(janosi_geometry(), dp)
    assert (gate.x0, gate.x1, gate.z0, gate.z1, gate.speed) == (GX, GX + GT, 0.0, GH, GV)
    assert gate.n_across == round(GT / dp) == 3
    assert math.isclose(gate.travel, GATE_TRAVEL_FACTOR * H0)
    z0 = np.array([r.z0 for r in gate.rows])
    z1 = np.array([r.z1 for r in gate.rows])
    # contiguous rows covering the gate, cut where the mesher cuts (wet bed, column top)
    assert z0[0] == 0.0 and math.isclose(z1[-1], GH) and np.allclose(z0[1:], z1[:-1])
    for cut in (HR, H0):
        assert np.min(np.abs(z1 - cut)) < 1e-12
    # the mesher's round(length / dp) cells per piece: 6 + 44 + 17 rows
    assert len(gate.rows) == round(HR / dp) + round((H0 - HR) / dp) + round((GH - H0) / dp)
    assert np.all((z1 - z0 > 0.9 * dp) & (z1 - z0 < 1.1 * dp))
    for r in gate.rows:
        if r.z_centre < gate.travel:
            assert math.isclose(r.t_open, r.z_centre / GV)
            # the row is open once the exact opening v t passes its centre: the open
            # height of the mesh is v t to within half a row
            assert abs(gate.open_height(r.t_open) - r.z_centre) < 1e-12
        else:
            assert r.t_open is None  # above the gate's final bottom: stays closed
    assert gate.open_height(1.0) == gate.travel
    assert len({r.name for r in gate.rows}) == len(gate.rows)


def test_topo_set_boxes_pick_exactly_one_row():
    dp = 0.003
    gate = gate_of(janosi_geometry(), dp)
    d = topo_set_dict(gate, dp)
    actions = d["actions"]
    assert len(actions) == 2 * len(gate.rows)
    centres = np.array([r.z_centre for r in gate.rows])
    x_centres = gate.x0 + (np.arange(gate.n_across) + 0.5) * GT / gate.n_across
    for k, r in enumerate(gate.rows):
        box, zone = actions[2 * k], actions[2 * k + 1]
        assert (box["name"], box["type"], box["source"], box["action"]) == (
            r.name, "cellSet", "boxToCell", "new")
        assert zone == {"name": r.name, "type": "cellZoneSet", "action": "new",
                        "source": "setToCellZone", "set": r.name}
        (xa, ya, za), (xb, yb, zb) = box["boxes"]
        inside = (centres > za) & (centres < zb)
        assert np.flatnonzero(inside).tolist() == [k]  # its own row's centre, no other
        assert np.all((x_centres > xa) & (x_centres < xb))  # the gate's whole width
        assert xa > gate.x0 - 0.5 * dp and xb < gate.x1 + 0.5 * dp  # no fluid column
        assert ya < 0.0 and yb > dp  # the whole slab
    with pytest.raises(ValueError, match="thickness"):
        topo_set_dict(gate, 0.0)


def test_fv_options_are_an_implicit_brinkman_sink_until_each_row_opens(tmp_path):
    gate = gate_of(janosi_geometry(), 0.003)
    opts = fv_options(gate)
    assert list(opts) == [r.name for r in gate.rows]
    for r in gate.rows:
        o = opts[r.name]
        assert o["type"] == FV_OPTION_TYPE == "explicitPorositySource" and o["active"] is True
        c = o["explicitPorositySourceCoeffs"]
        assert (c["selectionMode"], c["cellZone"], c["type"]) == ("cellZone", r.name, "fixedCoeff")
        fc = c["fixedCoeffCoeffs"]
        # K = rho_ref alpha, isotropic, no Forchheimer term
        assert fc["alpha"] == [PENALTY / RHO_REF] * 3 and fc["beta"] == [0.0] * 3
        assert fc["rhoRef"] == RHO_REF
        if r.t_open is None:
            assert "timeStart" not in c and "duration" not in c
        else:
            assert (c["timeStart"], c["duration"]) == (0.0, r.t_open)
    path = write_foam_file(tmp_path / "fvOptions", opts, location="constant")
    back = read_foam_file(path)
    first = back[gate.rows[0].name]["explicitPorositySourceCoeffs"]
    assert first["fixedCoeffCoeffs"]["alpha"] == pytest.approx([PENALTY / RHO_REF] * 3)
    assert first["duration"] == pytest.approx(gate.rows[0].t_open)
    for bad in (0.0, -1.0, math.inf, math.nan):
        with pytest.raises(ValueError, match="penalty"):
            fv_options(gate, bad)


def test_log_checks_catch_missing_rows(tmp_path):
    gate = gate_of(janosi_geometry(), 0.006)
    n = gate.n_across
    good = "".join(f"Created cellSet {r.name}\n    cellSet {r.name} now size {n}\n"
                   for r in gate.rows)
    log = tmp_path / "log.topoSet"
    log.write_text(good)
    check_topo_set_log(log, gate)
    log.write_text(good.replace(f"{gate.rows[3].name} now size {n}", f"{gate.rows[3].name} now size 0"))
    with pytest.raises(ValueError, match=f"cellSet {gate.rows[3].name} .* has 0 cells"):
        check_topo_set_log(log, gate)
    solver = "".join(f"Selecting finite volume options type explicitPorositySource\n"
                     f"    Source: {r.name}\n    - selecting cells using cellZone {r.name}\n"
                     f"    - selected {n} cell(s) with volume 1e-07\n" for r in gate.rows[:5])
    assert applied_sources(solver) == {r.name: n for r in gate.rows[:5]}


def test_extruded_mesh_keeps_the_gate_as_cells_without_patches(tmp_path):
    dp = 0.006
    ext = write_extruded_msh(janosi_geometry(), tmp_path / "j.msh", cell_size=dp)
    assert ext.zones["gate"] == RegionKind.SOLID
    assert "gate" not in ext.patches  # its faces are internal: no wall inside the domain
    assert set(ext.patches) == {"walls", "atmosphere", "front", "back"}
    gate = gate_of(janosi_geometry(), dp)
    assert ext.n_prism == 0 and ext.n_hex >= len(gate.rows) * gate.n_across


def test_unsupported_solids_are_refused_with_the_reason():
    geo = janosi_geometry()
    assert unsupported_solids(geo) == []
    check_supported(geo)  # the lifting gate itself is supported
    sideways = _with_region(geo, "gate", velocity=(1.0, 0.0))
    with pytest.raises(NotImplementedError, match=r"gate: a solid moving with velocity \(1.0, 0.0\)"):
        run_case(sideways, cell_size=0.01, end_time=0.1, output_interval=0.01, out_dir="unused")
    down = _with_region(geo, "gate", velocity=(0.0, -1.0))
    with pytest.raises(NotImplementedError, match="not straight up"):
        check_supported(down)
    with pytest.raises(NotImplementedError, match="travel = -1.0"):
        check_supported(_with_region(geo, "gate", travel=-1.0))
    gate = next(r for r in geo.regions if r.name == "gate")
    tri = _with_region(geo, "gate", polygon=np.array([[GX, 0.0], [GX + GT, 0.0], [GX, GH]]))
    with pytest.raises(NotImplementedError, match="not an axis-aligned rectangle"):
        check_supported(tri)
    two = dataclasses.replace(geo, regions=geo.regions + (dataclasses.replace(
        gate, name="gate2", polygon=gate.polygon + [0.5, 0.0]),))
    with pytest.raises(NotImplementedError, match=r"2 solid regions \['gate', 'gate2'\]"):
        check_supported(two)
    stray = dataclasses.replace(geo, boundaries=tuple(
        dataclasses.replace(b, name="paddle") if b.kind == BoundaryKind.MOVING_WALL else b
        for b in geo.boundaries))
    with pytest.raises(NotImplementedError, match="paddle: a moving wall that bounds no solid"):
        check_supported(stray)
    with pytest.raises(ValueError, match="cell_size"):
        gate_of(geo, -1.0)


# ------------------------------------------------------------------ OpenFOAM needed

def _water_areas(case, thickness):
    """Water area per unit width [m^2] upstream of the gate, inside it and downstream,
    at every written time: sum(alpha.water V) / thickness over the cells whose centre
    lies there (centres and volumes by postProcess writeCellCentres / writeCellVolumes)."""
    from foam_cases.initial import cell_centres
    from foam_cases.runner import run_utility

    run_utility(case, "postProcess", ["-func", "writeCellCentres", "-time", "0"], log_name="cc")
    run_utility(case, "postProcess", ["-func", "writeCellVolumes", "-time", "0"], log_name="cv")
    x = cell_centres(case)[:, 0]
    vol = np.asarray(read_foam_file(case / "0" / "V")["internalField"], float) * np.ones(x.size)
    parts = {"up": x < GX, "gate": (x > GX) & (x < GX + GT), "down": x > GX + GT}
    times = sorted((float(d.name), d) for d in case.iterdir()
                   if d.is_dir() and d.name.replace(".", "", 1).isdigit())
    out = {k: [] for k in parts}
    for _, d in times:
        alpha = np.asarray(read_foam_file(d / "alpha.water")["internalField"], float) * np.ones(x.size)
        for k, sel in parts.items():
            out[k].append(float((alpha[sel] * vol[sel]).sum()) / thickness)
    return np.array([t for t, _ in times]), {k: np.array(v) for k, v in out.items()}


@pytest.mark.openfoam
def test_closed_gate_holds_the_column(openfoam, tmp_path):
    """The gate held shut (travel 0: no row ever opens) for 0.1 s on a coarse mesh
    (dp = 6 mm, 2 cells across the gate). Darcy through a medium of resistance K:
    the column (h = 0.15 m) pushes water into the gate at about u = rho_w g h / (K s)
    = 1.5e-4 m/s over its height, at most 2.2e-6 m^2 in 0.1 s; what crosses the gate
    must leave it through the faces between two penalized cells, so the water
    downstream gains far less than that (bound: 1 % of it). Water is conserved."""
    dp = 0.006
    geo = _with_region(janosi_geometry(profile_stations=201), "gate", travel=0.0)
    res = run_case(geo, cell_size=dp, end_time=0.1, output_interval=0.01, out_dir=tmp_path)
    assert res.stable, res.cause
    t, area = _water_areas(res.case_dir, dp)
    darcy = 1000.0 * G * H0 / (PENALTY * GT) * H0 * t[-1]
    into_gate = area["gate"][-1] - area["gate"][0]
    down = area["down"] - area["down"][0]
    total = sum(area.values())
    print(f"\nclosed gate, {t[-1]:g} s: into the gate {into_gate:.2e} m^2, downstream gain "
          f"{down[-1]:.2e} m^2 (Darcy estimate {darcy:.1e} m^2; column {area['up'][0]:.4f} m^2)")
    assert area["gate"][0] == 0.0  # the gate holds air at t = 0
    assert 0.0 <= into_gate <= darcy
    assert np.all(np.abs(down) <= 0.01 * darcy), down
    assert np.allclose(total, total[0], rtol=1e-5, atol=0.0)


@pytest.mark.openfoam
@pytest.mark.slow
@pytest.mark.xfail(strict=True, raises=AssertionError, reason=(
    "known failure (measured 2026-12-15): the OpenFOAM ci bore (dp 3 mm, 66,700 cells; "
    "48,691 with the air band since 2026-12-22, the same 1.355 m/s), "
    "fitted over 0.15-0.4 s, runs at 1.355 m/s, 14.3 % above Stoker's 1.186 m/s (at dp 6 mm: "
    "1.268 m/s, +7.0 %; the SPH ci run: +7.6 %, its coarse run +13.9 %): the bore is not yet "
    "Stoker's; 0.08 m high behind the front at 0.3 s (Stoker's middle state 0.063 m), "
    "the collapsed jet of the gate opening, it accelerates through the window (1.12 m/s "
    "over 0.1-0.2 s, 1.50 over 0.3-0.4 s), and refining the mesh moves away from Stoker "
    "in both solvers; released at once (gate_speed=0, same mesh) the bore is 1.355 m/s too, "
    "so the gate model is not the cause"))
def test_janosi_ci_bore_speed(openfoam):
    """The ci matrix's run (dp = 3 mm, 48,691 cells with the air band; `tests.ci_runs`) of ``spillbench run
    dam-break --preset janosi --solver openfoam --resolution ci``: stable, every gate
    row's fvOption built, and the bore, fitted over 0.15-0.4 s by the metric the SPH run
    uses, within 5 % of Stoker's 1.186 m/s."""
    out, rec = ci_run("dam-break-janosi-openfoam-ci")
    if not rec["stable"]:  # an unstable run is a plain failure, not the known one
        pytest.fail(f"the Janosi ci run is unstable: {rec['cause']}", pytrace=False)
    # only the bore speed may fail as known (xfail raises=AssertionError); the rest fails
    built = (out / "case" / "log.interFoam").read_text().count("Porosity region gate_row")
    bands = json.loads((out / "case" / "spillbench.json").read_text())["bands"]  # None: top
    expected = len(gate_of(janosi_geometry(), rec["dp"], bands).rows)
    # 6 + 44 + 10 rows of 3 mm up to the air band's foot (1.2 h0 = 0.18 m), 2 of 10 mm above
    # (its cells 3 dp tall): 62, each with its porosity model
    if built != expected or expected != 62:
        pytest.fail(f"{built} gate rows built by interFoam, expected {expected} (62)",
                    pytrace=False)
    m = rec["metrics"]["bore_speed"]
    if not math.isclose(m["reference"], 1.186, abs_tol=1e-3):
        pytest.fail(f"Stoker's bore speed is {m['reference']}, expected 1.186 m/s", pytrace=False)
    print(f"\nJanosi ci (OpenFOAM): bore {m['value']:.4f} m/s vs Stoker {m['reference']:.4f} "
          f"({100 * m['error']:+.2f} %), {rec['n_cells']} cells, {rec['n_steps']} steps, "
          f"{rec['wall_time_s']:.0f} s wall")
    assert abs(m["error"]) <= 0.05, m
