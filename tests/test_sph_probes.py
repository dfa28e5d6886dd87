"""SPH probes: the depth of a line is the water volume per unit length (exact column
integral through the kernel's 1D marginal), the pressure sensor a Shepard average."""
from __future__ import annotations

import numpy as np
import pytest

from geometry.dam_break import build_hydrostatic
from geometry.particles import sample_particles
from geometry.probes import FlowSection, VelocityProfile
from sph.config import SolverConfig
from sph.initial import hydrostatic_initial_density
from sph.neighbours import make_grid
from sph.particles import allocate_state
from sph.probes import ProbeSampler, kernel_marginal_table
from sph.step import ARRAY_ARGS, make_step


def _tank_at_rest(geo, dp: float, reach: int = 1):
    """(config, grid, state, n active, top of the bounding box) of a tank at rest, sorted and
    with its pressure from the equation of state (the step's `refresh`)."""
    c = SolverConfig(dp=dp, c0=20.0)
    parts = sample_particles(geo, dp)
    m = 4 * dp + c.support
    x0, z0, x1, z1 = geo.bbox
    grid = make_grid(2, (x0 - m, z0 - m), (x1 + m, z1 + m), c.support, 0.0, reach=reach)
    rho = hydrostatic_initial_density(c, parts.pos, parts.kind)
    state = allocate_state(c, grid, parts.pos, parts.kind, parts.body, rho)
    n = make_step(c, grid).refresh(state.n, *[state[k] for k in ARRAY_ARGS])
    return c, grid, state, n, z1


@pytest.mark.parametrize("kernel", ["wendland_c2", "cubic_spline"])
def test_marginal_integrates_to_one(kernel):
    c = SolverConfig(dp=0.01, c0=10.0, kernel=kernel)
    table = kernel_marginal_table(c)
    s = np.linspace(0.0, c.support, table.size)
    assert abs(2.0 * np.trapezoid(table, s) - 1.0) < 1e-6  # int over the line of int W dz = 1
    assert table[-1] == 0.0 and np.all(np.diff(table) <= 1e-12)  # decreasing to 0 at 2h


@pytest.mark.parametrize("reach", [1, 2])
def test_tank_depth_and_pressure_at_rest(reach):
    """Gauges and a pressure sensor in a tank at rest, on grids of 1 and 2 cells per
    kernel support (`sph.neighbours.Grid.reach`: the probes walk 3 or 5 cell columns)."""
    depth, dp = 0.3, 0.01
    geo = build_hydrostatic(tank_length=0.5, tank_height=0.5, water_depth=depth,
                            gauges=[("mid", 0.25), ("wall", 0.0)], pressure_sensors=[("p", 0.25, 0.1)])
    c, grid, state, n, z1 = _tank_at_rest(geo, dp, reach)
    values = ProbeSampler(c, grid, geo.probes, z_limit=z1).sample(state, n)
    fluid = state["fluid"][:n] > 0
    expected = float(np.mean(state["mass"][:n][fluid])) / c.rho0 / dp * (depth / dp)  # mass per length / rho0
    # the column integral is exact per particle; what is left is the lattice sum of the
    # marginal over the particle columns, sum_i W1(x - x_i) dp = 1 up to the same order
    # as the kernel's lattice moments at h = sqrt(2) dp (6e-3, tests/test_sph_kernels.py)
    assert values["mid"] == pytest.approx(expected, rel=5e-3)
    assert values["wall"] == pytest.approx(0.5 * expected, rel=0.05)  # half the kernel is in the wall
    assert values["p"] == pytest.approx(c.rho0 * c.gravity * (depth - 0.1), rel=0.02)


def test_flow_section_momentum_flux_and_its_coefficient():
    """A flow section's ``:momentum`` column is int u^2 dz through the same column
    integral as the flow rate: for a uniform u0 it is exactly u0 q; for the linear
    profile u = a z it gives the momentum coefficient beta = d int u^2 dz / q^2 = 4/3
    (Chanson 2004), up to the kernel's smoothing at the bed and surface."""
    depth, dp = 0.3, 0.01
    geo = build_hydrostatic(tank_length=0.5, tank_height=0.5, water_depth=depth,
                            gauges=[("mid", 0.25)])
    probes = [*geo.probes, FlowSection("q", x=0.25, z0=0.0, z1=0.5)]
    c, grid, state, n, z1 = _tank_at_rest(geo, dp)
    sampler = ProbeSampler(c, grid, probes, z_limit=z1)
    assert sampler.names[-2:] == ["q", "q:momentum"]
    fluid = state["fluid"][:n] > 0
    u0 = 0.7
    state["vel"][0][:n] = np.where(fluid, u0, 0.0)
    v = sampler.sample(state, n)
    assert v["q"] == pytest.approx(u0 * v["mid"], rel=1e-12)
    assert v["q:momentum"] == pytest.approx(u0 * v["q"], rel=1e-12)
    state["vel"][0][:n] = np.where(fluid, 2.0 * state["pos"][1][:n], 0.0)  # u = 2 z
    v = sampler.sample(state, n)
    beta = v["mid"] * v["q:momentum"] / v["q"] ** 2
    assert beta == pytest.approx(4.0 / 3.0, rel=0.02)


def test_velocity_profile_is_the_shepard_velocity_of_the_water():
    """A VelocityProfile's ``:a`` column is the Shepard sum of the fluid (1 in the water
    up to the lattice moments, 0 beyond the kernel's reach above the surface) and
    ``:au / :a`` the Shepard-interpolated velocity: exactly u0 for a uniform u0, 2 z for
    u = 2 z away from the bed and the surface (linear fields are interpolated exactly by
    a symmetric neighbourhood)."""
    depth, dp = 0.3, 0.01
    geo = build_hydrostatic(tank_length=0.5, tank_height=0.5, water_depth=depth)
    profile = VelocityProfile("U", x=0.25, z0=0.0, z1=0.5, n=10)  # z = 0.025, 0.075, ... 0.475
    c, grid, state, n, z1 = _tank_at_rest(geo, dp)
    sampler = ProbeSampler(c, grid, [*geo.probes, profile], z_limit=z1)
    fraction, velocity = profile.columns()
    assert sampler.names[-20:] == fraction + velocity
    fluid = state["fluid"][:n] > 0
    z = np.array(profile.points())
    state["vel"][0][:n] = np.where(fluid, 0.7, 0.0)
    v = sampler.sample(state, n)
    a = np.array([v[k] for k in fraction])
    au = np.array([v[k] for k in velocity])
    water = z < depth - c.support
    np.testing.assert_allclose(a[water], 1.0, rtol=0.01)
    np.testing.assert_array_equal(a[z > depth + c.support], 0.0)
    np.testing.assert_allclose(au[a > 0] / a[a > 0], 0.7, rtol=1e-12)
    state["vel"][0][:n] = np.where(fluid, 2.0 * state["pos"][1][:n], 0.0)
    v = sampler.sample(state, n)
    inner = water & (z > c.support)
    u = np.array([v[k] for k in velocity])[inner] / np.array([v[k] for k in fraction])[inner]
    np.testing.assert_allclose(u, 2.0 * z[inner], rtol=0.01)
