"""benchmarks.uncertainty: the batch-means standard error of a window mean."""
from __future__ import annotations

import numpy as np
import pytest

from benchmarks.uncertainty import window_mean


def test_white_noise_standard_error_is_sigma_over_sqrt_n():
    """Independent samples: SE = sigma / sqrt(n). Over 400 seeds, the root mean square
    of the estimate (5 batches of 400 samples; its square is unbiased, the estimate
    itself is low by c4(5) = 0.94) is within 5 % of that, and the window means scatter
    by it (their std within 10 %: 400 draws)."""
    sigma, n = 0.3, 2000
    t = np.arange(n, dtype=float)
    est, means = [], []
    for seed in range(400):
        y = 1.0 + sigma * np.random.default_rng(seed).standard_normal(n)
        wm = window_mean(t, y, 0.0)
        est.append(wm.standard_error)
        means.append(wm.mean)
    exact = sigma / np.sqrt(n)
    rms = float(np.sqrt(np.mean(np.square(est))))
    assert abs(rms / exact - 1.0) < 0.05, (rms, exact)
    assert abs(np.std(means) / exact - 1.0) < 0.10, (np.std(means), exact)


def test_oscillation_of_the_window_length_is_seen():
    """A sine of one period over the window: every sample of the window counts, the
    mean is ~0, and the batch means differ by the sine's swing, so SE is a sizeable
    part of the amplitude (0.24 A for 5 batches), not the white-noise 0.7 A / sqrt(n)."""
    t = np.linspace(0.0, 5.0, 2001)
    y = 0.02 * np.sin(2 * np.pi * (t - 2.5) / 2.5)
    wm = window_mean(t, y, 2.5)
    assert abs(wm.mean) < 1e-4
    assert 0.15 * 0.02 < wm.standard_error < 0.35 * 0.02, wm.standard_error
    assert len(wm.batch_means) == 5


def test_too_short_a_window_is_refused():
    t = np.arange(9, dtype=float)
    with pytest.raises(ValueError, match="holds 9 samples"):
        window_mean(t, t, 0.0)
    with pytest.raises(ValueError, match="batches must be >= 2"):
        window_mean(t, t, 0.0, batches=1)
