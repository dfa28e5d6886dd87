"""Free-surface fluctuations of a hydraulic jump (issue 5): eta' profile, amplitude
spectrum and dominant frequency (benchmarks.metrics), and the scene's eta_max / st_fs,
on synthetic signals with known answers."""
from __future__ import annotations

import math

import numpy as np
import pytest

from benchmarks import metrics as m
from benchmarks.analytic import chachereau_strouhal, murzyn_chanson_fluctuation
from benchmarks.run import solver_params
from benchmarks.scenes import Series, get_scene, resolve


# --------------------------------------------------------------------------------------
# fluctuation_profile
# --------------------------------------------------------------------------------------
def test_fluctuation_profile_is_the_window_std_per_station():
    t = np.arange(200) * 0.01
    late = t >= 1.0
    stds = np.array([0.0, 0.01, 0.02, 0.05])
    # a +-s square wave has mean 0 and standard deviation s exactly (even sample count)
    square = np.where(np.arange(t.size) % 2 == 0, 1.0, -1.0)
    d = 0.1 + square[:, None] * stds[None, :]
    d[~late] = 5.0  # outside the window: ignored
    eta = m.fluctuation_profile(d, late)
    assert eta == pytest.approx(stds, abs=1e-15)
    # a sine sampled over whole periods: amplitude / sqrt(2)
    s = 0.1 + 0.03 * np.sin(2 * np.pi * 2.0 * t)
    assert m.fluctuation_profile(s[:, None], t >= 0.0)[0] == pytest.approx(0.03 / math.sqrt(2), rel=1e-12)
    d[120, 2] = np.nan  # a NaN in the window gives NaN at that station only
    eta = m.fluctuation_profile(d, late)
    assert np.isnan(eta[2]) and eta[3] == pytest.approx(0.05)


def test_fluctuation_profile_bad_input_raises():
    d = np.zeros((10, 3))
    with pytest.raises(ValueError, match="late_mask"):
        m.fluctuation_profile(d, np.ones(9, bool))
    with pytest.raises(ValueError, match="late_mask"):
        m.fluctuation_profile(d, np.ones(10))  # not boolean
    with pytest.raises(ValueError, match="fewer than 2"):
        m.fluctuation_profile(d, np.arange(10) == 3)
    with pytest.raises(ValueError, match="depth_profile"):
        m.fluctuation_profile(np.zeros(10), np.ones(10, bool))


# --------------------------------------------------------------------------------------
# amplitude_spectrum / dominant_frequency
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("f0", [0.9, 2.86, 4.3, 7.77])
def test_dominant_frequency_of_a_sine_within_one_bin(f0):
    dt, n = 0.05, 51  # the ci jump's window: 2.5 s at 0.05 s, both ends included
    t = 2.5 + dt * np.arange(n)
    y = 0.2 + 0.01 * np.sin(2 * np.pi * f0 * t + 0.3) + 0.002 * (t - t[0])  # offset and slow trend
    bin_width = 1.0 / (n * dt)
    assert abs(m.dominant_frequency(t, y) - f0) <= bin_width


def test_amplitude_spectrum_reads_a_bin_centred_sine_amplitude():
    dt, n = 0.01, 400
    t = dt * np.arange(n)
    f0 = 25 / (n * dt)  # on bin 25
    f, a = m.amplitude_spectrum(t, 3.0 + 0.7 * np.cos(2 * np.pi * f0 * t))
    assert f.size == n // 2 + 1 and f[1] == pytest.approx(1 / (n * dt)) and f[-1] == pytest.approx(0.5 / dt)
    # the least-squares line of a whole number of periods is nearly flat (its small slope
    # puts < 0.4 % of the amplitude into the lowest bins); the peak reads back exactly
    assert a[25] == pytest.approx(0.7, rel=1e-9)
    assert a[0] == pytest.approx(0.0, abs=1e-4)  # mean removed
    assert np.all(np.delete(a, [24, 25, 26]) < 0.005 * 0.7)  # Hann: spread into the neighbours
    assert m.dominant_frequency(t, 3.0 + 0.7 * np.cos(2 * np.pi * f0 * t)) == pytest.approx(f0)


def test_a_drift_does_not_hide_the_oscillation():
    """A toe drifting through the window adds a ramp to every station's depth; the line is
    removed before the transform, so the oscillation stays the dominant frequency (with
    the mean alone removed, a ramp of 0.3 over the window outweighs a 0.02 sine)."""
    dt, n = 0.05, 51
    t = dt * np.arange(n)
    f0 = 2.8
    y = 0.15 + 0.3 * t / t[-1] + 0.02 * np.sin(2 * np.pi * f0 * t)
    assert abs(m.dominant_frequency(t, y) - f0) <= 1.0 / (n * dt)


