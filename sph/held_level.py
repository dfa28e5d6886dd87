"""Moving the level a held outlet holds while the run goes (a boundary control,
`geometry.control`): the tailwater gate of a flume turned between outputs.

A held outlet keeps the band behind its segment filled with outlet buffer particles on
the fluid lattice below its level z_out, each with the hydrostatic density of that level
(`sph.open_boundaries`, the outlet of its module docstring). A new level z' therefore
(2D, host side, between steps):

* removes the band's particles at z >= z' (moved out of the grid, as the outlet removes
  particles; the next neighbour sort drops them);
* adds the band's lattice rows z_out <= z < z' (the lattice of `buffer_particles`, at
  the band's speed);
* gives every band particle the hydrostatic density of z' and the mass that goes with it,
      rho = rho0 (1 + rho0 g (z' - z) / B)^(1/gamma),   m = rho dp^2,
  as at the band's creation;
* scales Flather's external velocity u_ext = q / H of an outlet whose flow is known
  (MEAN_FIXED) to the new held depth H' = z' - z_foot: u_ext' = u_ext H / H'.
"""
from __future__ import annotations

import numpy as np

from geometry.particles import lattice_points
from sph.config import SolverConfig
from sph.open_boundary_specs import (DEPTH, FAR, HELD, LENGTH, LEVEL_MODE, MEAN, MEAN_FIXED, NX, NZ,
                                     OUTLET, P0X, P0Z, SPEED, SURFACE, TX, TZ, OpenBoundaryError,
                                     hydrostatic_rho)
from sph.particles import grow_state


def check_held_outlets(config: SolverConfig, outlets: np.ndarray, initial: float | None) -> None:
    """OpenBoundaryError unless the run can move an outlet level: 2D, a held outlet, and
    the control's initial level the one the outlets start at."""
    if config.dim != 2:
        raise OpenBoundaryError(f"a controlled outlet level is not allowed with dim={config.dim}: "
                                "2D runs only")
    held = outlets[outlets[:, LEVEL_MODE] == HELD]
    if held.shape[0] == 0:
        raise OpenBoundaryError("a controlled outlet level needs an outlet that holds a level "
                                "(the scene has none)")
    if initial is not None and not np.allclose(held[:, SURFACE], initial, rtol=0.0, atol=1e-12):
        raise OpenBoundaryError(f"control initial outlet_level={initial!r} is not allowed: the "
                                f"level the outlets start at, {held[:, SURFACE].tolist()}")


def set_held_level(state, n: int, config: SolverConfig, origin, level: float) -> int:
    """Hold `level` [m] at every held outlet of `state` (module docstring); returns the
    new particle count (the added band particles follow the first n)."""
    outlets = state["outlets"]
    dp = config.dp
    for s in outlets:
        if s[LEVEL_MODE] != HELD or level == s[SURFACE]:
            continue
        foot = min(s[P0Z], s[P0Z] + s[LENGTH] * s[TZ])
        if not level > foot + dp:
            raise OpenBoundaryError(f"outlet level={level:g} m is not allowed: above the "
                                    f"outlet's foot + dp = {foot + dp:g} m")
        pos = state["pos"]
        band = _band(state, n, s, dp)
        gone = np.flatnonzero(band & (pos[1, :n] >= level))
        pos[:, gone] = FAR
        state["vel"][:, gone] = 0.0
        state["ob_count"][2] += gone.size  # removed
        if level > s[SURFACE]:
            n = _add_rows(state, n, config, origin, s, s[SURFACE], level)
            band = _band(state, n, s, dp)
        keep = np.flatnonzero(band & (state["pos"][1, :n] < level))
        rho = hydrostatic_rho(config, level - state["pos"][1, keep])
        state["rho"][keep] = rho
        state["mass"][keep] = rho * dp**2
        if s[MEAN_FIXED]:
            s[MEAN] *= (s[SURFACE] - foot) / (level - foot)
        s[SURFACE] = level
    return n


def _band(state, n: int, s, dp: float) -> np.ndarray:
    """Mask of the first n particles that are outlet particles in the band of spec row
    `s` (a spacing of slack along the segment and a drifted particle's two behind it)."""
    p0, t, m = s[[P0X, P0Z]], s[[TX, TZ]], s[[NX, NZ]]  # m: out of the fluid
    rel = state["pos"][:, :n] - p0[:, None]
    along, behind = t @ rel, m @ rel
    return ((state["kind"][:n] == OUTLET) & (along > -dp) & (along < s[LENGTH] + dp)
            & (behind > -dp) & (behind <= s[DEPTH] + 2.0 * dp))


def _add_rows(state, n: int, config: SolverConfig, origin, s, z_from: float, z_to: float) -> int:
    """Append the band's lattice points z_from <= z < z_to as outlet particles moving at
    the band's speed; returns the new count."""
    dp = config.dp
    p0, t, m = s[[P0X, P0Z]], s[[TX, TZ]], s[[NX, NZ]]
    corners = np.array([p0, p0 + s[LENGTH] * t, p0 + s[DEPTH] * m, p0 + s[LENGTH] * t + s[DEPTH] * m])
    x, z = lattice_points(origin, dp, corners.min(axis=0) - dp, corners.max(axis=0) + dp)
    rel = np.stack([x - p0[0], z - p0[1]])
    along, behind = t @ rel, m @ rel
    keep = ((along >= 0.0) & (along < s[LENGTH]) & (behind > 0.0) & (behind <= s[DEPTH] + 1e-9 * dp)
            & (z >= z_from) & (z < z_to))
    k = int(np.sum(keep))
    if k == 0:
        return n
    if n + k > state["pos"].shape[1]:
        grow_state(state, n, 2 * (n + k))
    new = slice(n, n + k)
    rho = hydrostatic_rho(config, z_to - z[keep])
    state["pos"][0, new], state["pos"][1, new] = x[keep], z[keep]
    state["vel"][0, new], state["vel"][1, new] = s[SPEED] * m[0], s[SPEED] * m[1]
    state["rho"][new] = rho
    state["mass"][new] = rho * dp**2
    state["kind"][new] = OUTLET
    state["body"][new] = -1
    state["fluid"][new] = 1.0
    for name in ("vel_m1", "rho_m1", "tau"):
        if name in state.arrays:
            state[name][..., new] = state["vel"][:, new] if name == "vel_m1" else (
                state["rho"][new] if name == "rho_m1" else 0.0)
    state["ob_count"][3] += k  # buffer particles created
    return n + k
