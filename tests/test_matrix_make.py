"""Matrices as data and as makefiles (no simulation here: seconds).

The run-nothing-when-nothing-changed check with real runs is in test_report.py.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import time

import pytest

from benchmarks.matrix import load, spec_of, write_table
from benchmarks.matrix_make import (control_stamp, generate, source_stamp, stamp_diff, status,
                                    with_foam_procs, write_if_changed)
from benchmarks.scenes import SCENES, SceneError

MAKE = shutil.which("make")


def _make(*args, cwd=None):
    if MAKE is None:
        pytest.fail("GNU make is not installed (apt-get install -y make)", pytrace=False)
    return subprocess.run([MAKE, *args], capture_output=True, text=True, cwd=cwd, timeout=120)


def test_ci_matrix_keeps_its_runs_and_lists_what_cannot_run():
    m = load("ci")
    ids = [r.id for r in m.runs]
    assert ids == ["hydrostatic-tank-sph-ci", "dam-break-martin-moyce-sph-ci", "dam-break-lobovsky-sph-ci",
                   "dam-break-janosi-sph-ci", "hydrostatic-tank-openfoam-ci",
                   "dam-break-martin-moyce-openfoam-ci", "dam-break-lobovsky-openfoam-ci",
                   "dam-break-janosi-openfoam-ci", "hydraulic-jump-case-5-sph-ci", "hydraulic-jump-case-5-openfoam-ci",
                   "hydraulic-jump-case-5-sph-ci-tank-adami", "hydraulic-jump-case-5-openfoam-ci-tank",
                   "hydraulic-jump-case-5-sph-ci-tank-dbc", "hydraulic-jump-case-10-openfoam-ci-toe-state-sst",
                   "spillway-chute-vattenfall-sph-ci", "spillway-chute-vattenfall-sph-ci-4-per-d1",
                   "spillway-chute-vattenfall-openfoam-ci"]
    planned = {(p.scene, p.preset, p.solver) for p in m.planned}
    assert ("dam-break", "janosi", "openfoam") not in planned  # runs now (foam_cases/gate.py)
    assert not any(p[0] == "spillway-chute" for p in planned)  # runs now (staircase mesh)


def test_foam_procs_decomposes_the_openfoam_runs_only(tmp_path):
    m = load("ci")
    two = with_foam_procs(m, 2)
    assert [r.id for r in two.runs] == [r.id for r in m.runs]
    for before, after in zip(m.runs, two.runs):
        if before.solver == "openfoam":
            assert after.sets == {**before.sets, "n_procs": "2"}
            assert "--set" in after.cli_args() and "n_procs=2" in after.cli_args()
        else:
            assert after == before
    generate(two, tmp_path / "alone")
    spec = json.loads((tmp_path / "alone" / ".make" / "hydraulic-jump-case-5-openfoam-ci.spec").read_text())
    assert "n_procs=2" in spec["command"]
    with pytest.raises(SceneError, match="--foam-procs=0"):
        with_foam_procs(m, 0)


def test_full_matrix_covers_every_preset_resolution_and_solver():
    m = load("full")
    got = {(r.scene, r.preset, r.solver, r.resolution) for r in m.runs}
    for scene in ("dam-break", "hydrostatic"):
        for preset in SCENES[scene].presets:
            for solver in ("sph", "openfoam"):
                for res in ("coarse", "medium", "fine"):
                    assert (scene, preset, solver, res) in got
    for solver in ("sph", "openfoam"):  # error against run time: three resolutions each
        for res in ("coarse", "medium", "fine"):
            assert ("hydraulic-jump", "case-5", solver, res) in got
            assert ("spillway-chute", "vattenfall", solver, res) in got
        for case in range(1, 11):  # all ten Chachereau & Chanson cases
            assert ("hydraulic-jump", f"case-{case}", solver, "coarse") in got
    assert len({r.id for r in m.runs}) == len(m.runs)


def test_jump_cases_hold_the_ten_cases_in_both_layouts():
    """Issue 4 judges cases 1-10 in both layouts: `make bench-jump-cases` runs each case
    once in the tank layout (Adami walls) and once with the prescribed inflow, with the
    same end time and window, every run a valid spec."""
    m = load("jump-cases")
    layouts = {}
    for r in m.runs:
        spec = spec_of(r)
        assert (float(r.sets["end_time"]), float(r.sets["window"])) == (5.0, 2.5), r.id
        layouts.setdefault(r.sets.get("layout", "inflow"), set()).add(r.preset)
        assert spec.dp == 0.009, r.id
    assert layouts == {"tank": {f"case-{c}" for c in range(1, 11)},
                       "inflow": {f"case-{c}" for c in range(1, 11)}}


def test_the_long_jump_matrix_runs_the_ci_specs_further():
    """`make bench-jump-long` holds the ten cases with the prescribed inflow to 10 s and
    cases 1 and 5 in the tank layout to 12 s, each with a 5 s window and otherwise the
    spec of its `make bench-jump-cases` run (same preset, layout, walls, ci spacing), and
    interFoam's case 5 with the prescribed inflow to 10 and 15 s."""
    long, short = load("jump-long"), load("jump-cases")
    foam = [r for r in long.runs if r.solver == "openfoam"]
    assert {(r.preset, r.sets.get("layout", "inflow"), float(r.sets["end_time"]),
             float(r.sets["window"])) for r in foam} == {("case-5", "inflow", 10.0, 5.0),
                                                          ("case-5", "inflow", 15.0, 10.0)}
    assert all(spec_of(r).dp == 0.009 for r in foam)

    def key(r):
        return r.preset, r.sets.get("layout", "inflow"), r.sets.get("wall")
    shorts = {key(r): r for r in short.runs}
    layouts = {}
    for r in (r for r in long.runs if r.solver == "sph"):
        spec = spec_of(r)
        assert key(r) in shorts, r.id
        assert spec.dp == spec_of(shorts[key(r)]).dp == 0.009, r.id
        assert float(r.sets["window"]) == 5.0, r.id
        end = {"inflow": 10.0, "tank": 12.0}[key(r)[1]]
        assert float(r.sets["end_time"]) == spec.params["end_time"] == end, r.id
        layouts.setdefault(key(r)[1], set()).add(r.preset)
    assert layouts == {"inflow": {f"case-{c}" for c in range(1, 11)}, "tank": {"case-1", "case-5"}}


