"""3D SPH: the gather loop (sph.interactions3d) and the 3D neighbour walk against an
O(N^2) numpy sum, independently written from the formulas (thesis eqs. 3.19-3.30).

A random cloud of fluid particles with a few DBC wall particles, random velocities,
densities within 2 % of rho0 and their Tait pressures; the cell list sorts it and the
compiled loop sums every term. The reference sums the same formulas over all pairs
within 2h (minimum image when periodic in x), with the Wendland C2 gradient written out:
grad_i W = -5 aD (1 - q/2)^3 / h^2 (x_i - x_j), aD = 21 / (16 pi h^3).
Tolerance 1e-9 relative to the largest term (fastmath reorders sums; both are float64).
"""
from __future__ import annotations

import json
import math

import numpy as np
import pytest

from cell_sort import sort_by_cell
from sph.config import SolverConfig
from sph.interactions import make_interactions
from sph.neighbours import make_grid

DP = 0.01
LOWER = (0.0, 0.0, 0.0)
UPPER = (0.12, 0.07, 0.09)


def _cloud(seed: int, n: int, n_wall: int):
    rng = np.random.default_rng(seed)
    pos = np.vstack([rng.uniform(LOWER[a], UPPER[a], n) for a in range(3)])
    vel = rng.normal(0.0, 0.3, (3, n))
    rho = 1000.0 * (1.0 + rng.uniform(-0.02, 0.02, n))
    fluid = np.ones(n)
    fluid[rng.choice(n, n_wall, replace=False)] = 0.0
    vel[:, fluid == 0.0] = 0.0
    return pos, vel, rho, fluid, rng


def _wendland_fac(r2, h):
    ad = 21.0 / (16.0 * math.pi * h**3)
    q = np.sqrt(r2) / h
    return np.where(q < 2.0, -5.0 * ad * (1.0 - 0.5 * q) ** 3 / h**2, 0.0)


def _wendland_w(r2, h):
    ad = 21.0 / (16.0 * math.pi * h**3)
    q = np.sqrt(r2) / h
    return np.where(q < 2.0, ad * (1.0 - 0.5 * q) ** 4 * (2.0 * q + 1.0), 0.0)


def _sorted_run(config, pos, vel, rho, fluid, tau=None, period=0.0):
    """Sort by cell and call the compiled loop; arrays back in the original order."""
    upper = (LOWER[0] + period,) + UPPER[1:] if period else UPPER
    grid = make_grid(3, LOWER, upper, config.support, period_x=period)
    n = pos.shape[1]
    p, cell, start, o = sort_by_cell(grid, pos)
    b = config.tait_b
    r = rho[o].copy()
    press = b * ((r / config.rho0) ** config.gamma - 1.0)
    cs = config.c0 * (r / config.rho0) ** 3
    mass = np.full(n, config.rho0 * config.dp**3)
    ace = np.zeros((3, n))
    arho = np.zeros(n)
    vb = np.zeros(n)
    t = np.ascontiguousarray(tau[:, o]) if tau is not None else np.zeros((6, 0))
    grad_v = np.zeros((9, n)) if tau is not None else np.zeros((9, 0))
    xsph = np.zeros((3, n)) if config.xsph_eps > 0 else np.zeros((3, 0))
    loop = make_interactions(config, grid)
    loop(n, p, np.ascontiguousarray(vel[:, o]), mass, r, press / r**2, cs, 1.0 / r,
         np.ascontiguousarray(fluid[o]), cell, start, ace, arho, vb, t, grad_v, xsph, np.zeros((3, 0)),
         np.zeros((3, 0)))
    inv = np.empty(n, np.int64)
    inv[o] = np.arange(n)
    out = {"ace": ace[:, inv], "arho": arho[inv]}
    if tau is not None:
        out["grad_v"] = grad_v[:, inv]
    if config.xsph_eps > 0:
        out["xsph"] = xsph[:, inv]
    return out


