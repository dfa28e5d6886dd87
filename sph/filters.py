"""Shepard density filter (Shepard 1968; Colagrossi & Landrini 2003; thesis eqs. 3.32-3.33).

Every `shepard_every` steps the fluid density is re-assigned by the zeroth-order
corrected interpolation

    rho_i = sum_j m_j W_ij / sum_j (m_j / rho_j) W_ij,

over all neighbours (fluid and wall particles: with DBC the walls are part of the
continuum). The thesis applied it every 30-40 steps.
"""
from __future__ import annotations

from functools import lru_cache

import numba
import numpy as np

from sph.config import SolverConfig
from sph.jit import njit
from sph.kernels import make_kernel
from sph.neighbours import Grid, make_row_walk, pair_offset


@lru_cache(maxsize=None)
def make_shepard(config: SolverConfig, grid: Grid):
    w_kernel, _ = make_kernel(config.kernel, config.dim, config.h)
    ncx = grid.shape[0]
    n_rows, neighbour_row = make_row_walk(grid)
    three = config.dim == 3  # rows (x, y, z): the distance takes dy too
    zr = config.dim - 1

    @njit(parallel=True, fastmath=True)
    def shepard(n, pos, mass, rho, inv_rho, fluid, cell, start, out):
        x = pos[0]
        y = pos[1]
        z = pos[zr]
        for i in numba.prange(n):
            if fluid[i] == 0.0:
                out[i] = rho[i]
                continue
            c = cell[i]
            ix = c % ncx
            num = 0.0
            den = 0.0
            for row in range(n_rows):
                lo, hi, sh = neighbour_row(start, c, ix, row)
                for jj in range(lo, hi):
                    j = np.uint64(jj)
                    r2 = pair_offset(x, y, z, i, j, sh, three)[3]
                    wij = w_kernel(r2) * mass[j]
                    num += wij
                    den += wij * inv_rho[j]
            out[i] = num / den
        for i in numba.prange(n):
            rho[i] = out[i]

    return shepard