def test_tank_matrices_pair_the_solvers_on_the_same_work():
    """The tank layout's companion matrices hold what their Make targets promise: the ten
    cases in interFoam as in SPH (same presets, same end time and window), and case 5 at
    4 / 5 / 6 across the opening in both solvers, each resolving to a valid spec."""
    sph, foam = load("jump-cases"), load("jump-cases-openfoam")

    def cases(m, solver):
        return {(r.preset, r.resolution, r.end_time, r.sets.get("end_time"), r.sets.get("window"))
                for r in m.runs if r.solver == solver and r.sets.get("layout") == "tank"}
    assert len(cases(foam, "openfoam")) == 10
    assert {c[0] for c in cases(foam, "openfoam")} == {c[0] for c in cases(sph, "sph")}
    res = load("jump-tank-resolution")
    dps = {}
    for r in res.runs:
        spec = spec_of(r)
        dps.setdefault(r.solver, set()).add(round(spec.dp, 6))
        assert r.sets["layout"] == "tank" and r.case_variant == "tank"
    assert dps["sph"] == dps["openfoam"] == {0.009, 0.0072, 0.006}
    assert len({r.id for r in res.runs}) == len(res.runs)
    fed = load("jump-tank-flow")  # the flow-fed tank: every case in both solvers, alike
    pairs = {}
    for r in fed.runs:
        spec = spec_of(r)
        assert spec.params["tank_feed"] == "flow" and spec.params["layout"] == "tank"
        pairs.setdefault(r.preset, {})[r.solver] = (round(spec.dp, 6), spec.params["end_time"],
                                                    spec.params["window"])
    assert pairs and all(p["sph"] == p["openfoam"] for p in pairs.values())
    toe = load("jump-toe")  # the tailwater placing the toe: both solvers on the same specs
    pairs = {}
    for r in toe.runs:
        spec = spec_of(r)
        measured_inflow = spec.params["inflow_depth"] > 0.0  # the flume's d1 at the inlet
        variant = f"toe-{spec.params['layout']}" + ("-d1" if measured_inflow else "")
        assert spec.params["tailwater"] == "toe" and r.case_variant == variant
        if spec.params["layout"] == "tank":
            assert spec.params["tank_feed"] == "flow"
        pairs.setdefault((r.preset, variant), {})[r.solver] = (
            round(spec.dp, 6), spec.params["end_time"], spec.params["window"],
            spec.params["inflow_depth"])
    # both solvers on the same spec, or the missing solver's run listed as planned
    planned = {(p.preset, p.solver) for p in toe.planned}
    for (preset, _), p in pairs.items():
        if len(p) == 2:
            assert p["sph"] == p["openfoam"], preset
        else:
            assert all((preset, s) in planned for s in {"sph", "openfoam"} - set(p)), preset
    assert sum(len(p) == 2 for p in pairs.values()) == 7


