"""Variable time step (Monaghan & Kos 1999; thesis eqs. 3.42-3.44; DualSPHysics).

    dt = Ct min(dt_f, dt_cv),   dt_f = min_i sqrt(h / |f_i|),
    dt_cv = min_i h / (c_s + max_j |h v_ij . r_ij / (r_ij^2 + eta^2)|),

and, with a physical viscosity nu, the viscous diffusion limit
dt <= 0.125 h^2 / nu (Morris, Fox & Zhu 1997, eq. 19; inactive for water at laboratory
scale, decisive for the low-Reynolds channel flows), evaluated with the global maxima (c_s = max_i c_i, the viscous bound's maximum over i),
which can only shorten the step. The per-particle viscous bound comes from the
interaction loop (an L4 norm that is >= the max over j).
"""
from __future__ import annotations

from functools import lru_cache

import numba

from sph.config import LIGHT_PARALLEL, SolverConfig
from sph.jit import njit


@lru_cache(maxsize=None)
def make_time_step(config: SolverConfig):
    h = config.h
    ct = config.cfl
    dt_nu = 0.125 * h * h / config.nu if (config.laminar and config.nu > 0.0) else 1.0e300
    three = config.dim == 3  # |f_i| takes the y component too

    @njit(parallel=LIGHT_PARALLEL, fastmath=True)
    def time_step(n, ace, cs, visc_bound, fluid):
        a2max = 0.0
        cmax = 0.0
        bmax = 0.0
        for i in numba.prange(n):
            a2 = ace[0, i] * ace[0, i] + ace[1, i] * ace[1, i]
            if three:
                a2 += ace[2, i] * ace[2, i]
            a2 *= fluid[i]
            a2max = max(a2max, a2)
            cmax = max(cmax, cs[i])
            bmax = max(bmax, visc_bound[i])
        dt_cv = h / (cmax + bmax)
        if a2max > 0.0:
            dt_f = (h / a2max**0.5) ** 0.5
            return min(ct * min(dt_f, dt_cv), dt_nu)
        return min(ct * dt_cv, dt_nu)

    return time_step
