"""Momentum equation: pressure gradient and viscous terms, as pair contributions.

Each function returns the acceleration that neighbour j adds to particle i, written with
grad_i W_ij = F (dx, dz), dx = x_i - x_j, r2 = |x_i - x_j|^2, v_ij = v_i - v_j,
vr = v_ij . x_ij and the shared reciprocal ``inv = 1 / ((r2 + eta2) (rho_i + rho_j))``
(one division per pair serves every term), eta2 = 0.01 h^2.

* Pressure (thesis eq. 3.23): a_i += -m_j (P_i / rho_i^2 + P_j / rho_j^2) grad_i W_ij.
* Artificial viscosity (Monaghan 1992; thesis 3.24-3.25):
  Pi_ij = -alpha c_ij mu_ij / rho_ij for vr < 0, else 0, mu_ij = h vr / (r2 + eta2),
  c_ij, rho_ij the pair means; a_i += -m_j Pi_ij grad_i W_ij.
  With the shared reciprocal: Pi_ij = -alpha (c_i + c_j) h min(vr, 0) inv.
* Laminar viscosity (Lo & Shao 2002; thesis 3.27):
  a_i += m_j 4 nu0 (x_ij . grad_i W_ij) / ((rho_i + rho_j)(r2 + eta_nu2)) v_ij,
  with its own regulariser eta_nu2 = 0.001 h^2. The shared 0.01 h^2 (Monaghan's, for
  the artificial viscosity's approach singularity) biases this Laplacian: on a lattice
  at h = sqrt(2) dp the operator applied to z^2 gives 0.980 of the exact value with
  0.01 h^2 and 0.991 with 0.001 h^2 (0.992 without), which shows directly as a 2 %
  too fast Poiseuille flow (tests/test_sph_channel_flows.py). Particles never come
  within 0.03 h of each other, so the smaller eta cannot blow up.
The SPS turbulence stress term (thesis 3.28-3.30) lives in `sph.sps`.

3D (sph.interactions3d): the same terms with the third component dy = y_i - y_j;
`pressure_pair3` and ``make_viscosity(config, dim=3)`` return (x, y, z) components.
"""
from __future__ import annotations

from functools import lru_cache

from sph.config import SolverConfig, Viscosity
from sph.jit import njit

_inline = njit(inline="always", fastmath=True)


@_inline
def pressure_pair(mj, f, dx, dz, p_rho2_sum):
    """-m_j (P_i/rho_i^2 + P_j/rho_j^2) grad_i W (thesis eq. 3.23)."""
    s = -mj * p_rho2_sum * f
    return s * dx, s * dz


@_inline
def pressure_pair3(mj, f, dx, dy, dz, p_rho2_sum):
    """3D twin of `pressure_pair`: (x, y, z) components of -m_j (P_i/rho_i^2 + P_j/rho_j^2) grad_i W."""
    s = -mj * p_rho2_sum * f
    return s * dx, s * dy, s * dz


@lru_cache(maxsize=None)
def make_viscosity(config: SolverConfig, dim: int = 2):
    """The viscous pair term the configuration asks for (artificial or laminar); with
    dim=3 the twin with the y component: f(mj, f, dx, dy, dz, r2, dvx, dvy, dvz, vr,
    c_sum, inv) -> (x, y, z)."""
    h = config.h
    if dim == 3:
        return _make_viscosity3(config)
    if config.viscosity is Viscosity.ARTIFICIAL:
        alpha_h = config.alpha * h

        @_inline
        def artificial(mj, f, dx, dz, r2, dvx, dvz, vr, c_sum, inv):
            """Monaghan (1992) artificial viscosity, thesis eqs. 3.24-3.25."""
            pi_ij = -alpha_h * c_sum * min(vr, 0.0) * inv
            s = -mj * pi_ij * f
            return s * dx, s * dz

        return artificial

    four_nu = 4.0 * config.nu
    eta2 = 0.01 * h * h  # the shared regulariser inside `inv`
    eta_nu2 = 0.001 * h * h

    @_inline
    def laminar(mj, f, dx, dz, r2, dvx, dvz, vr, c_sum, inv):
        """Lo & Shao (2002) laminar viscosity, thesis eq. 3.27 (eta_nu2, see above)."""
        s = mj * four_nu * f * r2 * inv * (r2 + eta2) / (r2 + eta_nu2)
        return s * dvx, s * dvz

    return laminar


def _make_viscosity3(config: SolverConfig):
    """3D twins of the artificial and laminar terms above (same formulas, same eta2)."""
    h = config.h
    if config.viscosity is Viscosity.ARTIFICIAL:
        alpha_h = config.alpha * h

        @_inline
        def artificial3(mj, f, dx, dy, dz, r2, dvx, dvy, dvz, vr, c_sum, inv):
            """Monaghan (1992) artificial viscosity, thesis eqs. 3.24-3.25, in 3D."""
            s = mj * alpha_h * c_sum * min(vr, 0.0) * inv * f
            return s * dx, s * dy, s * dz

        return artificial3

    four_nu = 4.0 * config.nu
    eta2 = 0.01 * h * h
    eta_nu2 = 0.001 * h * h

    @_inline
    def laminar3(mj, f, dx, dy, dz, r2, dvx, dvy, dvz, vr, c_sum, inv):
        """Lo & Shao (2002) laminar viscosity, thesis eq. 3.27, in 3D."""
        s = mj * four_nu * f * r2 * inv * (r2 + eta2) / (r2 + eta_nu2)
        return s * dvx, s * dvy, s * dvz

    return laminar3
