"""Generalized wall boundary condition (Adami, Hu & Adams 2012, J. Comput. Phys. 231).

Wall particles take, before every force evaluation, the state the fluid next to them
implies instead of integrating their own continuity equation (DBC). For wall particle w
with fluid neighbours f (kernel W_wf, r_wf = x_w - x_f):

    p_w   = ( sum_f p_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf ) / sum_f W_wf   (eq. 27)
    rho_w = rho0 (p_w / B + 1)^(1/gamma)                                     (Tait, inverted)
    v~_w  = sum_f v_f W_wf / sum_f W_wf,      v_w = 2 v_body - v~_w          (eqs. 22-23)

g = (body_force_x, -g). The extrapolated velocity v_w (no-slip) is seen by the viscous
terms only (kept as ``wall_dv = v_w - v_body``, zero for fluid), so that the velocity
interpolated at the wall surface is the body's; the continuity equation and the wall's
own motion use the body velocity (Adami et al. 2012, sec. 2.3: using the extrapolated
velocity there too lets a fast stream along a wall (a 2 m/s jet over the bed) decompress
the fluid next to it and leak through -- measured here on the hydraulic jump). The wall's
acceleration a_w is zero for fixed walls and for bodies moving at a constant prescribed
velocity (the Janosi gate), so it is left out.

The pressure gradient that carries p_f to the wall (``wall_pressure``):

* ``hydrostatic`` (eq. 27 for a fixed wall): grad p = rho g, the fluid next to the wall
  at rest relative to it;
* ``fluid_acceleration``: each fluid neighbour's own momentum balance,
  grad p = rho_f (g - a_f), with a_f its acceleration of the last force evaluation
  (inlet and outlet buffer particles: a_f = 0). For flow along a curved wall this adds the
  curvature term of the wall-normal pressure gradient, dp/dn = rho (g . n + kappa u_t^2)
  (n into the fluid, kappa > 0 where the wall is convex): over the Vattenfall ogee crest
  u_t ~ 1.2 m/s and kappa ~ 1 / (0.05-0.09 m), a centripetal 16-29 m/s^2, two or three
  times g, so the hydrostatic extrapolation puts the crest's wall pressure a few hundred Pa
  too high one particle spacing in and pushes the first fluid row off the wall (measured:
  0.4 dp further from it than over a flat bed, which lowers the crest's discharge by
  1.5 x 0.4 dp / He, about 5 % at 9 mm). The viscous part of a_f is in it too: along a no-slip
  wall it is tangential and of order nu_t u / dp^2, about 1 m/s^2 at ci, a few Pa here.

The pressure is clamped at p_w >= 0 (as DBC walls are kept at rho >= rho0: no suction
that glues fluid to walls). With ``fluid_acceleration`` the clamp also bounds a loop:
a fluid particle drawn toward the wall lowers the wall's pressure, which draws it
further; unclamped (tried on the ci chute, 2026-12-24) the wall pressure ran down to
-B, where the inverted Tait equation gives rho_w = 0, and the 4 s run died of a division
by zero. Measured with the clamp (ci, 2026-12-24): the chute's crest flow -7.6 -> -6.9 %
of the WES rating, the tank layout's gate (counted) -6.4 -> -5.1 % of q; but the tank
layouts of cases 8-10 (ci) and of case 5 at 6 particles across the gate went unstable
(density deviation 0.11-0.39 at 0.4-1.7 s, mostly on the gate's upstream face, where the
tank's surface meets it): a spike of a_f is a spike of p_w, and the loop also runs the
other way (a particle pushed off the wall raises the wall's pressure). Only the chute
uses it (docs/jump-and-chute.md).

Why it matters here: a DBC wall repels fluid from about 1.5 dp away, so a gate opening
of a few dp loses a large part of its section (the thesis's gate flow came out 30-50 %
low). With this condition the fluid sits dp/2 from the wall particles, the same gap as
fluid-fluid spacing, so the full opening passes flow.
"""
from __future__ import annotations

from functools import lru_cache

import numba
import numpy as np

