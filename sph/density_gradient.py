"""Renormalized density gradient for the delta-SPH diffusion of Antuono et al.

Antuono, Colagrossi, Marrone & Molteni (2010), Comput. Phys. Commun. 181, eq. (16);
Marrone et al. (2011), Comput. Methods Appl. Mech. Engrg. 200, eqs. (5)-(6):

    <grad rho>^L_i = L_i  sum_j (rho_j - rho_i) grad_i W_ij V_j,
    L_i = [ sum_j (x_j - x_i) (x) grad_i W_ij V_j ]^-1,          V_j = m_j / rho_j,

over fluid (and open-boundary buffer) neighbours j. With grad_i W_ij = F_ij (x_i - x_j)
(sph.kernels' F) the matrix is M_i = -sum_j V_j F_ij dx dx^T (dx = x_i - x_j), the
identity for a full kernel support; L_i = M_i^-1 makes the gradient exact for any
linear density field however the support is truncated (a free surface, the fluid's side
of a wall). The diffusion term (sph.continuity) subtracts this linear part from each
pair's density difference, so it diffuses only the field's curvature: a hydrostatic
column, and a flow whose pressure is not hydrostatic (a nappe in near free fall over a
spillway crest), diffuse nothing to first order, at a free surface as inside.

Where M_i is near singular (a splash of a few particles, det M_i < DET_MIN, the
identity's det being 1) the gradient is set to 0: the pair term falls back to Molteni
& Colagrossi's there (Antuono et al. 2012 do the same for isolated particles).

`make_density_gradient(config, grid)` returns the njit pass filling grad_rho (dim rows;
rows (x, z) in 2D, (x, y, z) in 3D) for the first n particles, 0 for walls.
"""
from __future__ import annotations

from functools import lru_cache

import numba
import numpy as np

from sph.config import SolverConfig
from sph.jit import njit
from sph.kernels import make_kernel
from sph.neighbours import Grid, make_row_walk, pair_offset

#: det of the renormalization matrix under which a particle's support is too sparse
#: for a gradient (the full support's matrix is the identity, det 1)
DET_MIN = 0.05


@lru_cache(maxsize=None)
def make_density_gradient(config: SolverConfig, grid: Grid):
    """njit density_gradient(n, pos, mass, rho, inv_rho, fluid, cell, start, grad_rho)."""
    _, fac_kernel = make_kernel(config.kernel, config.dim, config.h)
    ncx = grid.shape[0]
    n_rows, neighbour_row = make_row_walk(grid)
    three = config.dim == 3
    zr = config.dim - 1

    @njit(parallel=True, fastmath=True, boundscheck=False)
    def density_gradient(n, pos, mass, rho, inv_rho, fluid, cell, start, grad_rho):
        x = pos[0]
        y = pos[1]
        z = pos[zr]
        for i in numba.prange(n):
            if fluid[i] == 0.0:
                for d in range(zr + 1):
                    grad_rho[d, i] = 0.0
                continue
            c = cell[i]
            ix = c % ncx
            rhoi = rho[i]
            # M = -sum V F dx dx^T (symmetric) and b = sum (rho_j - rho_i) V F dx
            mxx = 0.0
            mxy = 0.0
            mxz = 0.0
            myy = 0.0
            myz = 0.0
            mzz = 0.0
            bx = 0.0
            by = 0.0
            bz = 0.0
            for row in range(n_rows):
                lo, hi, sh = neighbour_row(start, c, ix, row)
                for jj in range(lo, hi):
                    j = np.uint64(jj)
                    dx, dy, dz, r2 = pair_offset(x, y, z, i, j, sh, three)
                    vf = mass[j] * inv_rho[j] * fac_kernel(r2) * fluid[j]
                    mxx -= vf * dx * dx
                    mxz -= vf * dx * dz
                    mzz -= vf * dz * dz
                    drho = (rho[j] - rhoi) * vf
                    bx += drho * dx
                    bz += drho * dz
                    if three:
                        mxy -= vf * dx * dy
                        myy -= vf * dy * dy
                        myz -= vf * dy * dz
                        by += drho * dy
            if three:
                cxx = myy * mzz - myz * myz
                cxy = mxz * myz - mxy * mzz
                cxz = mxy * myz - mxz * myy
                det = mxx * cxx + mxy * cxy + mxz * cxz
                if not det > DET_MIN:  # also NaN
                    grad_rho[0, i] = 0.0
                    grad_rho[1, i] = 0.0
                    grad_rho[2, i] = 0.0
                    continue
                cyy = mxx * mzz - mxz * mxz
                cyz = mxy * mxz - mxx * myz
                czz = mxx * myy - mxy * mxy
                inv_det = 1.0 / det
                grad_rho[0, i] = (cxx * bx + cxy * by + cxz * bz) * inv_det
                grad_rho[1, i] = (cxy * bx + cyy * by + cyz * bz) * inv_det
                grad_rho[2, i] = (cxz * bx + cyz * by + czz * bz) * inv_det
            else:
                det = mxx * mzz - mxz * mxz
                if not det > DET_MIN:
                    grad_rho[0, i] = 0.0
                    grad_rho[1, i] = 0.0
                    continue
                inv_det = 1.0 / det
                grad_rho[0, i] = (mzz * bx - mxz * bz) * inv_det
                grad_rho[1, i] = (mxx * bz - mxz * bx) * inv_det

    return density_gradient