def test_bad_matrix_entries_name_the_field(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text('[[run]]\nscene = "hydrostatic"\nsolver = "sph"\nresolution = "ci"\n'
                   '[[planned]]\nscene = "hydraulic-jump"\n')
    with pytest.raises(SceneError, match="planned"):
        load(str(bad))
    bad.write_text('[[run]]\nscene = "hydrostatic"\nsolver = "sph"\nresolution = "ci"\nend_time = "x"\n')
    with pytest.raises(SceneError, match="end_time"):
        load(str(bad))


def test_generated_makefile_lists_every_run_and_reruns_nothing_when_regenerated(tmp_path):
    m = load("ci")
    mk = generate(m, tmp_path / "ci")
    text = mk.read_text()
    for r in m.runs:
        assert f"{tmp_path / 'ci' / r.id / 'summary.json'}:" in text
    dry = _make("-n", "-f", str(mk))
    assert dry.returncode == 0, dry.stderr
    assert dry.stdout.count(" run ") >= len(m.runs)  # every run would start: nothing exists
    # a stamp's mtime only moves when its content changes
    stamps = sorted((tmp_path / "ci" / ".make").iterdir())
    before = {p.name: p.stat().st_mtime_ns for p in stamps}
    time.sleep(0.02)
    generate(m, tmp_path / "ci")
    assert {p.name: p.stat().st_mtime_ns for p in stamps} == before
    listing = json.loads((tmp_path / "ci" / ".make" / "matrix.json").read_text())
    assert [r["id"] for r in listing["runs"]] == [r.id for r in m.runs]
    code, line = status(m, tmp_path / "ci")
    assert code == 1 and "NO RESULT" in line
    table = write_table(tmp_path / "ci", m).read_text()
    assert table.count("missing (not run)") == len(m.runs)
    for p in m.planned:  # every planned run is listed as missing, with its reason
        assert f"missing: {p.note}" in table


def test_source_stamp_follows_content_not_mtime(tmp_path):
    for rel in ("sph/a.py", "geometry/g.py", "benchmarks/run.py", "pyproject.toml", "tests/t.py"):
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text("x = 1\n")
    first = source_stamp("sph", tmp_path)
    assert "sph/a.py" in first and "geometry/g.py" in first and "tests/t.py" not in first
    os.utime(tmp_path / "sph" / "a.py", (1, 1))
    assert source_stamp("sph", tmp_path) == first
    (tmp_path / "tests" / "t.py").write_text("x = 2\n")  # not an input of any run
    assert source_stamp("sph", tmp_path) == first
    (tmp_path / "sph" / "a.py").write_text("x = 2\n")
    assert source_stamp("sph", tmp_path) != first
    assert stamp_diff(first, source_stamp("sph", tmp_path)) == ["sph/a.py"]
    stamp = tmp_path / "stamp"
    assert write_if_changed(stamp, "a") and not write_if_changed(stamp, "a") and write_if_changed(stamp, "b")


def test_a_changed_controller_reruns_the_controlled_runs_only(tmp_path):
    """The toe-placing runs record the controller's code hash in their spec; the runs
    without a control do not, so editing benchmarks/toe_control.py stales only the former."""
    m = load("jump-toe")
    controlled = [r for r in m.runs if spec_of(r).scene.has_control(spec_of(r).params)]
    assert controlled, "the jump-toe matrix runs the toe control"
    generate(m, tmp_path / "toe")
    spec = json.loads((tmp_path / "toe" / ".make" / f"{controlled[0].id}.spec").read_text())
    assert set(spec["control_sources"]) == {"benchmarks/toe_control.py"}
    ci = load("ci")
    generate(ci, tmp_path / "ci")
    for r in ci.runs:  # no control there: nothing to rerun when the controller changes
        assert "control_sources" not in json.loads((tmp_path / "ci" / ".make" / f"{r.id}.spec").read_text())
    root = tmp_path / "root"
    (root / "benchmarks").mkdir(parents=True)
    (root / "benchmarks" / "toe_control.py").write_text("GAIN = 1\n")
    first = control_stamp(root)
    (root / "benchmarks" / "toe_control.py").write_text("GAIN = 2\n")
    assert control_stamp(root) != first


def test_out_path_make_cannot_handle_is_refused(tmp_path):
    with pytest.raises(SceneError, match="no spaces"):
        generate(load("ci"), tmp_path / "with space")
