"""Sub-particle-scale (SPS) turbulence, Dalrymple & Rogers (2006); thesis eqs. 3.28-3.30.

Force (3.28):  (1/rho) div tau |_i = sum_j m_j (tau_j / rho_j^2 + tau_i / rho_i^2) . grad_i W.
Stress (3.29): tau_ab / rho = nu_t (2 S_ab - 2/3 S_kk delta_ab) - 2/3 C_l Dl^2 |S|^2 delta_ab,
  nu_t = (C_s Dl)^2 |S|, |S| = sqrt(2 S_ab S_ab), S the strain-rate tensor, Dl = dp,
  C_s = 0.12, C_l = 0.0066.
The velocity gradient is gathered in the force loop itself,
  grad v_i = -sum_j (m_j / rho_j) v_ij (x) grad_i W_ij,
and the stress is updated from it after the loop (lagged by one force evaluation, as in
DualSPHysics). Only a scene that asks for SPS gets these arrays and this pass.

The sum runs over *fluid* neighbours only: wall particles (Adami's extrapolated no-slip
velocity 2 v_w - v~, or DBC's resting velocity) are left out of grad v. The momentum
equation's laminar term still sees them (the wall's shear stress is kept), but the
eddy viscosity of a particle next to the bed is not built from the unresolved jump of
the velocity across the wall: Smagorinsky's nu_t = (C_s Dl)^2 |S| knows no wall and,
fed that jump, puts its largest eddy viscosity at the bed, where the true one
vanishes (van Driest 1956 damps it as (1 - exp(-y+/A+))^2; Moin & Kim 1982). Measured
on Chachereau & Chanson case 5 (ci, inflow 0.036 m at the gate): with the wall pairs
the jet thickened to d1 = 0.048 m at the toe (+8 % on the measured 0.0444 m), Fr1 fell
to 2.80 (3.19 measured) and the toe sat at 1.24 m instead of 1.5 m; without them
d1 = 0.0446 m, Fr1 3.17, toe 1.49-1.57 m.

Layouts: 2D tau/rho^2 rows (xx, xz, zz), grad v rows (dvx/dx, dvx/dz, dvz/dx, dvz/dz);
3D tau/rho^2 rows (xx, yy, zz, xy, xz, yz), grad v rows d v_a / d x_b at 3 a + b
(a, b = x, y, z), so |S|^2 and the trace run over all three axes.
"""
from __future__ import annotations

from functools import lru_cache

import numba

from sph.config import LIGHT_PARALLEL, SolverConfig
from sph.jit import njit

#: Arrays that exist only when SPS is on: tau / rho^2 (xx, xz, zz) and grad v (4 terms).
SPS_ARRAYS = ("tau", "grad_v")


def sps_rows(dim: int) -> tuple[int, int]:
    """(rows of tau, rows of grad v): (3, 4) in 2D, (6, 9) in 3D."""
    return (3, 4) if dim == 2 else (6, 9)


@lru_cache(maxsize=None)
def make_sps_stress(config: SolverConfig):
    """njit pass: tau/rho^2 from the gathered velocity gradient (thesis eq. 3.29)."""
    smag = (config.sps_cs * config.dp) ** 2
    blin = (2.0 / 3.0) * config.sps_cl * config.dp**2
    if config.dim == 3:
        return _make_sps_stress3(smag, blin)

    @njit(parallel=LIGHT_PARALLEL, fastmath=True)
    def sps_stress(n, grad_v, inv_rho, fluid, tau):
        for i in numba.prange(n):
            sxx = grad_v[0, i]
            szz = grad_v[3, i]
            sxz = 0.5 * (grad_v[1, i] + grad_v[2, i])
            s2 = 2.0 * (sxx * sxx + szz * szz + 2.0 * sxz * sxz)  # 2 S:S
            nu_t = smag * (s2**0.5)
            iso = -(2.0 / 3.0) * nu_t * (sxx + szz) - blin * s2
            k = inv_rho[i] * fluid[i]  # tau/rho -> tau/rho^2; walls carry no stress
            tau[0, i] = k * (2.0 * nu_t * sxx + iso)
            tau[1, i] = k * (2.0 * nu_t * sxz)
            tau[2, i] = k * (2.0 * nu_t * szz + iso)

    return sps_stress


@njit(inline="always", fastmath=True)
def sps_force_pair(mj, f, dx, dz, txx, txz, tzz):
    """m_j (tau_i/rho_i^2 + tau_j/rho_j^2) . grad_i W (thesis 3.28); t** are the sums."""
    s = mj * f
    return s * (txx * dx + txz * dz), s * (txz * dx + tzz * dz)


def _make_sps_stress3(smag: float, blin: float):
    """3D twin of the stress pass (eq. 3.29 with all six components)."""

    @njit(parallel=LIGHT_PARALLEL, fastmath=True)
    def sps_stress3(n, grad_v, inv_rho, fluid, tau):
        for i in numba.prange(n):
            sxx = grad_v[0, i]
            syy = grad_v[4, i]
            szz = grad_v[8, i]
            sxy = 0.5 * (grad_v[1, i] + grad_v[3, i])
            sxz = 0.5 * (grad_v[2, i] + grad_v[6, i])
            syz = 0.5 * (grad_v[5, i] + grad_v[7, i])
            s2 = 2.0 * (sxx * sxx + syy * syy + szz * szz
                        + 2.0 * (sxy * sxy + sxz * sxz + syz * syz))  # 2 S:S
            nu_t = smag * (s2**0.5)
            iso = -(2.0 / 3.0) * nu_t * (sxx + syy + szz) - blin * s2
            k = inv_rho[i] * fluid[i]
            tau[0, i] = k * (2.0 * nu_t * sxx + iso)
            tau[1, i] = k * (2.0 * nu_t * syy + iso)
            tau[2, i] = k * (2.0 * nu_t * szz + iso)
            tau[3, i] = k * (2.0 * nu_t * sxy)
            tau[4, i] = k * (2.0 * nu_t * sxz)
            tau[5, i] = k * (2.0 * nu_t * syz)

    return sps_stress3


@njit(inline="always", fastmath=True)
def sps_force_pair3(mj, f, dx, dy, dz, txx, tyy, tzz, txy, txz, tyz):
    """3D twin of `sps_force_pair`: (x, y, z) of m_j (tau_i/rho_i^2 + tau_j/rho_j^2) . grad_i W."""
    s = mj * f
    return (s * (txx * dx + txy * dy + txz * dz), s * (txy * dx + tyy * dy + tyz * dz),
            s * (txz * dx + tyz * dy + tzz * dz))
