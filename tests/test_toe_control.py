"""The toe controller (benchmarks.toe_control) against a model of the jump it controls,
and the boundary-control protocol's checks (geometry.control).

The plant is the moving-jump relation the controller's gain is built on, with the
restoring slope a real jet's decay gives and a transport delay for the tailwater's wave
to reach the toe:

    dx/dt = -S (L(t - tau) - L_eq(x)),   S = sqrt(g / (2 d1)),   L_eq(x) = L_t + s (x - x_t)

L_t, the level that holds the toe at its target x_t, is what the controller must find
(unknown to it); the toe is read from a synthetic depth profile (d1 upstream of x, d2
downstream), the same `toe_position` as the metrics.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from benchmarks.toe_control import ToeController
from geometry.control import OUTLET_LEVEL, check_control

G = 9.81
D1, D2 = 0.044, 0.19
STATIONS = np.linspace(0.0, 3.2, 321)
COLUMNS = [f"toe:{i}" for i in range(STATIONS.size)]


def profile(x_toe: float) -> dict[str, float]:
    return {c: (D1 if xs < x_toe else D2) for c, xs in zip(COLUMNS, STATIONS)}


def simulate(level_target: float, x0: float, *, slope=-0.004, delay=1.5, end=30.0, dt=0.05,
             noise=0.0, seed=0, bounds=(0.1, 0.3)):
    ctrl = ToeController(STATIONS, COLUMNS, 0.5 * (D1 + D2), 1.5, D2, D1, bounds)
    s = math.sqrt(G / (2.0 * D1))
    rng = np.random.default_rng(seed)
    x, t = x0, 0.0
    held = [(0.0, D2)]  # (time the level was set, level)
    while t < end - 1e-9:
        lagged = [lv for ts, lv in held if ts <= t - delay]
        level = lagged[-1] if lagged else D2
        x += -s * (level - (level_target + slope * (x - 1.5))) * dt
        t += dt
        change = ctrl(t, profile(x + noise * rng.standard_normal()))
        if change:
            held.append((t, change[OUTLET_LEVEL]))
    return ctrl, x


@pytest.mark.parametrize("level_target, x0", [(0.19 * 1.04, 2.1), (0.19 * 0.97, 1.1), (0.19, 2.3)])
def test_the_toe_goes_to_its_target_and_the_level_to_the_one_that_holds_it(level_target, x0):
    """From a toe 0.4-0.8 m off and a needed level 3-4 % off the start, within 20 s: the
    toe's mean over the last 10 s within 4 % of 1.5 m (the issue's toe bound is 10 %),
    the level's within 0.3 % of L_t (measured: 0.2-2.7 % and 0.01-0.07 %)."""
    ctrl, _ = simulate(level_target, x0)
    h = ctrl.history()
    late = h["t"] >= 20.0
    assert abs(np.mean(h["toe"][late]) - 1.5) < 0.06
    assert abs(np.mean(h[OUTLET_LEVEL][late]) / level_target - 1.0) < 0.003


def test_a_noisy_toe_still_settles():
    """Toe readings with a 0.1 m standard deviation (the runs' toe_std): the late mean
    within 4 % of the target, the level's within 1 % of L_t."""
    ctrl, _ = simulate(0.19 * 1.04, 2.1, noise=0.1, end=40.0)
    h = ctrl.history()
    late = h["t"] >= 25.0
    assert abs(np.mean(h["toe"][late]) - 1.5) < 0.06
    assert abs(np.mean(h[OUTLET_LEVEL][late]) / (0.19 * 1.04) - 1.0) < 0.01


def test_the_level_moves_only_every_interval_from_start_on_and_the_right_way():
    ctrl = ToeController(STATIONS, COLUMNS, 0.5 * (D1 + D2), 1.5, D2, D1, (0.1, 0.3))
    changes = [(t, ctrl(t, profile(2.0))) for t in np.arange(1, 81) * 0.05]
    at = [round(t, 6) for t, c in changes if c]
    assert at == [2.0, 2.5, 3.0, 3.5, 4.0]
    levels = [c[OUTLET_LEVEL] for _, c in changes if c]
    assert all(b > a for a, b in zip([D2] + levels, levels))  # toe downstream: raised each time


def test_the_level_stays_in_its_bounds_without_winding_up():
    """A toe that will not move: the level sticks at its bound; once the toe crosses
    the target the level leaves the bound at the next actuation (no stored integral)."""
    ctrl = ToeController(STATIONS, COLUMNS, 0.5 * (D1 + D2), 1.5, D2, D1, (0.15, 0.2))
    for k in range(1, 400):
        ctrl(k * 0.05, profile(3.0))
    assert ctrl.level == 0.2
    for k in range(400, 440):
        ctrl(k * 0.05, profile(0.5))
    assert ctrl.level < 0.2


def test_bad_controls_are_refused_naming_the_field():
    class C:
        initial = {OUTLET_LEVEL: 0.2}
        interval = 0.12

    with pytest.raises(ValueError, match="control interval=0.12 s is not allowed: a whole number"):
        check_control(C(), 0.05)
    C.interval, C.initial = 0.5, {"inlet_speed": 1.0}
    with pytest.raises(ValueError, match=r"control values \['inlet_speed'\] are not allowed"):
        check_control(C(), 0.05)
    with pytest.raises(ValueError, match="level0=0.25 m outside the bounds"):
        ToeController(STATIONS, COLUMNS, 0.1, 1.5, 0.25, D1, (0.1, 0.2))
