"""Issue 6 monitors and the stability suite, without running a solver: the SPH energy,
mass and bed-pressure monitors on synthetic states, the interFoam log monitors
(continuity, alpha bounds), the stability matrix's cases, and the stability table."""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from benchmarks.matrix import load_matrix, spec_of
from benchmarks.stability import case_row, write_stability_table
from foam_cases.monitor import LogMonitor
from sph.energy import EnergyMonitor, OpenBoundaryBudget, bed_segments

G, RHO0, DP = 9.81, 1000.0, 0.01
TANK = [np.array([[0.0, 1.0], [0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])]  # walls: left, bed, right


class _State(dict):
    arrays = property(lambda self: self)


def _column(nx=20, nz=10, noise=0.0):
    x, z = np.meshgrid((np.arange(nx) + 0.5) * DP, (np.arange(nz) + 0.5) * DP)
    pos = np.vstack([x.ravel(), z.ravel()])
    n = pos.shape[1]
    depth = nz * DP
    press = RHO0 * G * (depth - pos[1]) + noise * RHO0 * G * depth * np.random.default_rng(0).standard_normal(n)
    return _State(pos=pos, vel=np.zeros((2, n)), mass=np.full(n, RHO0 * DP * DP),
                  kind=np.zeros(n, np.int8), press=press)


def _monitor(state, **kw):
    return EnergyMonitor(rho0=RHO0, gravity=G, dp=DP, support=4 * DP, state=state,
                         n=state["pos"].shape[1], wall_lines=TANK, **kw)


def test_bed_is_the_flat_wall_segments():
    segs = bed_segments(TANK)
    assert segs.shape == (1, 2, 2) and np.allclose(segs[0], [[0, 0], [1, 0]])


def test_energy_growth_mass_balance_and_bed_noise():
    s = _column()
    mon = _monitor(s)
    n = s["pos"].shape[1]
    v = mon(s, n)
    assert v["energy_growth"] == 0.0 and v["mass_error"] == 0.0
    assert v["bed_pressure_noise"] < 1e-12  # hydrostatic: piezometric pressure is uniform
    s["vel"][0] = 0.3  # kinetic energy from nowhere: growth = KE / (M0 g H)
    m0 = s["mass"].sum()
    expect = 0.5 * m0 * 0.09 / (m0 * G * mon.height)
    assert math.isclose(mon(s, n)["energy_growth"], expect, rel_tol=1e-12)
    assert mon.cause(mon(s, n), 0.1) == ""  # below the 0.1 limit
    s["vel"][0] = 2.0
    assert "energy grew" in mon.cause(mon(s, n), 0.1)
    # one particle gone (escaped): a mass error of 1/n, unless it went out through an outlet
    assert math.isclose(mon(s, n - 1)["mass_error"], -1.0 / n)
    mass = s["mass"][0]
    assert mon(s, n - 1, OpenBoundaryBudget(mass_out=mass))["mass_error"] == pytest.approx(0.0, abs=1e-15)
    noisy = _column(noise=0.05)
    assert 0.03 < _monitor(noisy)(noisy, n)["bed_pressure_noise"] < 0.07  # RMS 0.05 rho g H, less the bin means


def test_open_scene_energy_is_booked_against_the_inflow_and_outflow():
    """G = (E - E0 - (W_in - W_out)) / (M0 g H): energy brought in by the inlet is no
    growth; the same energy without the inflow booked is."""
    s = _column()
    mon = _monitor(s)
    n = s["pos"].shape[1]
    s["vel"][0] = 5.0
    ke = 0.5 * s["mass"].sum() * 25.0
    assert mon(s, n, OpenBoundaryBudget(energy_in=ke))["energy_growth"] == pytest.approx(0.0, abs=1e-12)
    assert mon(s, n, OpenBoundaryBudget(energy_in=2 * ke, energy_out=ke))["energy_growth"] == pytest.approx(0.0, abs=1e-12)
    grown = mon(s, n, OpenBoundaryBudget(energy_in=0.5 * ke))
    assert grown["energy_growth"] == pytest.approx(0.5 * ke / mon.energy_scale)
    assert "energy grew" in mon.cause(grown, 0.0)


def test_foam_log_continuity_and_alpha_bounds():
    mon = LogMonitor()
    for line in ["Starting time loop", "Time = 0.01",
                 "Phase-1 volume fraction = 0.186  Min(alpha.water) = -2e-06  Max(alpha.water) = 1.00001",
                 "time step continuity errors : sum local = 5.2e-06, global = -3e-21, cumulative = -3e-21",
                 "Time = 0.02",
                 "time step continuity errors : sum local = 2.5e-07, global = 1e-08, cumulative = -1.1e-08"]:
        mon.feed(line)
    m = mon.monitors()
    assert m["max_continuity_error"] == 5.2e-06 and m["cumulative_continuity_error"] == 1.1e-08
    assert m["alpha_min"] == -2e-06 and m["alpha_max"] == 1.00001 and not mon.abort
    mon.feed("Phase-1 volume fraction = 0.2  Min(alpha.water) = -0.3  Max(alpha.water) = 1.0")
    assert mon.abort.startswith("alpha.water unbounded (min -0.3")
    nan = LogMonitor()
    nan.feed("time step continuity errors : sum local = nan, global = nan, cumulative = nan")
    assert "continuity error is NaN" in nan.abort


def test_stability_matrix_has_the_issue_cases():
    runs = load_matrix("stability")
    sets = {r.id: r.sets for r in runs}
    for r in runs:
        spec_of(r)  # every case resolves (values in range)
    flat = [(r.solver, k, v) for r in runs for k, v in r.sets.items()]
    assert ("sph", "c0", "1484.0") in flat and ("sph", "float32", "True") in flat
    assert ("sph", "cfl", "0.6") in flat and ("sph", "column_height", "0.6") in flat
    assert any(s.get("alpha") == "0.0" and s.get("density_diffusion") == "none" for s in sets.values())
    assert any(float(s.get("c0_coefficient", 10)) < 10 for s in sets.values())
    assert ("openfoam", "max_co", "0.25") in flat and ("openfoam", "max_co", "2.0") in flat
    assert any(r.solver == "openfoam" and "cell_factor" in r.sets for r in runs)
    # the jumps: Fr1 = 8 and 10 (SPH; 10 in interFoam too), d1 / 3 and d1 / 10
    jumps = [r for r in runs if r.scene == "hydraulic-jump"]
    fr1 = {(r.solver, float(r.sets["fr1"])) for r in jumps if "fr1" in r.sets}
    assert {("sph", 8.0), ("sph", 10.0), ("openfoam", 10.0)} <= fr1
    across = {round(s.scene.reference_length(s.params) / s.dp, 6)
              for s in (spec_of(r) for r in jumps if r.preset == "case-5")}
    assert {3.0, 10.0} <= across  # particles across the inflow depth


def _summary(solver="sph", stable=True, cause=None, **monitors):
    return {"scene": "dam-break", "solver": solver, "stable": stable, "cause": cause, "t_end": 0.1,
            "wall_time_s": 1.0, "n_steps": 10, "n_particles": 100, "where": {"particle": 3, "position": [0.1, 0.2]},
            "files": {"last_good": "vtk/last_good.vtp"} if not stable else {},
            "parameters": {"overrides": {}, "end_time": 0.1}, "monitors": monitors}


def test_case_outcomes():
    ok = dict(max_density_deviation=0.004, max_escaped=0, max_through_wall=0, max_energy_growth=0.001)
    assert case_row("a", _summary(**ok))["outcome"] == "stable"
    row = case_row("b", _summary(**(ok | {"max_density_deviation": 0.05, "max_escaped": 2})))
    assert row["outcome"] == "completed, monitors out of bounds"
    assert "max_density_deviation 0.05 > 0.01" in row["cause"] and "max_escaped 2 > 0" in row["cause"]
    row = case_row("c", _summary(stable=False, cause="density deviation 0.2 exceeds", **ok))
    assert row["outcome"] == "unstable" and row["where"]["particle"] == 3
    foam = case_row("d", _summary("openfoam", alpha_min=-0.01, alpha_max=1.0))
    assert foam["outcome"] == "completed, monitors out of bounds" and "alpha_min" in foam["cause"]
    assert case_row("e", None)["outcome"] == "missing"


def test_stability_table_from_summaries(tmp_path):
    runs = load_matrix("stability")
    first = tmp_path / runs[0].id
    first.mkdir()
    (first / "summary.json").write_text(json.dumps(_summary(max_density_deviation=0.002)))
    md = write_stability_table(tmp_path).read_text()
    assert f"| {runs[0].id} | stable |" in md and f"| {runs[1].id} | missing |" in md
    data = json.loads((tmp_path / "stability.json").read_text())
    assert len(data["cases"]) == len(runs)


def test_fluid_trapped_in_a_wall_is_found_by_its_depth_behind_the_wall():
    """`HealthCheck.trapped`: fluid deeper than the given depth behind a wall (the bed of
    a 1 m x 1 m tank, walls left, bottom, right, open top) -- not fluid at the surface,
    not fluid just past it, not fluid above the open top, not walls."""
    from sph.diagnostics import HealthCheck

    container = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    check = HealthCheck(rho0=RHO0, max_density_deviation=0.1, container=container,
                        wall_lines=TANK, open_lines=[np.array([[1.0, 1.0], [0.0, 1.0]])])
    pts = np.array([[0.5, 0.5], [0.5, -0.004], [0.5, -0.03], [-0.05, 0.5], [0.5, 1.2], [0.3, -0.05]]).T
    kind = np.array([0, 0, 0, 0, 0, 1], np.int8)  # the last: a wall particle
    s = _State(pos=pts, kind=kind)
    assert check.trapped(s, 6, depth=0.01).tolist() == [2, 3]
    assert check.trapped(s, 6, depth=0.0).size == 0  # 0: the removal is off
    assert check._through_wall(pts[:, kind == 0]).tolist() == [1, 2, 3]  # counted, all of them


@pytest.mark.parametrize("clumped, near_outlet", [(True, True), (False, False)])
def test_density_failure_names_a_clump_and_the_outlet_beside_it(clumped, near_outlet):
    """A fluid particle over the density limit: when other fluid particles sit within 0.3
    dp of it the cause names the clump (the tensile instability), and the outlet segment
    within 3 dp; a lone compressed particle away from any open boundary keeps the
    compressibility advice."""
    from sph.diagnostics import HealthCheck

    dp = 0.01
    container = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
    outlet = np.array([[1.0, 0.0], [1.0, 0.5]])
    check = HealthCheck(rho0=RHO0, max_density_deviation=0.1, container=container,
                        wall_lines=TANK, open_lines=[outlet], dp=dp, boundary_lines=[outlet])
    x0 = 0.99 if near_outlet else 0.5
    pts = [[x0, 0.1], [x0 + 0.001, 0.1], [x0, 0.102], [0.3, 0.3]] if clumped else \
          [[x0, 0.1], [x0 + dp, 0.1], [x0, 0.1 + dp], [0.3, 0.3]]
    n = len(pts)
    s = _State(pos=np.array(pts, float).T, vel=np.zeros((2, n)), rho=np.full(n, RHO0),
               kind=np.zeros(n, np.int8))
    s["rho"][0] = 1.12 * RHO0
    h = check(1.0, s, n, n)
    assert not h.ok and "particle 0" in h.cause
    assert ("clump of 3 fluid particles" in h.cause) is clumped
    assert ("from an inlet or outlet segment" in h.cause) is near_outlet
    assert ("too compressible" in h.cause) is not clumped
