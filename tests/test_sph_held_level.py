"""A held outlet's level moved while a run goes (sph.held_level): the band behind the
outlet holds outlet particles on the fluid lattice exactly below the new level, each
with the hydrostatic density of that level, and the external velocity q / H of an
outlet whose flow is known follows the held depth."""
from __future__ import annotations

import numpy as np
import pytest

from geometry.control import OUTLET_LEVEL
from sph.config import SolverConfig
from sph.held_level import check_held_outlets, set_held_level
from sph.neighbours import make_grid
from sph.open_boundary_specs import (DEPTH, MEAN, N_COLUMNS, OUTLET, SURFACE, OpenBoundaryError, Outlet,
                                     buffer_particles, hydrostatic_rho, spec_arrays)
from sph.particles import allocate_state

DP = 0.01
X_OUT = 1.0  # the outlet segment x = 1, 0 <= z <= 0.4; fluid on x < 1
LEVEL = 0.2


def outlet_state(capacity_extra: int = 0):
    config = SolverConfig(dp=DP, c0=20.0, open_boundaries=True)
    grid = make_grid(2, (-0.1, -0.1), (1.2, 0.5), config.support)
    inl, out = spec_arrays([], [Outlet((X_OUT, 0.0), (X_OUT, 0.4), LEVEL, mean_speed=0.5, mean_fixed=True)],
                           DP, 4, config.support, inside=lambda p: p[0] < X_OUT)
    pos, vel, rho, kind = buffer_particles(config, inl, (0.5 * DP, 0.5 * DP), DP, out)
    state = allocate_state(config, grid, pos, kind, np.full(kind.size, -1, np.int16), rho,
                           capacity=kind.size + capacity_extra, vel=vel)
    state.arrays["inlets"], state.arrays["outlets"] = inl, out
    return config, state


def band(state, n):
    live = (state["kind"][:n] == OUTLET) & (state["pos"][0, :n] < 1e29)
    return state["pos"][:, :n][:, live], state["rho"][:n][live], state["mass"][:n][live]


def rows_below(level, z0=0.0):
    """Lattice rows z0 + k dp under `level` (z0: the band's lowest row)."""
    return int(np.sum(z0 + np.arange(100) * DP < level - 1e-12))


def test_raising_and_lowering_the_level_fills_the_band_to_it_hydrostatic():
    config, state = outlet_state()
    n = state.n
    columns = int(round(state["outlets"][0, DEPTH] / DP))
    pos, _, _ = band(state, n)
    z0 = pos[1].min()
    assert pos.shape[1] == rows_below(LEVEL, z0) * columns  # 20 rows of 4 at the start
    for level in (0.234, 0.251, 0.187, LEVEL):
        n = set_held_level(state, n, config, (0.5 * DP, 0.5 * DP), level)
        pos, rho, mass = band(state, n)
        assert pos.shape[1] == rows_below(level, z0) * columns, level
        assert pos[1].max() < level
        np.testing.assert_allclose(rho, hydrostatic_rho(config, level - pos[1]), rtol=1e-12)
        np.testing.assert_allclose(mass, rho * DP**2, rtol=1e-12)
        assert state["outlets"][0, SURFACE] == level
    # back at the first level: u_ext = q / H as it was (H = level - foot, foot z = 0)
    assert state["outlets"][0, MEAN] == pytest.approx(0.5, rel=1e-12)


def test_the_arrays_grow_when_the_band_needs_room():
    config, state = outlet_state(capacity_extra=0)
    cap = state["pos"].shape[1]
    n = set_held_level(state, state.n, config, (0.5 * DP, 0.5 * DP), 0.35)
    assert n > cap and state["pos"].shape[1] >= n
    z0 = band(state, state.n)[0][1].min()
    assert band(state, n)[0].shape[1] == rows_below(0.35, z0) * 4


def test_bad_levels_and_runs_are_refused_naming_the_field():
    config, state = outlet_state()
    with pytest.raises(OpenBoundaryError, match="outlet level=0.005 m is not allowed"):
        set_held_level(state, state.n, config, (0.5 * DP, 0.5 * DP), 0.005)
    with pytest.raises(OpenBoundaryError, match="not allowed with dim=3"):
        check_held_outlets(SolverConfig(dim=3, dp=DP, c0=20.0, width=0.05), state["outlets"], None)
    with pytest.raises(OpenBoundaryError, match="control initial outlet_level=0.3 is not allowed"):
        check_held_outlets(config, state["outlets"], 0.3)
    with pytest.raises(OpenBoundaryError, match="needs an outlet that holds a level"):
        check_held_outlets(config, np.zeros((0, N_COLUMNS)), None)


# ------------------------------------------------------------ a run with a moved level
CH_L, CH_H, CH_TOP, CH_Q, CH_DP = 0.5, 0.05, 0.12, 0.005, 0.005
RAISED, AT = 0.056, 0.3


