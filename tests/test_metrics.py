"""Metrics shared by both solvers."""
import math

import numpy as np
import pytest

from benchmarks import analytic as an
from benchmarks import metrics as m


def test_front_position_synthetic_profile():
    x = np.linspace(0.0, 1.0, 11)
    d = np.where(x <= 0.5, 0.1, 0.0)  # wet up to 0.5, dry from 0.6
    # depth 0.1 at 0.5 and 0 at 0.6: threshold 0.05 crossed half way
    assert m.front_position(x, d, 0.05) == pytest.approx(0.55)
    prof = np.vstack([d, np.full(11, 0.1), np.zeros(11)])
    f = m.front_position(x, prof, 0.05)
    assert f[0] == pytest.approx(0.55) and f[1] == pytest.approx(1.0) and np.isnan(f[2])
    # a linear ramp: front where depth == threshold
    ramp = np.clip(0.2 - 0.25 * x, 0, None)
    assert m.front_position(x, ramp, 0.1) == pytest.approx(0.4)
    with pytest.raises(ValueError):
        m.front_position(x, np.zeros(5), 0.05)
    with pytest.raises(ValueError):
        m.front_position(x, d, 0.0)


def test_rms_error_identical_and_shifted():
    t = np.linspace(0, 2, 201)
    y = np.sin(t)
    assert m.rms_error(t, y, t, y) == 0.0
    assert m.rms_error(t, y + 0.1, t[::7], y[::7]) == pytest.approx(0.1)
    # linear series shifted in time by dt: error c*dt everywhere in the overlap
    tm = np.linspace(0, 10, 101)
    tr = np.linspace(1, 9, 17)
    assert m.rms_error(tm + 0.5, 3 * tm, tr, 3 * tr) == pytest.approx(1.5)
    # t_max cuts the reference
    tr2 = np.array([0.0, 1.0, 2.0])
    assert m.rms_error(t, np.zeros_like(t), tr2, np.array([0.0, 0.0, 5.0]), t_max=1.5) == 0.0
    with pytest.raises(ValueError):
        m.rms_error(t, y, t + 10, y)


def test_relative_errors_at():
    t = np.linspace(0, 1, 11)
    r = m.relative_errors_at(t, 1.1 * (t + 1), t, t + 1, t_max=0.5)
    assert r.max_abs == pytest.approx(0.1)
    assert r.t[-1] == pytest.approx(0.5) and np.allclose(r.relative, 0.1)
    r0 = m.relative_errors_at(t, t, t, t)
    assert np.isnan(r0.relative[0]) and r0.max_abs == 0.0


def test_bore_speed_linear():
    t = np.linspace(0, 1, 51)
    x = 0.3 + 1.186 * t
    x[:5] = np.nan
    assert m.bore_speed(t, x, 0.2, 0.8) == pytest.approx(1.186)
    with pytest.raises(ValueError):
        m.bore_speed(t, x, 0.0, 0.05)


def test_ap_statistics():
    d = np.array([0.1, 0.12, 0.13])
    assert m.ap_statistics(d, d) == (1.0, 0.0)
    a, p = m.ap_statistics(0.9 * d, d)
    assert a == pytest.approx(0.9) and p == pytest.approx(0.1)
    with pytest.raises(ValueError):
        m.ap_statistics([np.nan], [1.0])


def test_flow_rate_mean():
    t = np.linspace(0, 10, 101)
    q = np.where(t < 5, 0.0, 0.05)
    assert m.flow_rate_mean(t, q, 5.0) == pytest.approx(0.05)
    assert m.flow_rate_mean(t, 2 * t, 2.05, 4.05) == pytest.approx(6.1)


