"""Inlet/outlet buffer zones (sph.open_boundaries): geometry of the buffers and the
conversions of the end-of-step pass, on small hand-made states."""
from __future__ import annotations

import numpy as np
import pytest

from sph.config import SolverConfig
from sph.neighbours import make_grid
from geometry.sponge import SPONGE_RATE
from sph.open_boundaries import make_open_boundaries
from sph.open_boundary_specs import (DEPTH, FAR, INLET, MEAN, NX, OUTLET, RELAX_WAVE_TIMES, SPEED,
                                     SPEED_FILTER_CROSSINGS,
                                     Inlet, OpenBoundaryError, Outlet, buffer_particles,
                                     flux_consistent_speeds, hydrostatic_rho, lattice_rows,
                                     spec_arrays)

DP = 0.01
LAYERS = 3
DT = 1.0e-4  # [s] the step of a pass
CONFIG = SolverConfig(dp=DP, c0=20.0, open_boundaries=True)


def inside_channel(p):
    """The fluid occupies 0 <= x <= 1, 0 <= z <= 0.2."""
    return 0.0 <= p[0] <= 1.0 and 0.0 <= p[1] <= 0.2


def specs(level=None, mean_speed=0.0, mean_fixed=False):
    inlet = Inlet((0.0, 0.04), (0.0, 0.0), speed=2.0, surface=0.04)  # fluid on the right
    outlet = Outlet((1.0, 0.0), (1.0, 0.2), level=level, mean_speed=mean_speed, mean_fixed=mean_fixed)
    return spec_arrays([inlet], [outlet], DP, LAYERS, CONFIG.support, inside=inside_channel)