def _brute_force(config, pos, vel, rho, fluid, tau=None, period=0.0):
    n = pos.shape[1]
    h = config.h
    eta2 = 0.01 * h * h
    press = config.tait_b * ((rho / config.rho0) ** config.gamma - 1.0)
    cs = config.c0 * (rho / config.rho0) ** 3
    m = config.rho0 * config.dp**3
    ace = np.zeros((3, n))
    arho = np.zeros(n)
    grad_v = np.zeros((9, n))
    xsph = np.zeros((3, n))
    hydro = config.rho0 * config.gravity / config.c0**2
    for i in range(n):
        d = pos[:, i : i + 1] - pos
        if period:
            d[0] -= period * np.round(d[0] / period)
        r2 = np.sum(d * d, axis=0)
        near = (r2 < (2 * h) ** 2) & (np.arange(n) != i)
        d, r2 = d[:, near], r2[near]
        f = _wendland_fac(r2, h)
        grad = f * d  # grad_i W_ij
        dv = vel[:, i : i + 1] - vel[:, near]
        vr = np.sum(dv * d, axis=0)
        rj, fj = rho[near], fluid[near]
        if fluid[i] == 0.0:  # DBC wall: continuity with fluid neighbours only
            arho[i] = np.sum(m * np.sum(dv * grad, axis=0) * fj)
            continue
        # pressure (3.23)
        a = -np.sum(m * (press[i] / rho[i] ** 2 + press[near] / rj**2) * grad, axis=1)
        if config.viscosity.value == "artificial":  # (3.24-3.25)
            mu = h * vr / (r2 + eta2)
            pi = np.where(vr < 0, -config.alpha * 0.5 * (cs[i] + cs[near]) * mu / (0.5 * (rho[i] + rj)), 0.0)
            a += -np.sum(m * pi * grad, axis=1)
        else:  # Lo & Shao (3.27), eta_nu2 = 0.001 h^2
            k = m * 4.0 * config.nu * np.sum(d * grad, axis=0) / ((rho[i] + rj) * (r2 + 0.001 * h * h))
            a += np.sum(k * dv, axis=1)
        if tau is not None:  # SPS force (3.28): (tau_i + tau_j) . grad W, tau/rho^2 stored
            full = np.array([[0, 3, 4], [3, 1, 5], [4, 5, 2]])
            t = tau[:, i : i + 1] + tau[:, near]
            for r_ in range(3):
                a[r_] += np.sum(m * sum(t[full[r_, c]] * grad[c] for c in range(3)))
            vol = m / rj * fj  # grad v from fluid neighbours only (sph.sps)
            for aa in range(3):
                for bb in range(3):
                    grad_v[3 * aa + bb, i] = -np.sum(vol * dv[aa] * grad[bb])
        if config.xsph_eps > 0:
            xsph[:, i] = np.sum(m / (0.5 * (rho[i] + rj)) * (-dv) * _wendland_w(r2, h) * fj, axis=1)
        ace[:, i] = a + np.array([config.body_force_x, 0.0, -config.gravity])
        # continuity (3.21) + Fourtakas diffusion (fluid pairs)
        drho = (rj - rho[i]) - hydro * d[2]
        psi = 2.0 * drho[None, :] * (-d) / (r2 + eta2)
        diff = config.delta * h * config.c0 * np.sum(psi * grad, axis=0) * m / rj * fj
        arho[i] = np.sum(m * vr * f) + np.sum(diff)
    return {"ace": ace, "arho": arho, "grad_v": grad_v, "xsph": xsph}


def _close(got, ref):
    scale = np.max(np.abs(ref))
    assert scale > 0.0
    err = np.max(np.abs(got - ref)) / scale
    assert err < 1e-9, err


@pytest.mark.parametrize("viscosity, period", [("artificial", 0.0), ("laminar", 0.0),
                                               ("artificial", 0.12)])
def test_3d_interactions_equal_brute_force(viscosity, period):
    config = SolverConfig(dim=3, dp=DP, c0=20.0, viscosity=viscosity, alpha=0.1, nu=1e-3,
                          periodic_x=period, width=UPPER[1])
    pos, vel, rho, fluid, _ = _cloud(3, 400, 40)
    got = _sorted_run(config, pos, vel, rho, fluid, period=period)
    ref = _brute_force(config, pos, vel, rho, fluid, period=period)
    _close(got["ace"], ref["ace"])
    _close(got["arho"], ref["arho"])
    # the sums are not trivially dominated by gravity: pressure forces of order g or more
    assert np.max(np.abs(ref["ace"][:2])) > config.gravity
    # all three components are non-trivial
    assert np.all(np.max(np.abs(ref["ace"][:, fluid == 1.0]), axis=1) > 1.0)


def test_3d_sps_and_xsph_equal_brute_force():
    config = SolverConfig(dim=3, dp=DP, c0=20.0, viscosity="laminar_sps", nu=1e-3,
                          xsph_eps=0.5, width=UPPER[1])
    pos, vel, rho, fluid, rng = _cloud(5, 300, 30)
    tau = rng.normal(0.0, 1e-3, (6, pos.shape[1])) * fluid
    got = _sorted_run(config, pos, vel, rho, fluid, tau=tau)
    ref = _brute_force(config, pos, vel, rho, fluid, tau=tau)
    for name in ("ace", "arho"):
        _close(got[name], ref[name])
    f = fluid == 1.0
    _close(got["grad_v"][:, f], ref["grad_v"][:, f])
    _close(got["xsph"][:, f], ref["xsph"][:, f])


def test_3d_row_walk_finds_exactly_the_brute_force_pairs():
    """The 9-row walk of a 3D grid (make_row_walk), bounded and periodic in x."""
    from sph.neighbours import brute_force_pairs, make_row_walk

    for period in (0.0, 0.12):
        upper = (LOWER[0] + period,) + UPPER[1:] if period else UPPER
        support = 0.025
        grid = make_grid(3, LOWER, upper, support, period_x=period)
        n_rows, neighbour_row = make_row_walk(grid)
        pos, *_ = _cloud(11, 500, 0)
        n = pos.shape[1]
        ps, cell, start, order = sort_by_cell(grid, pos)
        found = set()
        for i in range(n):
            c = int(cell[i])
            for row in range(n_rows):
                lo, hi, sh = neighbour_row(start, c, c % grid.shape[0], row)
                j = np.arange(lo, hi)
                d = ps[:, i : i + 1] - ps[:, j]
                d[0] -= sh
                hit = j[(np.sum(d * d, axis=0) < support**2) & (j != i)]
                found |= {(min(int(order[i]), int(order[k])), max(int(order[i]), int(order[k]))) for k in hit}
        ref = brute_force_pairs(pos, support, period_x=period)
        assert len(ref) > 3 * n
        assert found == ref