def test_spectrum_bad_input_raises_naming_the_field():
    t = 0.1 * np.arange(20)
    y = np.sin(t)
    jitter = t.copy()
    jitter[7] += 0.01
    with pytest.raises(ValueError, match=r"\bt\b.*uniformly"):
        m.dominant_frequency(jitter, y)
    with pytest.raises(ValueError, match=r"\bt\b.*increasing"):
        m.dominant_frequency(t[::-1], y)
    bad = y.copy()
    bad[3] = np.nan
    with pytest.raises(ValueError, match="signal"):
        m.dominant_frequency(t, bad)
    with pytest.raises(ValueError, match="signal"):
        m.amplitude_spectrum(t[:3], y[:3])
    with pytest.raises(ValueError, match="shape"):
        m.amplitude_spectrum(t, y[:-1])
    with pytest.raises(ValueError, match="constant"):
        m.dominant_frequency(t, np.full(20, 0.187))


# --------------------------------------------------------------------------------------
# The scene's eta_max and st_fs
# --------------------------------------------------------------------------------------
F_TOE = 2.0  # toe oscillation [Hz]
TOE_AMP = 0.03  # [m]


def jump_params(**sets):
    """Case 9 (Fr1 5.0): the synthetic jump's d1 at the toe reads ~20 % deep, Fr1 stays in 2.4-6.5."""
    scene = get_scene("hydraulic-jump")
    spec = resolve(scene, solver="sph", solver_params=solver_params("sph"), preset="case-9",
                   sets={"end_time": "5", "window": "2.5", **{k: str(v) for k, v in sets.items()}},
                   resolution="ci", dp=None, end_time=None)
    return scene, spec


def synthetic_jump(scene, p, dt: float = 0.05, t_end: float = 5.0) -> dict[str, np.ndarray]:
    """A tanh jump from d1 to d2 whose toe oscillates about 1.5 m at F_TOE; q through both
    sections; the scene's probes' columns (t, columns)."""
    geo = scene.build_geometry(p, None)
    der = geo.parameters["derived"]
    d1, _, q = scene.flow(p)
    d2 = scene.tailwater(p)
    t = np.round(np.arange(0.0, t_end + dt / 2, dt), 10)
    prof = next(pr for pr in geo.probes if type(pr).__name__ == "DepthProfile")
    x = np.array(prof.stations())
    toe = der["toe_x"] + TOE_AMP * np.sin(2 * np.pi * F_TOE * t)
    depth = d1 + (d2 - d1) * 0.5 * (1 + np.tanh((x[None, :] - toe[:, None]) / 0.1))
    cols = {f"toe:{i}": depth[:, i] for i in range(x.size)}
    cols.update(Q_up=np.full(t.size, q), Q_down=np.full(t.size, q) * (1 + 0.001 * np.cos(t)),
                d1=np.interp(der["x_d1"], x, depth[0]) + 0 * t, d2=np.full(t.size, d2))
    return t, cols


def test_scene_eta_max_and_st_fs_of_a_synthetic_jump():
    scene, spec = jump_params()
    p = spec.params
    t, cols = synthetic_jump(scene, p)
    out = scene.metrics(p, Series(t, cols), spec.dp)
    fr1, d1 = out["fr1"].value, out["d1_at_toe"].value
    eta, st = out["eta_max"], out["st_fs"]
    assert eta.reference == pytest.approx(float(murzyn_chanson_fluctuation(fr1)))
    assert st.reference == pytest.approx(float(chachereau_strouhal(fr1)))
    assert eta.tolerance is None and st.tolerance is None and eta.passed is None and st.passed is None
    # the steepest point of the tanh front: eta' = slope * TOE_AMP / sqrt(2), over d1
    slope = (scene.tailwater(p) - scene.flow(p)[0]) / (2 * 0.1)
    assert eta.value == pytest.approx(slope * TOE_AMP / math.sqrt(2) / d1, rel=0.05)
    v1 = scene.flow(p)[2] / d1
    bin_width = 1.0 / (2.55)  # 51 samples at 0.05 s
    assert abs(st.value * v1 / d1 - F_TOE) <= bin_width
    assert eta.error == pytest.approx((eta.value - eta.reference) / eta.reference)


def test_scene_st_fs_is_nan_for_a_short_window_and_the_toe_unknown():
    scene, spec = jump_params(window=0.3)  # 7 samples
    p = spec.params
    t, cols = synthetic_jump(scene, p)
    out = scene.metrics(p, Series(t, cols), spec.dp)
    assert math.isnan(out["st_fs"].value) and math.isfinite(out["eta_max"].value)
    x, profile, _ = scene.toe_track(p, Series(t, cols))
    fl = scene.fluctuations(p, t, x, profile, float("nan"), float("nan"), 0.044, 3.0)
    assert fl.station is None and math.isnan(fl.eta_max) and math.isnan(fl.st_fs)
    # no roller length: toe .. toe + 8 d1
    fl = scene.fluctuations(p, t, x, profile, 1.5, float("nan"), 0.044, 3.0)
    assert fl.roller == pytest.approx((1.5, 1.5 + 8 * 0.044)) and fl.station is not None
    # Fr1 outside Chachereau & Chanson's range: no reference, no exception
    fl = scene.fluctuations(p, t, x, profile, 1.5, 0.4, 0.044, 8.0)
    assert math.isnan(fl.st_fs_ref) and math.isfinite(fl.eta_max_ref)