def test_normals_point_into_the_fluid_at_inlets_and_out_of_it_at_outlets():
    inl, out = specs()
    np.testing.assert_allclose(inl[0, [NX, NX + 1]], [1.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(out[0, [NX, NX + 1]], [1.0, 0.0], atol=1e-12)
    assert inl[0, DEPTH] == pytest.approx(LAYERS * DP) and inl[0, SPEED] == 2.0


def test_inlet_buffer_fills_the_band_behind_the_inlet_on_the_fluid_lattice():
    inl, out = specs(level=0.1)
    pos, vel, rho, kind = buffer_particles(CONFIG, inl, (0.0, 0.0), DP, out)
    inlet = kind == INLET
    assert inlet.sum() == LAYERS * 4  # 3 layers x 4 rows across 0.04 m
    np.testing.assert_allclose(np.unique(pos[0, inlet].round(6)), [-0.025, -0.015, -0.005])
    np.testing.assert_allclose(np.unique(pos[1, inlet].round(6)), [0.005, 0.015, 0.025, 0.035])
    np.testing.assert_allclose(vel[:, inlet], np.repeat([[2.0], [0.0]], inlet.sum(), axis=1))
    np.testing.assert_allclose(rho[inlet], hydrostatic_rho(CONFIG, 0.04 - pos[1, inlet]))
    held = kind == OUTLET  # the held tailwater column: below the level only, at rest at first
    assert held.sum() == LAYERS * 10 and pos[1, held].max() < 0.1 and pos[0, held].min() > 1.0
    np.testing.assert_allclose(vel[:, held], 0.0)


def _state(points, kinds, capacity):
    n = len(points)
    pos = np.zeros((2, capacity))
    pos[:, :n] = np.array(points, float).T
    vel = np.zeros((2, capacity))
    vel[0, :n] = 1.0
    kind = np.zeros(capacity, np.int8)
    kind[:n] = kinds
    return dict(pos=pos, vel=vel, rho=np.full(capacity, 1000.0), mass=np.full(capacity, 0.1),
                kind=kind, body=np.full(capacity, -1, np.int16), fluid=np.ones(capacity),
                vel_m1=np.zeros((2, 0)), rho_m1=np.zeros(0), tau=np.zeros((3, 0)))


def _run_pass(state, n, inl, out):
    grid = make_grid(2, (-0.1, -0.1), (1.2, 0.3), CONFIG.support)
    _, open_pass = make_open_boundaries(CONFIG, grid)
    count = np.zeros(4, np.int64)
    budget = np.zeros(4)  # mass in, out; energy in, out
    s = state
    m, full = open_pass(n, s["pos"], s["vel"], s["rho"], s["mass"], s["kind"], s["body"], s["fluid"],
                        s["vel_m1"], s["rho_m1"], s["tau"], inl, out, count, budget, DT)
    return m, full, count, budget


def test_pass_converts_recycles_and_removes():
    inl, out = specs()
    # an inlet particle that crossed, one still behind, fluid past the free outlet, an
    # outlet particle more than a band depth out
    pts = [(0.001, 0.005), (-0.015, 0.005), (1.001, 0.05), (1.0 + LAYERS * DP + 0.001, 0.05)]
    kinds = [INLET, INLET, 0, OUTLET]
    s = _state(pts, kinds, capacity=8)
    s["rho"][2] = 1001.0  # the outflowing particle under pressure
    m, full, count, budget = _run_pass(s, 4, inl, out)
    assert not full and m == 5
    assert s["kind"][0] == 0 and s["kind"][1] == INLET  # crossed -> fluid; behind stays
    np.testing.assert_allclose(s["pos"][:, 4], [0.001 - LAYERS * DP, 0.005])  # its replacement
    assert s["kind"][4] == INLET and s["vel"][0, 4] == 1.0
    assert s["kind"][2] == OUTLET  # fluid past the outlet becomes an outlet particle
    assert s["pos"][0, 3] == FAR  # removed
    assert list(count) == [1, 1, 1, 1] and budget[:2].tolist() == [0.1, 0.1]
    # each crossing carries m (v^2 / 2 + g z + p / rho): kinetic, potential, flow work
    p_out = CONFIG.tait_b * ((1001.0 / 1000.0) ** 7 - 1.0)
    assert budget[2] == pytest.approx(0.1 * (0.5 + 9.81 * 0.005), rel=1e-12)
    assert budget[3] == pytest.approx(0.1 * (0.5 + 9.81 * 0.05 + p_out / 1001.0), rel=1e-12)


def test_pass_reports_full_arrays_instead_of_writing_past_them():
    inl, out = specs()
    s = _state([(0.001, 0.005)], [INLET], capacity=1)
    m, full, count, _ = _run_pass(s, 1, inl, out)
    assert full and m == 1 and s["kind"][0] == INLET and count[0] == 0


@pytest.mark.parametrize("fixed", [False, True])
@pytest.mark.parametrize("depth_factor", [1.0, 1.5, 0.3])
def test_held_outlet_removes_arriving_fluid_and_recycles_its_column(depth_factor, fixed):
    """The column moves toward Flather's radiation speed u_ext + sqrt(g / H) (d - H), with d
    the kernel column depth of the fluid on the line one support upstream (a lattice of
    water of depth depth_factor * H gives back that depth within half a spacing) and u_ext
    the slow mean of the fluid's speed u_f there, relaxed by dt / (RELAX_WAVE_TIMES sqrt(H / g))
    -- or, with the flow known (mean_fixed), u_ext = mean_speed unchanged; starting at the
    mean speed, it follows Flather's by dt / T_f in a pass, T_f = SPEED_FILTER_CROSSINGS
    support / sqrt(g H) (the filter of `level_speeds`)."""
    level, u_fluid, u_mean = 0.1, 1.0, 0.4
    inl, out = specs(level=level, mean_speed=u_mean, mean_fixed=fixed)
    depth = depth_factor * level
    xs, zs = np.meshgrid(np.arange(1.0 - 0.5 * DP, 1.0 - 2.2 * CONFIG.support, -DP),
                         np.arange(0.5 * DP, depth, DP))
    lattice = list(zip(xs.ravel(), zs.ravel()))
    pts = [(1.001, 0.05), (1.0 + LAYERS * DP + 0.002, 0.05)] + lattice
    s = _state(pts, [0, OUTLET] + [0] * len(lattice), capacity=len(pts) + 1)
    s["mass"][:] = 1000.0 * DP * DP
    m, full, count, _ = _run_pass(s, len(pts), inl, out)
    assert s["pos"][0, 0] == FAR and count[1] == 1  # arriving fluid leaves the domain
    assert s["pos"][0, 1] == pytest.approx(1.002)  # column particle back one band depth
    c = np.sqrt(9.81 / level)
    u_ext = u_mean if fixed else u_mean + DT * c / RELAX_WAVE_TIMES * (u_fluid - u_mean)
    assert out[0, MEAN] == pytest.approx(u_ext, rel=1e-6)
    flather = max(u_ext + c * (depth - level), 0.0)
    follow = DT * np.sqrt(9.81 * level) / (SPEED_FILTER_CROSSINGS * CONFIG.support)
    assert 0.0 < follow < 1.0
    assert s["vel"][0, 1] == pytest.approx(u_mean + follow * (flather - u_mean),
                                           abs=follow * c * 0.5 * DP)


def test_absorbing_layer_damps_only_the_velocity_along_a_held_outlet():
    """Ahead of a held outlet (vertical segment at x = 1, level H = 0.1) over L = 3 H the
    vertical velocity w of fluid decays by exp(-beta r^2 dt), r = 1 - s / L, beta =
    SPONGE_RATE sqrt(g / H); the horizontal velocity (the flow through the outlet), the
    fluid outside the layer and a free outlet are left alone."""
    level, sponge = 0.1, 3.0
    config = SolverConfig(dp=DP, c0=20.0, open_boundaries=True, outlet_sponge=sponge)
    grid = make_grid(2, (-0.1, -0.1), (1.2, 0.3), config.support)
    _, open_pass = make_open_boundaries(config, grid)
    dt = 2.0e-3
    s_pos = np.array([0.02, 0.15, 0.29, 0.35])  # distance upstream of the outlet [m]
    for held in (True, False):
        inl, out = specs(level=level if held else None, mean_speed=0.5)
        st = _state([(1.0 - d, 0.05) for d in s_pos], [0] * 4, capacity=8)
        st["vel"][1, :4] = 0.3
        open_pass(4, st["pos"], st["vel"], st["rho"], st["mass"], st["kind"], st["body"], st["fluid"],
                  st["vel_m1"], st["rho_m1"], st["tau"], inl, out, np.zeros(4, np.int64), np.zeros(2), dt)
        r = np.clip(1.0 - s_pos / (sponge * level), 0.0, None)
        beta = SPONGE_RATE * np.sqrt(9.81 / level)
        expected = 0.3 * np.exp(-beta * r * r * dt) if held else np.full(4, 0.3)
        np.testing.assert_allclose(st["vel"][1, :4], expected, rtol=1e-12)
        np.testing.assert_allclose(st["vel"][0, :4], 1.0)
        if held:  # damped near the outlet, not past L
            assert expected[0] < 0.3 * 0.97 and expected[-1] == 0.3


def test_fixed_outlet_speed_needs_a_level_and_a_speed():
    with pytest.raises(OpenBoundaryError, match="mean_fixed"):
        specs(level=None, mean_speed=0.5, mean_fixed=True)
    with pytest.raises(OpenBoundaryError, match="mean_fixed"):
        specs(level=0.1, mean_speed=0.0, mean_fixed=True)


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan")])
def test_bad_inlet_speed_is_refused(bad):
    with pytest.raises(OpenBoundaryError, match="inlet speed"):
        spec_arrays([Inlet((0, 0.04), (0, 0), speed=bad, surface=0.04)], [], DP, LAYERS, 0.03)


@pytest.mark.parametrize("depth, rows", [(0.04, 4), (0.042, 4), (0.047, 5)])
def test_fixed_inlet_speed_carries_the_prescribed_flux_on_whole_lattice_rows(depth, rows):
    """A fixed inlet of depth L at speed u passes N dp v = u L through its N lattice rows
    (`flux_consistent_speeds`): 0.042 m on 4 rows of 10 mm runs at 2.1 m/s, 0.047 m on 5
    at 1.88 m/s; a whole number of rows keeps u. A level outlet is not touched."""
    inlet = Inlet((0.0, depth), (0.0, 0.0), speed=2.0, surface=depth)
    inl, out = spec_arrays([inlet], [Outlet((1.0, 0.0), (1.0, 0.2), level=0.1)], DP, LAYERS,
                           CONFIG.support, inside=inside_channel)
    assert lattice_rows(inl[0], (0.0, 0.0), DP) == rows
    fixed = flux_consistent_speeds(inl, (0.0, 0.0), DP)
    assert rows * DP * fixed[0, SPEED] == pytest.approx(2.0 * depth, rel=1e-12)
    pos, _, _, kind = buffer_particles(CONFIG, fixed, (0.0, 0.0), DP)
    assert np.count_nonzero(kind == INLET) == LAYERS * rows  # the rows the speed was set for
    assert inl[0, SPEED] == 2.0  # the spec it was given is not changed


def test_level_inlet_speed_is_left_to_the_fluid_and_an_empty_inlet_is_refused():
    level = spec_arrays([Inlet((0.0, 0.042), (0.0, 0.0), speed=None, surface=0.042, mean_speed=1.0)],
                        [], DP, LAYERS, CONFIG.support, inside=inside_channel)[0]
    np.testing.assert_array_equal(flux_consistent_speeds(level, (0.0, 0.0), DP), level)
    short = spec_arrays([Inlet((0.0, 0.004), (0.0, 0.0), speed=2.0, surface=0.004)], [], DP, LAYERS,
                        CONFIG.support, inside=inside_channel)[0]
    with pytest.raises(OpenBoundaryError, match="inlet length=0.004 m is not allowed"):
        flux_consistent_speeds(short, (0.0, 0.0), DP)


@pytest.mark.parametrize("level, adami", [(0.1, True), (0.1, False), (None, True)])
def test_floor_under_the_buffers_and_under_a_held_column_with_adami_walls(level, adami):
    """`buffer_floor`: wall rows continue the bed under the inlet's band (x < 0) always,
    and under a held outlet's column (x > 1) only with Adami walls (whose wall particles
    take the column's hydrostatic pressure): WALL rows below z = 0, one band depth plus a
    spacing behind each segment, on the fluid lattice. A free outlet gets none."""
    from sph.open_boundary_specs import buffer_floor
    inl, out = specs(level=level)
    feet = [(0.0, 0.0), (1.0, 0.0)]
    touches = lambda p: any(abs(p[0] - a) < 1e-9 and abs(p[1] - b) < 1e-9 for a, b in feet)
    pts = buffer_floor(inl, out, (0.0, 0.0), DP, 2, touches, held_outlets=adami)
    assert np.all(pts[1] < 0.0) and np.all(pts[1] > -2.0 * DP - 1e-9)
    depth = LAYERS * DP + DP
    under_inlet = (pts[0] < 0.0) & (pts[0] > -depth - 1e-9)
    under_outlet = (pts[0] > 1.0) & (pts[0] < 1.0 + depth + 1e-9)
    assert np.all(under_inlet | under_outlet)
    assert under_inlet.sum() == 2 * 4  # 2 rows x 4 columns within 0.04 m behind x = 0
    assert under_outlet.sum() == (2 * 4 if level is not None and adami else 0)
    np.testing.assert_allclose(np.sort(np.unique(pts[1].round(9))), [-0.015, -0.005])