def test_planar_kernel_marginal_integrates_to_half():
    """3D depth lines use W1(s) = int int W dy dz; int_0^2h W1 ds = 1/2 (W integrates to 1)."""
    from sph.probes import kernel_marginal_table

    config = SolverConfig(dim=3, dp=DP, c0=20.0, width=0.05)
    table = kernel_marginal_table(config)
    s = np.linspace(0.0, config.support, table.size)
    integral = np.sum(0.5 * (table[1:] + table[:-1]) * np.diff(s))
    assert abs(integral - 0.5) < 1e-6
    assert table[-1] == pytest.approx(0.0, abs=1e-9 * table[0])


def test_extrude_and_side_walls_cover_the_slice():
    from geometry.particles import extrude, side_walls, slice_rows

    sec = np.array([[0.005, 0.015, 0.025], [0.005, 0.005, 0.015]])
    pos, src = extrude(sec, 0.04, 0.01)
    assert pos.shape == (3, 12) and np.array_equal(src, np.tile([0, 1, 2], 4))
    assert np.allclose(np.unique(pos[1]), [0.005, 0.015, 0.025, 0.035])
    assert np.array_equal(pos[[0, 2]][:, src == 1][:, 0], sec[:, 1])
    walls = side_walls(sec, 0.04, 0.01, 3)
    assert walls.shape == (3, 18)
    assert np.allclose(np.unique(walls[1]), [-0.025, -0.015, -0.005, 0.045, 0.055, 0.065])
    with pytest.raises(ValueError, match="width=0.035"):
        slice_rows(0.035, 0.01)


@pytest.mark.slow
def test_3d_tank_at_rest_holds_hydrostatic_pressure(tmp_path):
    """A 3D tank at rest (0.3 m long, 0.2 m of water, the ci dp 0.008 m, a slice 4 dp wide
    between 3-layer side walls, 0.5 s): the centreline sensors (0.1-0.7 d above the bed,
    all deeper than 3 dp) within 2 % of rho g (d - z), as the 2D tank (issue 2); the
    width-averaged depth within dp of d; nothing escapes or crosses a wall. Measured
    2026-12-15: +1.25 %, depth 0.2010 m, 15954 particles, 3200 steps, 200 s wall on
    shared cores."""
    from benchmarks.run import run, solver_params
    from benchmarks.scenes import get_scene, resolve

    sets = {"tank_length": "0.3", "tank_height": "0.3", "water_depth": "0.2", "width3d": "0.032"}
    spec = resolve(get_scene("hydrostatic"), solver="sph", solver_params=solver_params("sph"),
                   preset="tank", sets=sets, resolution="ci", dp=None, end_time=0.5)
    rec = run(spec, tmp_path, progress=False)
    assert rec["stable"], rec["cause"]
    cfg = json.loads((tmp_path / "config.json").read_text())["solver"]
    assert cfg["dim"] == 3 and cfg["width"] == pytest.approx(4 * rec["dp"])
    m = rec["metrics"]["pressure_error"]
    assert abs(m["error"]) <= 0.02, m
    assert rec["metrics"]["surface_depth"]["passed"], rec["metrics"]["surface_depth"]
    # the Tait law compresses the bed water by g d / c0^2; 10 % above that allowed
    assert rec["monitors"]["max_density_deviation"] < 1.10 * 9.81 * 0.2 / rec["c0"] ** 2
    assert rec["monitors"]["max_escaped"] == 0 and rec["monitors"]["max_through_wall"] == 0


def test_3d_input_errors_name_the_field():
    from benchmarks.scenes.params import SceneError
    from benchmarks.scenes.sph_options import SPH_PARAMS, sph_config
    from sph.config import ConfigError

    with pytest.raises(ConfigError, match=r"width=0\.0 is not allowed: a finite number > 0 in 3D"):
        SolverConfig(dim=3, dp=DP, c0=20.0)
    with pytest.raises(ConfigError, match=r"width=0\.1 is not allowed: 0 in 2D"):
        SolverConfig(dim=2, dp=DP, c0=20.0, width=0.1)
    options = {p.name: p.default for p in SPH_PARAMS}
    with pytest.raises(SceneError, match=r"width3d=0\.012 is not allowed: at least 2 particle spacings"):
        sph_config({**options, "width3d": 0.012}, dp=DP, reference_velocity=1.0)
    config = sph_config({**options, "width3d": 0.047}, dp=DP, reference_velocity=1.0)
    assert config.dim == 3 and config.width == pytest.approx(5 * DP)  # rounded to whole dp
