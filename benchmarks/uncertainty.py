"""Sampling uncertainty of a time-mean taken over a short window of a correlated series.

A run's metric is often the mean of a probe over the last part of the run (the jump's
d2 at its gauge, the flow through a section). When the window spans only a period or
two of the flow's own oscillation (the tailwater of a ci jump swings by +-2 cm with a
2-3 s period), that mean is itself a random quantity: runs of the same case that differ
in round-off only (another CPU, another instruction set) land anywhere within a band.
Its standard error, from batch means (Flyvbjerg & Petersen 1989, J. Chem. Phys. 91):
the window is cut into k equal batches of consecutive samples, and

    SE = s(b_1 .. b_k) / sqrt(k),

s the sample standard deviation of the batch means b_i. Batches much longer than the
series' correlation time make the b_i independent; with batches as long as the
oscillation's period, SE is an order-of-magnitude estimate, not a precise one.

Nothing here feeds a run's numbers (it is not in `benchmarks.matrix_make.SOURCES`): the
ci jump's validation test (`tests/test_validation_jump.py`) uses it to say how far a
window mean can be trusted. The report does not show it yet.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class WindowMean:
    """The mean of a series over a window, its batch-means standard error, and the
    batch means themselves."""

    mean: float
    standard_error: float
    batch_means: tuple[float, ...]


def window_mean(t: np.ndarray, y: np.ndarray, t0: float, batches: int = 5) -> WindowMean:
    """Mean of y over t >= t0 and its standard error from `batches` batch means.

    ValueError when the window holds fewer than 2 samples per batch or batches < 2."""
    if batches < 2:
        raise ValueError(f"batches must be >= 2, got {batches}")
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.shape != y.shape:
        raise ValueError(f"t and y differ in shape: {t.shape} vs {y.shape}")
    w = y[t >= t0]
    if w.size < 2 * batches:
        raise ValueError(f"the window t >= {t0} holds {w.size} samples: fewer than 2 per batch "
                         f"for {batches} batches")
    parts = np.array_split(w, batches)
    means = np.array([p.mean() for p in parts])
    return WindowMean(float(w.mean()), float(means.std(ddof=1) / np.sqrt(batches)),
                      tuple(float(m) for m in means))
