"""Two variants of one caller / callee closure pair for tests/test_sph_jit_cache.py (a
module of its own: numba caches only functions defined in a file)."""
from __future__ import annotations

import numba
import numpy as np

from sph import jit


def make(constant: float):
    @jit.njit(parallel=True)
    def leaf(x):
        out = np.empty(x.size)
        for i in numba.prange(x.size):
            out[i] = x[i] * constant + np.sin(x[i]) * 0.0
        return out

    @jit.njit
    def root(x):
        return leaf(x).sum() + 1.0

    return root
