"""Flow rate by counting particles through a section (the thesis's method).

The thesis (DualSPHysics) measured the discharge by counting the fluid particles that
pass a section and multiplying by the particle volume, q = (sum of m_j / rho0 of the
particles that crossed) / (t1 - t0) per unit width. Here every step adds, for each
vertical section x = x_s, z0 <= z <= z1, the signed volume of the fluid particles
whose x went past x_s during the step (start-of-step position x0 from the symplectic
predictor, end-of-step x1):

    V_s += sum_j s_j m_j / rho0,   s_j = +1 if x0 < x_s <= x1, -1 if x1 < x_s <= x0,

z taken at the end of the step (in 3D, over a slice of width W, V_s is per unit width:
m_j / (rho0 W)). The probe series carries the cumulative V_s [m^2]
(`<section>:volume` columns), and the metric is the mean flow over a window,
(V_s(t1) - V_s(t0)) / (t1 - t0): exact bookkeeping of the particles, quantised by one
particle volume dp^2 per crossing, beside the kernel-interpolated flux of sph.probes.
Built only when the scene has flow sections (``config.count_sections`` > 0).
"""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from sph.config import SolverConfig
from sph.jit import njit

FLUID = 0
SECTION_X, SECTION_Z0, SECTION_Z1 = range(3)


def section_array(sections) -> np.ndarray:
    """(k, 3) float64 array of (x, z0, z1) per section for the compiled count."""
    out = np.zeros((len(sections), 3))
    for k, (x, z0, z1) in enumerate(sections):
        if not (np.isfinite([x, z0, z1]).all() and z1 > z0):
            raise ValueError(f"flow section (x={x!r}, z0={z0!r}, z1={z1!r}) is not allowed: "
                             "finite numbers with z1 > z0")
        out[k] = (x, z0, z1)
    return out


@lru_cache(maxsize=None)
def make_flow_count(config: SolverConfig):
    """njit count(n, pos0, pos, kind, mass, sections, volume): adds this step's crossings."""
    # per unit width: in 3D a particle's volume m / rho0 is spread over the slice width
    inv_rho0 = 1.0 / (config.rho0 * (config.width if config.dim == 3 else 1.0))
    zrow = config.dim - 1

    @njit
    def count(n, pos0, pos, kind, mass, sections, volume):
        for i in range(n):
            if kind[i] != FLUID:
                continue
            x0 = pos0[0, i]
            x1 = pos[0, i]
            z = pos[zrow, i]
            for k in range(sections.shape[0]):
                xs = sections[k, SECTION_X]
                if z < sections[k, SECTION_Z0] or z > sections[k, SECTION_Z1]:
                    continue
                if x0 < xs <= x1:
                    volume[k] += mass[i] * inv_rho0
                elif x1 < xs <= x0:
                    volume[k] -= mass[i] * inv_rho0

    return count
