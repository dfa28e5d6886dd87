"""OpenFOAM (interFoam v1912) cases of the dam-break and hydrostatic scenes.

* no OpenFOAM needed: log monitoring, foamlib serialization, the structured piece
  decomposition and the extruded gmsh mesh, probe planning and column names, the
  refusal of moving solids other than a lifting gate;
* OpenFOAM needed (marker ``openfoam``; FAIL, not skip, when it is missing -- CI
  installs it with `make setup`): the dam-break mesh through gmshToFoam and its patch
  types, a hydrostatic tank (pressure at wall sensors against rho g d, serial and
  2 processes), crash reporting, and a coarse Martin & Moyce dam break (a / 20) whose
  front is judged by the same metric as the SPH solver's.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest
from foamlib import DimensionSet

from benchmarks.metrics import front_position
from benchmarks.references import MARTIN_MOYCE_A, martin_moyce
from benchmarks.scenes.dam_break import martin_moyce_shift
from foam_cases.case import CaseFile, CaseSettings, fv_schemes, fv_solution, write_case
from foam_cases.depth import AlphaReader, field_complete
from foam_cases.foamio import read_foam_file, write_foam_file
from foam_cases.mesh import MeshStyle, bands_record, check_bands, check_supported, \
    rectangle_pieces, write_extruded_msh
from foam_cases.monitor import LogMonitor
from foam_cases.probes import plan_probes
from foam_cases.run import build_mesh, run_case
from foam_cases.runner import run_utility
from geometry.dam_break import GateSpec, build_dam_break, build_hydrostatic
from geometry.gmsh_model import RegionSpec
from geometry.model import BoundaryKind, RegionKind
from geometry.series import profile_from_columns, read_series

A = MARTIN_MOYCE_A  # 2.25 in column width
G = 9.81
RHO_W, RHO_A = 1000.0, 1.0


def martin_moyce_geometry(**kw):
    return build_dam_break(tank_length=10 * A, tank_height=3 * A, column_width=A,
                           column_height=2 * A, **kw)


# ------------------------------------------------------------------ no OpenFOAM needed

def test_monitor_reads_time_steps_and_causes():
    m = LogMonitor(co_limit=10.0, dt_min=1e-6)
    for line in ["trapFpe: Floating point exception trapping enabled (FOAM_SIGFPE).",
                 "Courant Number mean: 0 max: 0", "Starting time loop", "",
                 "Courant Number mean: 0.01 max: 0.4", "deltaT = 0.001", "Time = 0.001",
                 "ExecutionTime = 0.5 s  ClockTime = 1 s",
                 "Courant Number mean: 0.02 max: 0.45", "deltaT = 0.001", "Time = 0.002"]:
        m.feed(line)
    assert (m.steps, m.time, m.max_courant, m.fatal, m.abort) == (2, 0.002, 0.45, "", "")
    assert m.cause(0) == "interFoam stopped without its End line at t = 0.002 s"
    m.feed("End")
    assert m.cause(0) == ""
    m.feed("Courant Number mean: 3 max: 25.5")
    assert m.abort.startswith("Courant number blew up (max Co = 25.5 > 10) after t = 0.002 s")

    f = LogMonitor()
    for line in ["Starting time loop", "Time = 0.25", "", "--> FOAM FATAL IO ERROR: ", "",
                 "Unknown discretisation type noSuchScheme", "", "    From function x"]:
        f.feed(line)
    assert f.cause(1) == ("interFoam: FOAM FATAL IO ERROR: Unknown discretisation type "
                          "noSuchScheme at t = 0.25 s")
    s = LogMonitor()
    for line in ["Starting time loop", "Time = 0.5", "#1  Foam::sigFpe::sigHandler(int) at ??:?"]:
        s.feed(line)
    assert s.cause(-8) == "interFoam: floating point exception (SIGFPE) at t = 0.5 s"
    d = LogMonitor(dt_min=1e-6)
    for line in ["Starting time loop", "Time = 0.1", "deltaT = 1e-9"]:
        d.feed(line)
    assert "time step collapsed" in d.abort and "after t = 0.1 s" in d.abort


def test_foamlib_writes_v1912_dictionaries(tmp_path):
    path = write_foam_file(tmp_path / "setFieldsDict", {
        "defaultFieldValues": ["volScalarFieldValue", "alpha.water", 0],
        "regions": [("zoneToCell", {"zone": "water_column",
                                    "fieldValues": ["volScalarFieldValue", "alpha.water", 1]})],
    }, location="system")
    text = path.read_text()
    assert 'location "system";' in text and "object setFieldsDict;" in text
    assert "defaultFieldValues (volScalarFieldValue alpha.water 0);" in text
    assert ("regions (zoneToCell {zone water_column; fieldValues "
            "(volScalarFieldValue alpha.water 1);});") in text
    assert read_foam_file(path)["regions"][0][1]["zone"] == "water_column"
    assert not list(tmp_path.glob(".*tmp"))
    compact = write_foam_file(tmp_path / "c", {"a": {"b": [1, 2]}}, compact=True)
    assert read_foam_file(compact) == {"a": {"b": [1, 2]}}


def test_a_time_cut_off_while_written_is_not_read(tmp_path):
    """A solver stopped while writing a time (the monitor's SIGTERM on a blow-up) leaves
    its last field cut mid-list; foamlib's parser spins on such a file (measured: over
    15 min on a 1920-cell alpha.water), so the readers skip it (`field_complete`)."""
    field = {"dimensions": DimensionSet(),
             "internalField": np.linspace(0, 1, 5),
             "boundaryField": {"walls": {"type": "zeroGradient"}}}
    for t in ("0", "0.1"):
        write_foam_file(tmp_path / t / "alpha.water", field, class_="volScalarField",
                        location=t, object_="alpha.water")
    whole = (tmp_path / "0.1" / "alpha.water").read_bytes()
    (tmp_path / "0.2").mkdir()
    (tmp_path / "0.2" / "alpha.water").write_bytes(whole[: whole.index(b"0.5") + 3])
    assert field_complete(tmp_path / "0.1" / "alpha.water")
    assert not field_complete(tmp_path / "0.2" / "alpha.water")
    assert not field_complete(tmp_path / "0.3" / "alpha.water")  # missing
    assert [n for _, n in AlphaReader(tmp_path, 5).times()] == ["0", "0.1"]


def test_write_case_extra_is_checked(tmp_path):
    files = [CaseFile("system/fvSolution", {"PIMPLE": {"nCorrectors": 3, "momentumPredictor": False}})]
    write_case(tmp_path, files, {"system/fvSolution": {"PIMPLE": {"nCorrectors": 2,
                                                                  "momentumPredictor": None}}})
    assert read_foam_file(tmp_path / "system" / "fvSolution") == {"PIMPLE": {"nCorrectors": 2}}
    with pytest.raises(ValueError, match="no case file.*system/nope"):
        write_case(tmp_path, files, {"system/nope": {}})
    with pytest.raises(ValueError, match="output_interval"):
        CaseSettings(end_time=0.1, output_interval=0.2)


def test_rectangle_pieces_cut_the_l_shaped_air():
    geo = martin_moyce_geometry()
    regions = [RegionSpec(r.name, r.kind, tuple(map(tuple, r.polygon))) for r in geo.regions]
    pieces, owner = rectangle_pieces(regions)
    assert sorted(owner.values()) == ["air", "air", "air", "water_column"]
    areas = [(p.polygon[1][0] - p.polygon[0][0]) * (p.polygon[2][1] - p.polygon[1][1])
             for p in pieces]
    assert min(areas) > 0 and math.isclose(sum(areas), 10 * A * 3 * A)
    slanted = [RegionSpec("w", RegionKind.WATER, ((0, 0), (1, 0), (0, 1)))]
    assert rectangle_pieces(slanted) is None


def test_extruded_msh_is_hexahedral_with_groups(tmp_path):
    import meshio

    geo = martin_moyce_geometry()
    ext = write_extruded_msh(geo, tmp_path / "m.msh", cell_size=A / 10)
    assert ext.style == MeshStyle.STRUCTURED
    assert (ext.n_hex, ext.n_prism) == (100 * 30, 0)
    assert ext.zones == {"water_column": RegionKind.WATER, "air": RegionKind.AIR}
    assert ext.patches == {"walls": BoundaryKind.WALL, "atmosphere": BoundaryKind.ATMOSPHERE,
                           "front": None, "back": None}
    m = meshio.read(tmp_path / "m.msh")
    assert tmp_path.joinpath("m.msh").read_text().splitlines()[1].startswith("2.2 ")
    lo, hi = m.points.min(axis=0), m.points.max(axis=0)
    np.testing.assert_allclose(lo, [0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(hi, [10 * A, A / 10, 3 * A], rtol=1e-12)  # x, y (slab), z up
    # names unique over dimensions: gmshToFoam keys them by tag
    tags = [v[0] for v in m.field_data.values()]
    assert len(tags) == len(set(tags)) and set(m.field_data) == {
        "water_column", "air", "walls", "atmosphere", "front", "back"}


def test_vertical_bands_grade_the_structured_mesh(tmp_path):
    """Cells A/20 high below A, A/10 up to 2 A, A/4 above (A/10 long everywhere): 20 + 10
    + 4 rows of 100 cells; the node levels are exactly those spacings."""
    import meshio

    geo = martin_moyce_geometry()
    bands = ((A, 0.5), (2 * A, 1.0), (math.inf, 2.5))
    ext = write_extruded_msh(geo, tmp_path / "b.msh", cell_size=A / 10, bands=bands)
    assert ext.style == MeshStyle.STRUCTURED and (ext.n_hex, ext.n_prism) == (100 * 34, 0)
    z = np.unique(np.round(meshio.read(tmp_path / "b.msh").points[:, 2] / A, 9))
    expect = np.concatenate([np.linspace(0, 1, 21), np.linspace(1.1, 2, 10),
                             np.linspace(2.25, 3, 4)])
    np.testing.assert_allclose(z, expect, atol=1e-9)
    with pytest.raises(ValueError, match="structured"):
        write_extruded_msh(geo, tmp_path / "u.msh", cell_size=A / 10, bands=bands,
                           style=MeshStyle.UNSTRUCTURED)
    with pytest.raises(ValueError, match=r"bands\[1\].*above the previous"):
        write_extruded_msh(geo, tmp_path / "x.msh", cell_size=A / 10, bands=((A, 0.5), (A, 2)))
    assert bands_record(bands) == [[A, 0.5], [2 * A, 1.0], [None, 2.5]]  # JSON has no inf
    assert check_bands(bands_record(bands)) == bands
    with pytest.raises(ValueError, match=r"bands\[0\].*factor"):
        write_extruded_msh(geo, tmp_path / "x.msh", cell_size=A / 10, bands=((A, 0.0),))


def test_unstructured_fallback_meshes_quads(tmp_path):
    ext = write_extruded_msh(build_hydrostatic(tank_length=0.2, tank_height=0.2, water_depth=0.1),
                             tmp_path / "u.msh", cell_size=0.02, style=MeshStyle.UNSTRUCTURED)
    assert ext.style == MeshStyle.UNSTRUCTURED and ext.n_hex >= 90 and ext.n_prism == 0


def test_probe_columns_match_the_sph_names():
    geo = martin_moyce_geometry(gauges=[("G1", 2 * A)], pressure_sensors=[("Pw", 10 * A, 0.0)],
                                profile_stations=11)
    plan = plan_probes(geo, cell_size=A / 10, thickness=A / 10)
    assert plan.names == ["G1"] + [f"front:{i}" for i in range(11)] + ["Pw"]
    # a station on the back wall reads one line inside; inner stations two (+- 1e-4 cells)
    by_name = {d.name: d for d in plan.depths}
    assert len(by_name["front:0"].columns) == 1 and len(by_name["front:5"].columns) == 2
    (name, (x, y, z)), = plan.sensors
    assert name == "Pw" and x < 10 * A and z > 0.0 and math.isclose(y, A / 20)


def test_only_a_lifting_gate_is_accepted():
    """A lifting gate is modelled (tests/test_foam_gate.py); a solid moving any other
    way is refused before meshing, naming it and why."""
    import dataclasses

    geo = martin_moyce_geometry(gate=GateSpec(x=A, thickness=0.005, height=2.5 * A, speed=1.0))
    check_supported(geo)
    sideways = dataclasses.replace(geo, regions=tuple(
        dataclasses.replace(r, velocity=(1.0, 0.0)) if r.kind == RegionKind.SOLID else r
        for r in geo.regions))
    with pytest.raises(NotImplementedError, match="only one lifting gate.*gate: a solid moving"):
        run_case(sideways, cell_size=A / 10, end_time=0.1, output_interval=0.01, out_dir="unused")


# ------------------------------------------------------------------ OpenFOAM needed

@pytest.mark.openfoam
def test_dam_break_mesh_and_patch_types(openfoam, tmp_path):
    geo = martin_moyce_geometry()
    mesh = build_mesh(geo, tmp_path, cell_size=A / 10)
    assert mesh.n_cells == 100 * 30
    assert mesh.patch_types == {"walls": "wall", "atmosphere": "patch", "front": "empty",
                                "back": "empty"}
    assert mesh.patch_faces == {"walls": 30 + 100 + 30, "atmosphere": 100, "front": 3000,
                                "back": 3000}
    boundary = dict(read_foam_file(tmp_path / "constant" / "polyMesh" / "boundary")[None])
    assert {k: v["type"] for k, v in boundary.items()} == mesh.patch_types
    assert boundary["walls"]["inGroups"] == ["wall"]
    zones = (tmp_path / "constant" / "polyMesh" / "cellZones").read_text()
    assert "water_column" in zones and "air" in zones
    write_case(tmp_path, [fv_schemes(), fv_solution(CaseSettings(end_time=1, output_interval=1))])
    log = run_utility(tmp_path, "checkMesh")
    text = log.read_text()
    assert "Mesh OK." in text and "Mesh non-orthogonality Max: 0 " in text


def _hydrostatic(**kw):
    return build_hydrostatic(tank_length=0.2, tank_height=0.2, water_depth=0.1, gauges=[0.1],
                             pressure_sensors=[("bed", 0.1, 0.0), ("wall", 0.0, 0.05),
                                               ("corner", 0.2, 0.0), ("deep", 0.1, 0.02)], **kw)


def _p_exact(z, d=0.1, top=0.2):
    """p relative to the atmosphere at the tank top: water column plus the air above."""
    return RHO_W * G * (d - z) + RHO_A * G * (top - d)


@pytest.fixture(scope="module")
def hydrostatic_runs(tmp_path_factory):
    """The same tank: hydrostatic start (default), from p_rgh = 0, and on 2 processes."""
    out = {}
    for label, kw in {"default": {}, "from_zero": {"extra": {"0/p_rgh": {"internalField": 0.0}}},
                      "parallel": {"n_procs": 2}}.items():
        res = run_case(_hydrostatic(), cell_size=0.01, end_time=0.2, output_interval=0.05,
                       out_dir=tmp_path_factory.mktemp(f"hydro-{label}"), **kw)
        out[label] = res
    return out


@pytest.mark.openfoam
@pytest.mark.parametrize("label", ["default", "from_zero", "parallel"])
def test_hydrostatic_pressure(openfoam, hydrostatic_runs, label):
    res = hydrostatic_runs[label]
    assert res.stable, res.cause
    assert res.n_cells == 400 and res.t_end == pytest.approx(0.2)
    assert res.max_courant < 0.01  # at rest
    meta, t, cols = read_series(res.series_path)
    assert meta["solver"] == "openfoam" and meta["units"]["bed"] == "Pa"
    assert list(cols) == ["H1", "bed", "wall", "corner", "deep"]
    np.testing.assert_allclose(t, [0.0, 0.05, 0.1, 0.15, 0.2], atol=1e-12)
    later = t > 0  # from p_rgh = 0, t = 0 shows the unsolved initial field
    # 0.2 % of rho g d (2 Pa): the structured mesh at rest is hydrostatic to round-off,
    # cellPoint takes the wall value; the slack covers the p_rgh solver tolerance
    tol = 2e-3 * RHO_W * G * 0.1
    # in a corner the point value is the mean of the two walls' face values there (bed
    # face at z = 0, side-wall face at z = dx / 2): a head error of dx / 4
    corner_tol = RHO_W * G * 0.01 / 4 + tol
    for name, z, limit in (("bed", 0.0, tol), ("wall", 0.05, tol), ("deep", 0.02, tol),
                           ("corner", 0.0, corner_tol)):
        err = np.abs(cols[name][later] - _p_exact(z))
        assert err.max() <= limit, (name, cols[name], _p_exact(z))
    errors = [round(float(np.max(np.abs(cols[n][later] - _p_exact(z)))), 4)
              for n, z in (("bed", 0.0), ("wall", 0.05), ("deep", 0.02), ("corner", 0.0))]
    print(f"\nhydrostatic {label}: |p - p_exact| at bed, wall, deep, corner = {errors} Pa "
          f"(rho g d = {RHO_W * G * 0.1:g} Pa); solver {res.wall_time_s:.2f} s wall")
    np.testing.assert_allclose(cols["H1"], 0.1, atol=1e-6)


@pytest.mark.openfoam
def test_hydrostatic_parallel_matches_serial(openfoam, hydrostatic_runs):
    _, ts, a = read_series(hydrostatic_runs["default"].series_path)
    _, tp, b = read_series(hydrostatic_runs["parallel"].series_path)
    np.testing.assert_allclose(tp, ts)
    for k in a:
        np.testing.assert_allclose(b[k], a[k], rtol=1e-6, atol=1e-6)
    case = hydrostatic_runs["parallel"].case_dir
    assert (case / "processor1").is_dir() and (case / "log.decomposePar").is_file()


@pytest.mark.openfoam
def test_crashes_are_reported_in_one_line(openfoam, tmp_path, monkeypatch):
    geo = martin_moyce_geometry(profile_stations=21)
    base = dict(cell_size=A / 8, end_time=0.3, output_interval=0.05)
    # a fixed step 40 times the stable one: the Courant number runs away before the end
    blow = run_case(geo, out_dir=tmp_path / "blow", **{**base, "end_time": 1.0},
                    extra={"system/controlDict": {"adjustTimeStep": False, "deltaT": 0.02}})
    assert not blow.stable and "\n" not in blow.cause
    assert blow.cause.startswith("Courant number blew up") and "stopped at t = " in blow.cause
    assert 0 < blow.t_end < 1.0
    fatal = run_case(geo, out_dir=tmp_path / "fatal", **base, extra={
        "system/fvSchemes": {"divSchemes": {"div(rhoPhi,U)": ("Gauss", "noSuchScheme")}}})
    assert not fatal.stable and "\n" not in fatal.cause
    assert "FOAM FATAL IO ERROR: Unknown discretisation type noSuchScheme at t = " in fatal.cause
    summary = json.loads((tmp_path / "fatal" / "foam_result.json").read_text())
    assert summary["stable"] is False and summary["cause"] == fatal.cause
    monkeypatch.setenv("PATH", str(tmp_path / "no-bin"))
    missing = run_case(geo, out_dir=tmp_path / "missing", **base)
    assert not missing.stable
    assert missing.cause.startswith("gmshToFoam not found on PATH: install OpenFOAM v1912")


MM_T = (0.83, 1.22, 2.0, 2.55)  # Martin & Moyce's first points, T = t sqrt(2 g / a)


@pytest.fixture(scope="module")
def martin_moyce_run(tmp_path_factory):
    geo = martin_moyce_geometry()
    scale = math.sqrt(2 * G / A)
    res = run_case(geo, cell_size=A / 20, end_time=2.6 / scale, output_interval=0.05 / scale,
                   out_dir=tmp_path_factory.mktemp("martin-moyce"))
    return geo, res


@pytest.mark.openfoam
@pytest.mark.slow
def test_martin_moyce_front(openfoam, martin_moyce_run):
    """Coarse (a / 20, 12,000 cells) dry dam break: the surge front against Martin &
    Moyce (1952), judged like the SPH run: front_position on the depth profile with a
    threshold of 1 % of the column height, the experiment's time origin fitted in
    [0, 0.5) (`martin_moyce_shift`), max |Z / Z_MM - 1| over T <= 2.5 -- here within
    20 % (SPH: 5 % at 50 particles per column height)."""
    geo, res = martin_moyce_run
    assert res.stable, res.cause
    assert res.n_cells == 200 * 60
    meta, t, cols = read_series(res.series_path)
    profile = next(p for p in geo.probes if p.name == "front")
    x = np.array(profile.stations())
    depth = profile_from_columns(cols, "front")
    front = front_position(x, depth, 0.01 * 2 * A)
    T, Z = t * math.sqrt(2 * G / A), front / A
    assert T[0] == 0.0 and 1.0 <= Z[0] <= 1.06  # the column's face (mean of the 2 columns)
    assert np.all(np.diff(Z) >= -1e-9)  # the front only advances
    mass = depth[0].sum() * (x[1] - x[0])
    assert mass == pytest.approx(2 * A * A, rel=0.03)  # the column is there at t = 0
    shift, err, raw = martin_moyce_shift(T, Z)
    assert 0.0 <= shift < 0.5
    assert np.max(np.abs(err)) <= 0.20, (shift, err)
    assert np.max(np.abs(raw)) <= 0.25, raw  # unshifted: VOF on a coarse mesh runs ahead
    Tm, Zm = martin_moyce()
    print("\nMartin & Moyce front Z = x/a (OpenFOAM a/20 | experiment):")
    for Tk in MM_T:
        print(f"  T = {Tk:.2f}: Z = {np.interp(Tk, T, Z):.3f} | {np.interp(Tk, Tm, Zm):.3f}")
    print(f"  fitted shift {shift:.3f}, errors {np.round(err, 3)}, raw {np.round(raw, 3)}; "
          f"{res.n_steps} steps, {res.wall_time_s:.1f} s wall, {res.cpu_time_s:.1f} s CPU")
