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

from benchmarks.toe_control import ToeController, wave_delay
from geometry.control import OUTLET_LEVEL, check_control

G = 9.81
D1, D2 = 0.044, 0.19
STATIONS = np.linspace(0.0, 3.2, 321)
COLUMNS = [f"toe:{i}" for i in range(STATIONS.size)]
DELAY = 1.5  # [s] the model plant's transport delay, told to the controller as its wave delay


def controller(bounds, level0=D2, delay=DELAY, **kw):
    return ToeController(STATIONS, COLUMNS, 0.5 * (D1 + D2), 1.5, level0, D1, bounds,
                         wave_delay=delay, **kw)


def profile(x_toe: float) -> dict[str, float]:
    return {c: (D1 if xs < x_toe else D2) for c, xs in zip(COLUMNS, STATIONS)}


def simulate(level_target: float, x0: float, *, slope=-0.004, delay=DELAY, end=30.0, dt=0.05,
             noise=0.0, seed=0, bounds=(0.1, 0.3), sensitivity=1.0, lag=0.0, ctrl=None):
    """The plant above, its gain `sensitivity` times the controller's estimate S and the
    delayed level seen through a first-order `lag` [s] (the reach's storage)."""
    ctrl = ctrl or controller(bounds, delay=delay)
    s = sensitivity * math.sqrt(G / (2.0 * D1))
    rng = np.random.default_rng(seed)
    x, t, seen = x0, 0.0, D2
    held = [(0.0, D2)]  # (time the level was set, level)
    while t < end - 1e-9:
        lagged = [lv for ts, lv in held if ts <= t - delay]
        level = lagged[-1] if lagged else D2
        seen += (level - seen) * (dt / (lag + dt) if lag > 0.0 else 1.0)
        x += -s * (seen - (level_target + slope * (x - 1.5))) * dt
        x = min(max(x, STATIONS[0]), STATIONS[-1])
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
    ctrl = controller((0.1, 0.3))
    changes = [(t, ctrl(t, profile(2.0))) for t in np.arange(1, 81) * 0.05]
    at = [round(t, 6) for t, c in changes if c]
    assert at == [2.0, 2.5, 3.0, 3.5, 4.0]
    levels = [c[OUTLET_LEVEL] for _, c in changes if c]
    assert all(b > a for a, b in zip([D2] + levels, levels))  # toe downstream: raised each time


def test_the_level_stays_in_its_bounds_without_winding_up():
    """A toe that will not move: the level sticks at its bound; once the toe crosses
    the target the level leaves the bound at the next actuation (no stored integral)."""
    ctrl = controller((0.15, 0.2))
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
        controller((0.1, 0.2), level0=0.25)
    with pytest.raises(ValueError, match=r"wave_delay=-1.0 s is not allowed"):
        controller((0.1, 0.3), delay=-1.0)
    with pytest.raises(ValueError, match="supercritical"):
        wave_delay(3.2, 1.5, 0.05, 0.2)


@pytest.mark.parametrize("level_target", [D2 * 0.965, D2, D2 * 1.047])
def test_a_plant_twice_as_sensitive_as_the_estimate_does_not_swing(level_target):
    """The plant interFoam's inflow layout showed on case 5 (benchmarks.toe_control: k'
    21.5 1/s, 2.05 times the estimate; dead time 1.25 s and a 1 s lag), the controller
    told the 2.0 s wave delay of that flume, toe readings with a 0.1 m standard deviation
    and the level it needs -3.5 % (that run's), 0 or +4.7 % off the start: the filtered
    toe's standard deviation over 15-30 s under 0.08 m, and under 0.6 times the one the
    previous tuning (K_p = 1 / (4 k'), T_i = 12 s) gives the same plant (measured, four
    seeds: 0.02-0.07 m against 0.03-0.17 m; that tuning swung interFoam's toe by 0.30 m)."""
    def late_std(old: bool) -> float:
        stds = []
        for seed in range(4):
            ctrl = controller((0.1, 0.3), delay=2.0)
            if old:
                ctrl.gain, ctrl.integral_time = math.sqrt(2.0 * D1 / G) / 4.0, 12.0
            simulate(level_target, 1.5, delay=1.25, lag=1.0, sensitivity=2.05, noise=0.1,
                     end=30.0, seed=seed, ctrl=ctrl)
            h = ctrl.history()
            stds.append(np.std(h["toe_filtered"][h["t"] >= 15.0]))
        return float(np.mean(stds))

    new, old = late_std(False), late_std(True)
    assert new < 0.08, new
    if level_target != D2:  # from the target level itself neither tuning has anything to correct
        assert new < 0.6 * old, (new, old)


def test_simc_tuning_from_the_wave_delay():
    """K_p = 1 / (k' 2 theta), T_i = 8 theta (SIMC, tau_c = theta), theta = the wave
    delay + the filter time + half an interval; case 5's flume (outlet 3.2 m, target
    1.5 m, d2 0.187 m, q 0.0936 m2/s): the wave runs up at sqrt(g d2) - q / d2 = 0.854 m/s."""
    delay = wave_delay(3.2, 1.5, 0.187, 0.0936)
    assert delay == pytest.approx(1.7 / (math.sqrt(G * 0.187) - 0.0936 / 0.187), rel=1e-12)
    assert 1.95 < delay < 2.05
    ctrl = controller((0.1, 0.3), delay=delay)
    theta = delay + 0.5 + 0.25
    assert ctrl.dead_time == pytest.approx(theta)
    assert ctrl.gain == pytest.approx(1.0 / (math.sqrt(G / (2.0 * D1)) * 2.0 * theta))
    assert ctrl.integral_time == pytest.approx(8.0 * theta)