def test_storage_rate_of_a_moving_step():
    """A step from 0.05 m to 0.2 m whose position moves downstream at 0.1 m/s releases
    (0.2 - 0.05) * 0.1 = 0.015 m^2/s between two fixed sections; a window that starts
    between samples and sections between stations are interpolated."""
    t = np.linspace(0.0, 2.0, 41)
    x = np.linspace(0.0, 3.0, 301)
    front = 1.0 + 0.1 * t[:, None]
    depth = np.where(x[None, :] < front, 0.05, 0.2)
    assert m.storage_rate(t, x, depth, 0.155, 2.5, 0.525) == pytest.approx(-0.015, rel=0.02)
    assert m.storage_rate(t, x, np.full((41, 301), 0.1), 0.0, 3.0, 0.0) == pytest.approx(0.0, abs=1e-15)
    with pytest.raises(ValueError, match="sections"):
        m.storage_rate(t, x, depth, 0.5, 3.5, 0.0)
    with pytest.raises(ValueError, match="shape"):
        m.storage_rate(t, x, depth[:, :10], 0.5, 1.0, 0.0)


def test_metric_record():
    mm = m.Metric.against("bore speed", np.float64(1.2), 1.186, "m/s", tolerance=0.05, relative=True)
    d = mm.to_dict()
    assert set(d) == {"value", "reference", "error", "unit", "tolerance", "passed"}
    assert d["passed"] is True and isinstance(d["value"], float)
    assert d["error"] == pytest.approx(0.014 / 1.186)
    assert m.Metric("x", 1.0).to_dict()["passed"] is None
    assert math.isinf(m.Metric.against("y", 1.0, 0.0, relative=True).error)


def test_balance_flows_integrated_where_every_section_has_them():
    """A flux q0 + A sin(2 pi f t) with f the sampling rate (20 Hz, outputs every 0.05 s)
    aliases to a constant in the samples: their mean is off by A sin(phase); the
    integrated volume V(t) = q0 t + A (1 - cos(2 pi f t)) / (2 pi f), read at the same
    output times, gives q0 exactly over whole periods."""
    q0, amp, f, phase = 0.0936, 0.01, 20.0, 0.7
    t = np.round(np.arange(0.0, 5.0 + 1e-9, 0.05), 10)
    w = 2.0 * math.pi * f
    flux = q0 + amp * np.sin(w * t + phase)
    volume = q0 * t + amp * (math.cos(phase) - np.cos(w * t + phase)) / w
    cols = {"up": flux, "down": flux, "up:volume": volume, "down:volume": volume}
    flows, basis = m.balance_flows(t, cols, ("up", "down"), 2.5)
    assert basis == "counted" and flows["up"] == pytest.approx(q0, rel=1e-9)
    flows, basis = m.balance_flows(t, {"up": flux, "down": flux, "up:volume": volume},
                                   ("up", "down"), 2.5)
    assert basis == "sampled"  # one section without a volume: both sampled, never mixed
    assert flows["up"] == pytest.approx(q0 + amp * math.sin(phase), rel=1e-9)


def test_max_water_velocity_is_the_mean_water_velocity_below_the_surface():
    """Vmax of a profile = max of <a u> / <a> where <a> >= 1/2: a wall jet u = 2 (1 - z / 0.1)
    under still water in the window, fast air above the water and a start-up transient
    before the window do not count."""
    t = np.linspace(0.0, 2.0, 41)
    z = (np.arange(20) + 0.5) * 0.01  # 0.005 .. 0.195 m
    depth = 0.12
    u = np.where(z < 0.1, 2.0 * (1.0 - z / 0.1), 0.0)
    a = np.where(z < depth, 1.0, 0.0) * np.ones((t.size, 1))
    a[:, z >= depth] = 0.3  # spray / interface smearing above the surface: 30 % water
    au = a * u
    au[:, z >= depth] = 0.3 * 7.0  # the water drops there move at 7 m/s: below 1/2 water
    au[t < 0.5] *= 3.0  # a transient before the window
    assert m.max_water_velocity(t, a, au, 0.5) == pytest.approx(2.0 * (1.0 - 0.005 / 0.1), rel=1e-12)
    assert math.isnan(m.max_water_velocity(t, 0.2 * a, au, 0.5))  # no point holds water


