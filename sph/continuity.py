"""Continuity equation and density diffusion, as pair contributions (see sph.momentum
for the notation: F, dx, dz, r2, vr, inv = 1 / ((r2 + eta2)(rho_i + rho_j))).

* Continuity (thesis eq. 3.21): D_i += m_j v_ij . grad_i W_ij = m_j vr F.
* Density diffusion, D_i += delta h c0 psi_ij . grad_i W_ij m_j / rho_j, fluid pairs only:
  - Molteni & Colagrossi (2009): psi_ij = 2 (rho_j - rho_i) x_ji / (r2 + eta2);
  - Fourtakas et al. (2019): the hydrostatic part is removed first,
    rho_j - rho_i -> (rho_j - rho_i) - (rho^H_j - rho^H_i),
    rho^H_j - rho^H_i = rho0 g (z_i - z_j) / c0^2 (the linearised Tait hydrostatic
    density), so a fluid at rest diffuses nothing.
  - Antuono et al. (2010) (the delta-SPH of Marrone et al. 2011): the linear part is removed,
    psi_ij = [2 (rho_j - rho_i) - (<grad rho>^L_i + <grad rho>^L_j) . x_ji] x_ji / r2,
    with the renormalized gradients of sph.density_gradient: any linear density field
    (a hydrostatic column, or a pressure field that is not hydrostatic) diffuses nothing,
    at a free surface or a wall as inside, where Fourtakas's term leaves the difference
    between the actual gradient and the hydrostatic one at the truncated supports. (On the
    ci spillway crest the two read the same crest flow, 2026-12-24: what the diffusion
    costs there is its evening-out of the nappe's curved pressure profile, which neither
    removes; benchmarks.scenes.sph_options ``diffusion_number``.)
  With x_ji . grad_i W_ij = -F r2 the term is
  -2 delta h c0 (drho) F r2 / (r2 + eta2) m_j / rho_j, and 1/(r2 + eta2) = inv (rho_i+rho_j);
  the linear part enters as drho -= lin, lin = -(g_i + g_j) . (x_i - x_j) / 2 (0 unless
  Antuono's; the interaction loops pass it).
"""
from __future__ import annotations

from functools import lru_cache

from sph.config import DensityDiffusion, SolverConfig
from sph.jit import njit

_inline = njit(inline="always", fastmath=True)


@_inline
def continuity_pair(mj, f, vr):
    """m_j v_ij . grad_i W_ij (thesis eq. 3.21)."""
    return mj * vr * f


@lru_cache(maxsize=None)
def make_density_diffusion(config: SolverConfig):
    """The density-diffusion pair term, or a no-op returning 0 when it is off."""
    kind = config.density_diffusion
    if kind is DensityDiffusion.NONE or config.delta == 0.0:

        @_inline
        def no_diffusion(mj, f, r2, dz, rho_i, rho_j, inv_rho_j, rho_sum, inv, fluid_j, lin):
            return 0.0

        return no_diffusion

    coef = -2.0 * config.delta * config.h * config.c0
    hydro = config.rho0 * config.gravity / (config.c0 * config.c0)
    if kind is not DensityDiffusion.FOURTAKAS:
        hydro = 0.0

    @_inline
    def diffusion(mj, f, r2, dz, rho_i, rho_j, inv_rho_j, rho_sum, inv, fluid_j, lin):
        """Molteni & Colagrossi (2009) / Fourtakas et al. (2019) / Antuono et al. (2010)."""
        drho = (rho_j - rho_i) - hydro * dz - lin
        return coef * drho * f * r2 * rho_sum * inv * mj * inv_rho_j * fluid_j

    return diffusion
