"""interFoam under a boundary control (foam_cases.controlled): the run goes in chunks of
the control's interval, the control sees the probe values of every written time, and
the outlet's level conditions in the last written time are the new level's.

* no OpenFOAM needed: the chunk times; two chunks' runs merged;
* OpenFOAM needed (FAIL, not skip, when it is missing): the new level's conditions
  written into a time folder and read back; a short controlled run of the case-5 jump
  (inflow layout, 0.02 m cells, 0.3 s) that restarts at each control time and ends
  with the level the control asked for.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from benchmarks.analytic import CHACHEREAU_CHANSON_CASES
from foam_cases.case import CaseSettings, case_files, open_boundaries, write_case
from foam_cases.controlled import _merged, apply_level, chunk_ends
from foam_cases.foamio import read_foam_file
from foam_cases.run import build_mesh, run_case
from foam_cases.runner import SolverRun
from geometry.control import OUTLET_LEVEL
from geometry.hydraulic_jump import build_hydraulic_jump

CASE5 = CHACHEREAU_CHANSON_CASES[4]


def face_list(v) -> np.ndarray:
    """A face list as written (``("nonuniform", "List<scalar>", n, values)``) or as read back."""
    return np.asarray(v[3] if isinstance(v, tuple) else v, float)


def geometry():
    return build_hydraulic_jump(layout="inflow", d1=0.036, q=CASE5.q, d2=CASE5.d2, width=CASE5.width)


def test_chunks_end_at_every_interval_and_at_the_end_time():
    assert chunk_ends(1.5, 0.5) == [0.5, 1.0, 1.5]
    assert chunk_ends(1.2, 0.5) == [0.5, 1.0, 1.2]
    assert chunk_ends(0.3, 0.5) == [0.3]


def test_two_chunks_make_one_run():
    a = SolverRun(True, "", 0.5, 100, 10.0, 9.0, 0.8, None, 0,
                  {"max_courant": 0.8, "cumulative_continuity_error": 1e-9, "alpha_min": -1e-6})
    b = SolverRun(False, "blow-up", 0.7, 40, 5.0, 4.0, 3.0, None, 1,
                  {"max_courant": 3.0, "cumulative_continuity_error": 2e-9, "alpha_min": -2e-6})
    m = _merged(a, b)
    assert (m.n_steps, m.wall_time_s, m.cpu_time_s, m.max_courant) == (140, 15.0, 13.0, 3.0)
    assert (m.stable, m.cause, m.t_end) == (False, "blow-up", 0.7)
    assert m.monitors["cumulative_continuity_error"] == pytest.approx(3e-9)
    assert m.monitors["alpha_min"] == -2e-6


@pytest.mark.openfoam
def test_a_new_level_is_written_into_the_time_folder(openfoam, tmp_path):
    geo = geometry()
    mesh = build_mesh(geo, tmp_path, cell_size=0.02)
    s = CaseSettings(end_time=1.0, output_interval=0.1)
    write_case(tmp_path, case_files(geo, mesh, s))
    ob = open_boundaries(geo, mesh, s)
    before = read_foam_file(tmp_path / "0" / "p_rgh")["boundaryField"]
    apply_level(tmp_path, "0", ["outlet"], ob, 0.21)
    p = read_foam_file(tmp_path / "0" / "p_rgh")["boundaryField"]
    alpha = read_foam_file(tmp_path / "0" / "alpha.water")["boundaryField"]
    np.testing.assert_allclose(face_list(p["outlet"]["p"]), ob.outlet_p("outlet", 0.21))
    np.testing.assert_array_equal(alpha["outlet"]["inletValue"], ob.wet("outlet", 0.21))
    assert {k: v for k, v in p.items() if k != "outlet"}.keys() == {
        k for k in before if k != "outlet"}
    assert p["inlet"] == before["inlet"]


class StepControl:
    """Holds the level d2 until 0.1 s, then 1.1 d2; records what it was given."""

    interval = 0.1

    def __init__(self, names):
        self.initial = {OUTLET_LEVEL: CASE5.d2}
        self.names, self.seen = names, []

    def __call__(self, t, values):
        self.seen.append((t, set(self.names) <= set(values)))
        return {OUTLET_LEVEL: 1.1 * CASE5.d2} if t >= 0.1 - 1e-9 else None


@pytest.mark.openfoam
@pytest.mark.slow
def test_a_controlled_run_restarts_at_the_control_times_with_the_new_level(openfoam, tmp_path):
    geo = geometry()
    names = [f"toe:{i}" for i in range(next(p for p in geo.probes if p.name == "toe").n)]
    control = StepControl(names)
    res = run_case(geo, cell_size=0.02, end_time=0.3, output_interval=0.05, out_dir=tmp_path,
                   control=control, timeout_s=300)
    assert res.stable, res.cause
    assert math.isclose(res.t_end, 0.3, rel_tol=1e-6)
    log = res.log_path.read_text()
    assert log.count("Starting time loop") == 3  # 0-0.1, 0.1-0.2, 0.2-0.3
    # every written time reached the control once (t = 0 first, as SPH's first output),
    # with every column of the toe profile
    times = [t for t, _ in control.seen]
    np.testing.assert_allclose(times, np.arange(7) * 0.05, atol=1e-9)
    assert all(complete for _, complete in control.seen)
    # the last time's outlet holds 1.1 d2: p grew by (rho_w - rho_a) g 0.1 d2 on the faces
    # wet at both levels (p = rho_w g (L - z) + rho_a g (h_ref - L) under L)
    case = res.case_dir
    p0 = face_list(read_foam_file(case / "0" / "p_rgh")["boundaryField"]["outlet"]["p"])
    p1 = face_list(read_foam_file(case / "0.3" / "p_rgh")["boundaryField"]["outlet"]["p"])
    s = CaseSettings(end_time=0.3, output_interval=0.05)
    rise = (s.rho_water - s.rho_air) * s.gravity * 0.1 * CASE5.d2
    alpha0 = read_foam_file(case / "0" / "alpha.water")["boundaryField"]["outlet"]
    wet = np.asarray(alpha0["inletValue"]) == 1.0
    assert wet.sum() > 3
    np.testing.assert_allclose(p1[wet] - p0[wet], rise, rtol=1e-9)
    assert res.n_steps > 0 and res.series_path is not None