from geometry.particles import ParticleKind
from sph.config import SolverConfig, WallPressure
from sph.jit import njit
from sph.kernels import make_kernel
from sph.neighbours import Grid, make_row_walk

FLUID = int(ParticleKind.FLUID)
MOVING = int(ParticleKind.MOVING_WALL)


@lru_cache(maxsize=None)
def make_adami_walls(config: SolverConfig, grid: Grid):
    """njit adami(n, pos, vel, rho, press, fluid, kind, body, body_vel, cell, start, wall_dv, ace).

    Sets rho (and wall_dv with no-slip) of every wall particle (fluid == 0) from its
    fluid neighbours; the equation of state then gives its pressure as for any particle.
    ace (the last force evaluation's accelerations, in the current particle order) is
    read only with ``wall_pressure = fluid_acceleration``.
    """
    w_kernel, _ = make_kernel(config.kernel, config.dim, config.h)
    ncx = grid.shape[0]
    n_rows, neighbour_row = make_row_walk(grid)
    rho0 = config.rho0
    inv_b = 1.0 / config.tait_b
    inv_gamma = 1.0 / config.gamma
    gx = config.body_force_x
    gz = -config.gravity
    no_slip = config.no_slip
    own_acceleration = config.wall_pressure is WallPressure.FLUID_ACCELERATION

    three = config.dim == 3
    zr = config.dim - 1  # the row of z: 1 in 2D, 2 in 3D

    @njit(parallel=True, fastmath=True, boundscheck=False)
    def adami(n, pos, vel, rho, press, fluid, kind, body, body_vel, cell, start, wall_dv, ace):
        x = pos[0]
        y = pos[1]  # z in 2D: read only in 3D
        z = pos[zr]
        for i in numba.prange(n):
            if fluid[i] != 0.0:
                if no_slip:
                    wall_dv[0, i] = 0.0
                    wall_dv[1, i] = 0.0
                    if three:
                        wall_dv[2, i] = 0.0
                continue
            c = cell[i]
            ix = c % ncx
            xi = x[i]
            yi = y[i]
            zi = z[i]
            wsum = 0.0
            psum = 0.0
            rx = 0.0
            rz = 0.0
            ra = 0.0
            ux = 0.0
            uy = 0.0
            uz = 0.0
            for row in range(n_rows):
                lo, hi, sh = neighbour_row(start, c, ix, row)
                for jj in range(lo, hi):
                    j = np.uint64(jj)
                    dx = xi - (x[j] + sh)
                    dz = zi - z[j]
                    r2 = dx * dx + dz * dz
                    if three:
                        dy = yi - y[j]
                        r2 += dy * dy
                    w = w_kernel(r2) * fluid[j]
                    wsum += w
                    psum += press[j] * w
                    rw = rho[j] * w
                    rx += rw * dx
                    rz += rw * dz
                    if own_acceleration and kind[j] == FLUID:
                        # -a_f . r_wf (g . r_wf is in rx, rz)
                        adot = ace[0, j] * dx + ace[zr, j] * dz
                        if three:
                            adot += ace[1, j] * (yi - y[j])
                        ra -= rw * adot
                    ux += vel[0, j] * w
                    uz += vel[zr, j] * w
                    if three:
                        uy += vel[1, j] * w
            bx = 0.0
            bz = 0.0
            if kind[i] == MOVING:
                b = body[i]
                bx = body_vel[b, 0]
                bz = body_vel[b, 1]
            if wsum > 0.0:
                p = (psum + gx * rx + gz * rz + ra) / wsum
                p = max(p, 0.0)
                rho[i] = rho0 * (p * inv_b + 1.0) ** inv_gamma
                if no_slip:
                    wall_dv[0, i] = bx - ux / wsum
                    wall_dv[zr, i] = bz - uz / wsum
                    if three:
                        wall_dv[1, i] = -uy / wsum
            else:
                rho[i] = rho0
                if no_slip:
                    wall_dv[0, i] = 0.0
                    wall_dv[1, i] = 0.0
                    if three:
                        wall_dv[2, i] = 0.0
            vel[0, i] = bx
            vel[zr, i] = bz
            if three:
                vel[1, i] = 0.0

    return adami
