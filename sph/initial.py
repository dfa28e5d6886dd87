"""Initial density: water at rest in hydrostatic balance.

Fluid: in each lattice column the free surface is taken half a spacing above the top
fluid particle, the depth d below it gives P = rho0 g d and the density by inverting the
Tait law, rho = rho0 (1 + P/B)^(1/gamma) (sph.eos.hydrostatic_density).
Walls (DBC): each wall particle takes the pressure of its nearest fluid particle within
the kernel support, extrapolated hydrostatically to its own height,
P_w = P_f + rho0 g (z_f - z_w), clamped to >= 0 (dry walls stay at rho0).
Starting in balance avoids the pressure wave a uniform rho0 start sends through a tank.
"""
from __future__ import annotations

import numpy as np

from sph.config import SolverConfig
from sph.eos import hydrostatic_density


def fluid_depths(pos: np.ndarray, fluid: np.ndarray, dp: float) -> np.ndarray:
    """Depth of each fluid particle below the top of its lattice column (+ dp/2)."""
    x = pos[0]
    z = pos[-1]
    depth = np.zeros(x.shape)
    if not fluid.any():
        return depth
    if pos.shape[0] == 3:
        keys = np.stack([np.round(x / dp), np.round(pos[1] / dp)])
    else:
        keys = np.round(x / dp)[None, :]
    idx = np.nonzero(fluid)[0]
    _, inverse = np.unique(keys[:, idx], axis=1, return_inverse=True)
    inverse = inverse.ravel()
    top = np.full(inverse.max() + 1, -np.inf)
    np.maximum.at(top, inverse, z[idx])
    depth[idx] = top[inverse] + 0.5 * dp - z[idx]
    return depth


def hydrostatic_initial_density(config: SolverConfig, pos: np.ndarray, kind: np.ndarray) -> np.ndarray:
    """Initial density of all particles (fluid and walls), see the module docstring."""
    fluid = kind == 0
    depth = fluid_depths(pos, fluid, config.dp)
    rho = np.full(pos.shape[1], config.rho0)
    rho[fluid] = hydrostatic_density(depth[fluid], config.rho0, config.c0, config.gamma, config.gravity)
    walls = np.nonzero(~fluid)[0]
    fl = np.nonzero(fluid)[0]
    if walls.size == 0 or fl.size == 0:
        return rho
    # nearest fluid particle by a coarse bucket search in numpy (init only, O(N))
    cell = config.support
    key_f = np.floor(pos[:, fl] / cell).astype(np.int64)
    key_w = np.floor(pos[:, walls] / cell).astype(np.int64)
    buckets: dict[tuple, list[int]] = {}
    for k, i in zip(map(tuple, key_f.T), fl):
        buckets.setdefault(k, []).append(i)
    dim = pos.shape[0]
    offsets = np.array(np.meshgrid(*[[-1, 0, 1]] * dim, indexing="ij")).reshape(dim, -1).T
    p_fluid = config.rho0 * config.gravity * depth
    for w, kw in zip(walls, key_w.T):
        cand = [i for off in offsets for i in buckets.get(tuple(kw + off), ())]
        if not cand:
            continue
        cand = np.array(cand)
        d2 = np.sum((pos[:, cand] - pos[:, w : w + 1]) ** 2, axis=0)
        k = int(np.argmin(d2))
        if d2[k] > cell * cell:
            continue
        f = cand[k]
        p = p_fluid[f] + config.rho0 * config.gravity * (pos[-1, f] - pos[-1, w])
        if p > 0.0:
            rho[w] = hydrostatic_density(p / (config.rho0 * config.gravity), config.rho0,
                                         config.c0, config.gamma, config.gravity)
    return rho
