"""Variable time step (Monaghan & Kos 1999; thesis eqs. 3.42-3.44; DualSPHysics).

    dt = Ct min(dt_f, dt_cv),   dt_f = min_i sqrt(h / |f_i|),
    dt_cv = min_i h / (c_s + max_j |h v_ij . r_ij / (r_ij^2 + eta^2)|),

evaluated with the global maxima (c_s = max_i c_i, the viscous bound's maximum over i),
which can only shorten the step. The per-particle viscous bound comes from the
interaction loop (an L4 norm that is >= the max over j).
"""
from __future__ import annotations

from functools import lru_cache

import numba

from sph.config import SolverConfig


@lru_cache(maxsize=None)
def make_time_step(config: SolverConfig):
    h = config.h
    ct = config.cfl

    @numba.njit(parallel=True, fastmath=True)
    def time_step(n, ace, cs, visc_bound, fluid):
        a2max = 0.0
        cmax = 0.0
        bmax = 0.0
        for i in numba.prange(n):
            a2 = (ace[0, i] * ace[0, i] + ace[1, i] * ace[1, i]) * fluid[i]
            a2max = max(a2max, a2)
            cmax = max(cmax, cs[i])
            bmax = max(bmax, visc_bound[i])
        dt_cv = h / (cmax + bmax)
        if a2max > 0.0:
            dt_f = (h / a2max**0.5) ** 0.5
            return ct * min(dt_f, dt_cv)
        return ct * dt_cv

    return time_step
