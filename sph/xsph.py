"""XSPH velocity correction for the position update (Monaghan 1989; thesis eq. 3.34).

    dr_i/dt = v_i + eps sum_j (m_j / rho_ij) v_ji W_ij,   rho_ij = (rho_i + rho_j) / 2,
    eps = 0.5 in the thesis; fluid neighbours only.

The sum is gathered in the force loop (pair term below) into an array that exists only
when eps > 0; the integrators add it to the velocity used to move the particles.
With the shared reciprocal inv = 1/((r2 + eta2)(rho_i + rho_j)):
2 m_j / (rho_i + rho_j) = 2 m_j (r2 + eta2) inv.
"""
from __future__ import annotations

from sph.jit import njit


@njit(inline="always", fastmath=True)
def xsph_pair(mj, w, dvx, dvz, r2eta, inv, fluid_j):
    """eps-less XSPH pair term m_j / rho_ij v_ji W_ij (eps is applied by the caller)."""
    s = -2.0 * mj * w * r2eta * inv * fluid_j
    return s * dvx, s * dvz


@njit(inline="always", fastmath=True)
def xsph_pair3(mj, w, dvx, dvy, dvz, r2eta, inv, fluid_j):
    """3D twin of `xsph_pair`: (x, y, z) components."""
    s = -2.0 * mj * w * r2eta * inv * fluid_j
    return s * dvx, s * dvy, s * dvz
