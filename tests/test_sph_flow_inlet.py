"""A flow inlet (sph.open_boundaries, mode FLOW: a pump feeding a reservoir) against
mass conservation.

A closed tank of length L with a flow inlet over the lower part of its back wall and
no other opening fills at exactly

    dH/dt = q / L,      q = U * segment length (per unit width),

whatever the level does relative to the segment's top: the inlet prescribes the flow,
the level is free, and the band's hydrostatic density follows the level it measures
(so the pressure behind the inflow is the tank's, not the initial level's).
"""
from __future__ import annotations

import numpy as np
import pytest

from geometry.model import Boundary, BoundaryKind, Region, RegionKind, SceneGeometry
from geometry.probes import DepthGauge
from geometry.series import read_series
from sph.config import SolverConfig
from sph.neighbours import make_grid
from sph.open_boundaries import make_open_boundaries
from sph.open_boundary_specs import (FLOW, INLET, LEVEL_MODE, LEVEL_WAVE_TIMES, SPEED, SURFACE,
                                     Inlet, OpenBoundaryError, Outlet, hydrostatic_rho,
                                     spec_arrays)
from sph.run import RunOptions, simulate

DP = 0.005
TANK = 0.3  # tank length [m]
TOP = 0.2
H0 = 0.05  # the initial level = the inlet segment's top [m]
Q = 0.006  # m^2/s: dH/dt = q / L = 0.02 m/s
END = 1.0


def _rect(x0, z0, x1, z1):
    return np.array([[x0, z0], [x1, z0], [x1, z1], [x0, z1]], float)


def fed_tank() -> SceneGeometry:
    """Water [0, L] x [0, H0]; the back wall x = 0 an inlet below H0, a wall above; bed
    and far wall closed; the top open to the atmosphere."""
    regions = (Region("water", RegionKind.WATER, _rect(0, 0, TANK, H0)),
               Region("air", RegionKind.AIR, _rect(0, H0, TANK, TOP)))
    boundaries = (Boundary("back", BoundaryKind.WALL, np.array([[0, TOP], [0, H0]], float)),
                  Boundary("inlet", BoundaryKind.INLET, np.array([[0, H0], [0, 0]], float)),
                  Boundary("walls", BoundaryKind.WALL, np.array([[0, 0], [TANK, 0], [TANK, TOP]], float)),
                  Boundary("atmosphere", BoundaryKind.ATMOSPHERE, np.array([[TANK, TOP], [0, TOP]], float)))
    return SceneGeometry(scene="fed-tank", dim=2, regions=regions, boundaries=boundaries,
                         probes=tuple(DepthGauge(f"level{k}", (k + 0.5) * TANK / 6, 0.0, TOP) for k in range(6)),
                         domain_polygon=_rect(0, 0, TANK, TOP), bbox=(-0.03, -0.03, TANK + 0.03, TOP + 0.03),
                         parameters={"derived": {"inlet": {"kind": "flow", "level": H0,
                                                           "velocity": Q / H0}}})


@pytest.mark.slow
def test_a_tank_fed_through_a_flow_inlet_fills_at_q_over_its_length(tmp_path):
    """The level's least-squares rate over 0.3-1.0 s within 3 % of q / L (measured
    2026-12-22: 0.0197 against 0.0200 m/s; the gauges' depth is the kernel-interpolated
    clear-water column; the compressibility of the
    column at c0 = 10 sqrt(g H) is 0.1 % of its depth), as the level passes the
    segment's top (0.05 -> 0.07 m)."""
    config = SolverConfig(dp=DP, c0=10.0 * np.sqrt(9.81 * 0.1), open_boundaries=True, wall="adami",
                          viscosity="artificial", alpha=0.02)
    result = simulate(fed_tank(), config, RunOptions(end_time=END, out_dir=tmp_path, output_interval=0.05,
                                                     frame_every=0, progress=False))
    assert result.stable, result.cause
    _, t, columns = read_series(result.series_path)
    # the mean of six gauges along the tank: one mid-tank gauge reads the seiche the
    # inflow starts (period 2 L / sqrt(g H) = 0.8 s, +-2 mm)
    level = np.mean([columns[f"level{k}"] for k in range(6)], axis=0)
    # the particles that entered: q t / dp^2, each of the band's hydrostatic mass
    assert result.monitors["inflow_particles"] == pytest.approx(Q * END / DP**2, abs=H0 / DP)
    assert result.monitors["inflow_mass"] == pytest.approx(1000.0 * Q * END, rel=0.01)
    late = t >= 0.3
    rate = np.polyfit(t[late], level[late], 1)[0]
    print(f"level {level[0]:.4f} -> {level[-1]:.4f} m, rate {rate:.5f} m/s vs q / L {Q / TANK:.5f}")
    assert level[-1] > H0 + 0.5 * Q / TANK * END  # it rose past the segment's top
    assert rate == pytest.approx(Q / TANK, rel=0.03)


def test_flow_inlet_keeps_its_speed_and_its_band_follows_the_measured_level():
    """One pass: the level moves towards the depth measured one support downstream,
    z_s += dt / (4 sqrt(H / g)) (d - z_s), the band's density becomes hydrostatic under
    it, and the speed stays q / segment."""
    config = SolverConfig(dp=0.01, c0=20.0, open_boundaries=True)
    inlet = Inlet((0.0, 0.04), (0.0, 0.0), speed=2.0, surface=0.04, follow_level=True)
    inl, out = spec_arrays([inlet], [Outlet((1.0, 0.0), (1.0, 0.2))], 0.01, 3, config.support,
                           inside=lambda p: 0.0 <= p[0] <= 1.0 and 0.0 <= p[1] <= 0.2)
    assert inl[0, LEVEL_MODE] == FLOW
    depth = 0.07  # water above the segment's top
    xs, zs = np.meshgrid(np.arange(0.005, 2.2 * config.support + 0.05, 0.01), np.arange(0.005, depth, 0.01))
    pts = np.concatenate([[[-0.015, 0.005], [-0.015, 0.035]], np.stack([xs.ravel(), zs.ravel()], 1)])
    n = len(pts)
    pos = np.zeros((2, n + 4))
    pos[:, :n] = pts.T
    kind = np.zeros(n + 4, np.int8)
    kind[:2] = INLET
    vel = np.zeros((2, n + 4))
    rho = np.full(n + 4, 1000.0)
    _, open_pass = make_open_boundaries(config, make_grid(2, (-0.1, -0.1), (1.2, 0.3), config.support))
    dt = 1.0e-3
    open_pass(n, pos, vel, rho, np.full(n + 4, 0.1), kind, np.full(n + 4, -1, np.int16), np.ones(n + 4),
              np.zeros((2, 0)), np.zeros(0), np.zeros((3, 0)), inl, out, np.zeros(4, np.int64), np.zeros(4), dt)
    relax = dt * np.sqrt(9.81) / (LEVEL_WAVE_TIMES * np.sqrt(0.04))
    expect = 0.04 + relax * (depth - 0.04)
    assert inl[0, SURFACE] == pytest.approx(expect, abs=relax * 0.005)  # d within half a spacing
    assert inl[0, SPEED] == 2.0 and np.allclose(vel[0, :2], 2.0)
    np.testing.assert_allclose(rho[:2], hydrostatic_rho(config, inl[0, SURFACE] - pos[1, :2]))


def test_a_flow_inlet_needs_a_speed():
    with pytest.raises(OpenBoundaryError, match="follow_level"):
        spec_arrays([Inlet((0.0, 0.04), (0.0, 0.0), speed=None, surface=0.04, follow_level=True)], [],
                    0.01, 3, 0.026)