def channel():
    """A channel [0, 0.5] with a flow inlet (q = 0.005 m^2/s) on its back wall below 0.05 m
    and a held outlet at x = 0.5 (level 0.05 m) over its whole height."""
    from geometry.model import Boundary, BoundaryKind, Region, RegionKind, SceneGeometry  # noqa: PLC0415
    from geometry.probes import DepthGauge  # noqa: PLC0415

    def rect(x0, z0, x1, z1):
        return np.array([[x0, z0], [x1, z0], [x1, z1], [x0, z1]], float)

    line = lambda *p: np.array(p, float)  # noqa: E731
    return SceneGeometry(
        scene="held-channel", dim=2,
        regions=(Region("water", RegionKind.WATER, rect(0, 0, CH_L, CH_H)),
                 Region("air", RegionKind.AIR, rect(0, CH_H, CH_L, CH_TOP))),
        boundaries=(Boundary("back", BoundaryKind.WALL, line([0, CH_TOP], [0, CH_H])),
                    Boundary("inlet", BoundaryKind.INLET, line([0, CH_H], [0, 0])),
                    Boundary("bed", BoundaryKind.WALL, line([0, 0], [CH_L, 0])),
                    Boundary("outlet", BoundaryKind.OUTLET, line([CH_L, 0], [CH_L, CH_TOP])),
                    Boundary("atmosphere", BoundaryKind.ATMOSPHERE, line([CH_L, CH_TOP], [0, CH_TOP]))),
        probes=tuple(DepthGauge(f"g{k}", x, 0.0, CH_TOP) for k, x in enumerate((0.25, 0.3, 0.35, 0.4))),
        domain_polygon=rect(0, 0, CH_L, CH_TOP), bbox=(-0.03, -0.03, CH_L + 0.03, CH_TOP + 0.03),
        parameters={"derived": {"inlet": {"kind": "flow", "level": CH_H, "velocity": CH_Q / CH_H},
                                "outlet_level": CH_H, "outlet_mean_speed": CH_Q / CH_H,
                                "outlet_speed_known": True, "initial_velocity": {"water": CH_Q / CH_H}}})


class RaiseOnce:
    """Holds 0.05 m, then from 0.3 s 0.06 m; records the times it was called at."""

    interval = 0.05
    initial = {OUTLET_LEVEL: CH_H}

    def __init__(self):
        self.seen = []

    def __call__(self, t, values):
        self.seen.append(t)
        return {OUTLET_LEVEL: RAISED} if abs(t - AT) < 1e-9 else None


@pytest.mark.slow
def test_the_tailwater_rises_to_a_raised_outlet_level(tmp_path):
    """The run calls the control at every output; raised from 0.05 to 0.056 m at 0.3 s
    (one lattice row more in the band, every band particle hydrostatic under 0.056 m,
    u_ext = q / H scaled), the outlet's band slows (u = u_ext + sqrt(g / H) (d - H)) and
    the channel stores water until it holds the new level, through a slosh of the
    channel's own period: the mean of four gauges over 5-6 s within 3 % of 0.056 m and
    over 0.1-0.3 s within 3 % of 0.05 m, the rise within 20 % of 6 mm (measured
    2026-12-23: 0.0497 m before, 0.0549 m late, the rise 0.87 of the raise). The energy
    check is widened: the raised column does work on the fluid that the open-boundary
    energy budget does not book (a 0.06 m raise reached 0.105 M0 g H by 1 s, over the
    default stop at 0.1)."""
    from geometry.series import read_series  # noqa: PLC0415
    from sph.run import RunOptions, simulate  # noqa: PLC0415

    control = RaiseOnce()
    config = SolverConfig(dp=CH_DP, c0=10.0 * np.sqrt(9.81 * 0.1), open_boundaries=True, wall="adami",
                          viscosity="artificial", alpha=0.02)
    result = simulate(channel(), config, RunOptions(end_time=6.0, out_dir=tmp_path, output_interval=0.05,
                                                    frame_every=0, progress=False, control=control,
                                                    max_energy_growth=1.0))
    assert result.stable, result.cause
    np.testing.assert_allclose(control.seen, np.arange(121) * 0.05, atol=1e-9)
    _, t, cols = read_series(result.series_path)
    depth = np.mean([cols[f"g{k}"] for k in range(4)], axis=0)
    before, late = depth[(t > 0.1) & (t <= AT)].mean(), depth[t >= 5.0].mean()
    print(f"depth {before:.4f} before, {late:.4f} m late")
    assert before == pytest.approx(CH_H, rel=0.03)
    assert late == pytest.approx(RAISED, rel=0.03)
    assert (late - before) == pytest.approx(RAISED - CH_H, rel=0.2)
