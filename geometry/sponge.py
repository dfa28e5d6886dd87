"""The absorbing layer ahead of a held-level outlet, one definition for both solvers.

A held tailwater level is a node of the surface elevation: a surface wave that reaches
it is reflected whole (measured on the jump's case 5 in SPH: a standing pattern of
wavelength ~0.4 m, depth standard deviation 0.02-0.04 m along the tailwater). Ahead of
the outlet segment, over a length

    L = factor H,       H = held level - the segment's foot (the held depth),

the velocity component along the segment (the vertical one for a vertical outlet) is
damped, a sponge layer (Israeli & Orszag 1981, J. Comput. Phys. 41, 115-135) with a
quadratic ramp,

    dv_t/dt = -beta(s) v_t,    beta(s) = SPONGE_RATE sqrt(g / H) (1 - s / L)^2,

s the distance upstream of the segment (0 < s < L): waves lose their orbital motion on
the way in and on the way back; the mean flow through the outlet, normal to the
segment, is not touched. SPH applies it per particle each step (`sph.open_boundaries`),
interFoam as a momentum sink on slabs of cells (`foam_cases.sponge`).
"""
from __future__ import annotations

import math

SPONGE_RATE = 2.0
"""beta at the segment (s = 0), in units of sqrt(g / H) of the held depth H."""


def sponge_length(factor: float, held_depth: float) -> float:
    """L = factor H [m] (factor 0: no layer)."""
    return float(factor) * float(held_depth)


def sponge_rate(s: float, length: float, held_depth: float, gravity: float) -> float:
    """beta(s) [1/s] of the module docstring; 0 outside 0 <= s < length."""
    if not (length > 0.0 and 0.0 <= s < length):
        return 0.0
    r = 1.0 - s / length
    return SPONGE_RATE * math.sqrt(gravity / held_depth) * r * r


__all__ = ["SPONGE_RATE", "sponge_length", "sponge_rate"]