def test_velocity_decay_rate_recovers_chansons_constant():
    """Stations on Vmax / v1 = exp(-0.028 (x - x1) / d1) give k = 0.028; stations upstream
    of the toe and beyond the fit range are left out."""
    d1 = 0.04
    x = np.array([-2.0, 0.0, 4.0, 8.0, 12.0, 16.0, 20.0, 40.0]) * d1
    ratio = an.chanson_vmax_decay(x, 0.0, d1)
    ratio[0], ratio[-1] = 5.0, 0.01  # must not enter the fit
    assert m.velocity_decay_rate(x, ratio, d1, 20.0 * d1) == pytest.approx(0.028, rel=1e-12)
    assert m.velocity_decay_rate(x, 0.5 * ratio ** 2, d1, 20.0 * d1) > 0.028  # faster decay
    assert math.isnan(m.velocity_decay_rate(x[:2], ratio[:2], d1, 20.0 * d1))


def test_momentum_coefficient_of_uniform_and_concentrated_profiles():
    """beta = d int u^2 dz / q^2: 1 for a uniform u over the depth; 2 when the same q
    runs at twice the speed in half the depth (a wall jet under still water)."""
    t = np.linspace(0.0, 2.0, 41)
    d, u = 0.2, 0.5
    ones = np.ones_like(t)
    assert m.momentum_coefficient(t, d * ones, u * d * ones, u * u * d * ones, 0.5) == \
        pytest.approx(1.0, rel=1e-12)
    assert m.momentum_coefficient(t, d * ones, u * d * ones, (2 * u) ** 2 * (d / 2) * ones, 0.5) == \
        pytest.approx(2.0, rel=1e-12)


def test_gate_metrics_split_a_tank_deficit_into_level_gate_and_storage():
    """A tank gauge rising at r through the window: tank_level is the window mean against
    the held head, gate_cd the flow over the lossless flow of that mean head
    (`geometry.hydraulic_jump.gate_flow`), tank_storage = tank_length r / q."""
    from benchmarks.scenes.hydraulic_jump import gate_metrics  # noqa: PLC0415
    from geometry.hydraulic_jump import gate_flow  # noqa: PLC0415

    derived = dict(gate_opening=0.036, gate_contraction=1.0, tank_depth=0.377, tank_length=0.754, q=0.0936)
    t = np.linspace(0.0, 10.0, 201)
    level = 0.377 + 0.004 * (t - 8.5)  # 4 mm/s, mean 0.377 over the last 3 s
    m = gate_metrics(t, level, 0.09, derived, 7.0)
    assert m["tank_level"].value == pytest.approx(0.377, rel=1e-3)
    assert m["gate_cd"].value == pytest.approx(0.09 / gate_flow(0.377, 0.036, 1.0), rel=2e-3)
    assert m["tank_storage"].value == pytest.approx(0.754 * 0.004 / 0.0936, rel=1e-9)


def _flume_profile(x, toe: float = 1.5, d2: float = 0.187):
    """A jet thickening by bed friction from 0.036 m at the gate to 0.0444 m at the toe
    (the flume's case 5), then a tanh front 0.1 m long to d2."""
    jet = 0.036 + (0.0444 - 0.036) * x / toe
    front = 0.5 * (1.0 + np.tanh((x - toe) / 0.05))
    return jet + (d2 - jet) * front


def test_jet_depth_at_toe_reads_the_jet_below_the_front_not_the_front():
    """d1 is the jet's depth where the front begins: within 3 % of the thickening jet's
    0.0444 m at the toe, although the jet thickens 23 % on its way (the lag follows it);
    the rule of 2026-12-23 (the last station below 1.25 times the jet at half the toe
    distance) read 0.0484 here (+9 %) and 15-25 % over the jet in the runs (a point on the
    front). A profile without a front has no d1."""
    from benchmarks.scenes.hydraulic_jump import jet_depth_at_toe  # noqa: PLC0415

    x = np.linspace(0.0, 3.2, 320)
    d1 = jet_depth_at_toe(x, _flume_profile(x), 1.5, lag=0.072)
    assert abs(d1 / 0.0444 - 1.0) <= 0.03, d1
    flat = 0.036 + 0.0 * x
    assert math.isnan(jet_depth_at_toe(x, flat, 1.5, lag=0.072))
