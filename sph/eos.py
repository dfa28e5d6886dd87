"""Tait equation of state (Batchelor 1967; Monaghan 1994; thesis eq. 3.31).

    P = B [ (rho / rho0)^gamma - 1 ],   B = c0^2 rho0 / gamma,   gamma = 7,
    c(rho) = sqrt(dP/drho) = c0 (rho / rho0)^((gamma - 1) / 2).

`make_eos` returns an njit function filling per-particle pressure P, P / rho^2, sound
speed and 1 / rho once per force evaluation, so the pair loop does no powers or divisions
for them. `hydrostatic_density` inverts the law for a water column at rest.
"""
from __future__ import annotations

from functools import lru_cache

import numba
import numpy as np

from sph.config import LIGHT_PARALLEL, SolverConfig
from sph.jit import njit


def tait_pressure(rho, rho0: float, c0: float, gamma: float = 7.0):
    """P(rho) for arrays or scalars (numpy; used by tests and initialisation)."""
    b = c0 * c0 * rho0 / gamma
    return b * ((np.asarray(rho) / rho0) ** gamma - 1.0)


def hydrostatic_density(depth, rho0: float, c0: float, gamma: float = 7.0, g: float = 9.81):
    """Density that gives P = rho0 g depth through the Tait law: rho0 (1 + P/B)^(1/gamma)."""
    b = c0 * c0 * rho0 / gamma
    return rho0 * (1.0 + rho0 * g * np.asarray(depth) / b) ** (1.0 / gamma)


@lru_cache(maxsize=None)
def make_eos(config: SolverConfig):
    """njit eos(n, rho, press, p_rho2, cs, inv_rho) over the first n particles."""
    rho0 = config.rho0
    b = config.tait_b
    gamma = config.gamma
    c0 = config.c0
    half_gm1 = 0.5 * (gamma - 1.0)
    inv_rho0 = 1.0 / rho0
    seven = gamma == 7.0

    @njit(parallel=LIGHT_PARALLEL, fastmath=True)
    def eos(n, rho, press, p_rho2, cs, inv_rho):
        for i in numba.prange(n):
            r = rho[i]
            x = r * inv_rho0
            if seven:
                x2 = x * x
                x3 = x2 * x
                xg = x3 * x3 * x
                cs[i] = c0 * x3
            else:
                xg = x**gamma
                cs[i] = c0 * x**half_gm1
            p = b * (xg - 1.0)
            ir = 1.0 / r
            press[i] = p
            inv_rho[i] = ir
            p_rho2[i] = p * ir * ir

    return eos
