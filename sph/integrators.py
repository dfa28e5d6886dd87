"""Time integration: symplectic predictor-corrector and Verlet (DualSPHysics's schemes).

Symplectic (Leimkuhler et al. 1996; thesis eqs. 3.38-3.41, as in DualSPHysics):
  predictor  v^{n+1/2} = v^n + dt/2 F^n,  rho^{n+1/2} = rho^n + dt/2 D^n,
             r^{n+1/2} = r^n + dt/2 (v^n + eps X^n)
  corrector  v^{n+1} = v^n + dt F^{n+1/2},
             r^{n+1} = r^n + dt/2 (v^n + v^{n+1}) + dt eps X^{n+1/2},
             rho^{n+1} = rho^n (2 - e) / (2 + e),  e = -(D^{n+1/2} / rho^{n+1/2}) dt.
Verlet (Verlet 1967; DualSPHysics):
  v^{n+1} = v^{n-1} + 2 dt F^n,  rho^{n+1} = rho^{n-1} + 2 dt D^n,
  r^{n+1} = r^n + dt (v^n + eps X^n) + dt^2/2 F^n,
  and every `verlet_euler_every` steps the Euler step v^{n+1} = v^n + dt F^n,
  rho^{n+1} = rho^n + dt D^n that decouples the two leapfrog sequences.
X is the XSPH sum (sph.xsph). Walls (DBC) integrate density only and are not allowed
below rho0 (as in DualSPHysics: no suction that would glue fluid to walls); moving walls
follow their body's prescribed velocity `body_vel[b]` (sph.boundaries). Inlet and outlet
buffer particles (sph.open_boundaries) move with their own prescribed velocity,
r^{n+1} = r^n + dt v, and keep their density (the buffer pass sets it).

3D (rows x, y, z): every update also runs on row 2 (compile-time branches, so the 2D
code is unchanged); a moving body's prescribed velocity (vx, vz) goes to rows 0 and 2.
"""
from __future__ import annotations

from functools import lru_cache

import numba

from sph.config import LIGHT_PARALLEL, SolverConfig
from sph.jit import njit

FLUID = 0
MOVING = 2
INLET = 3  # kinds >= INLET are open-boundary buffer particles


@lru_cache(maxsize=None)
def make_symplectic(config: SolverConfig):
    eps = config.xsph_eps
    xsph_on = eps > 0.0
    rho_floor = config.rho0
    three = config.dim == 3
    zr = config.dim - 1

    @njit(parallel=LIGHT_PARALLEL, fastmath=True)
    def predictor(n, dt, pos, vel, rho, ace, arho, xsph, kind, body, body_vel, pos0, vel0, rho0):
        half = 0.5 * dt
        for i in numba.prange(n):
            x = pos[0, i]
            z = pos[1, i]
            ux = vel[0, i]
            uz = vel[1, i]
            r = rho[i]
            pos0[0, i] = x
            pos0[1, i] = z
            vel0[0, i] = ux
            vel0[1, i] = uz
            rho0[i] = r
            k = kind[i]
            if three:
                w = pos[2, i]
                uw = vel[2, i]
                pos0[2, i] = w
                vel0[2, i] = uw
            if k == FLUID:
                mx = ux
                mz = uz
                if xsph_on:
                    mx += eps * xsph[0, i]
                    mz += eps * xsph[1, i]
                pos[0, i] = x + half * mx
                pos[1, i] = z + half * mz
                vel[0, i] = ux + half * ace[0, i]
                vel[1, i] = uz + half * ace[1, i]
                if three:
                    mw = uw
                    if xsph_on:
                        mw += eps * xsph[2, i]
                    pos[2, i] = w + half * mw
                    vel[2, i] = uw + half * ace[2, i]
                rho[i] = r + half * arho[i]
            elif k >= INLET:
                pos[0, i] = x + half * ux
                pos[1, i] = z + half * uz
                if three:
                    pos[2, i] = w + half * uw
            else:
                rho[i] = max(r + half * arho[i], rho_floor)
                if k == MOVING:
                    b = body[i]
                    vel[0, i] = body_vel[b, 0]
                    vel[zr, i] = body_vel[b, 1]
                    pos[0, i] = pos0[0, i] + half * body_vel[b, 0]
                    pos[zr, i] = pos0[zr, i] + half * body_vel[b, 1]
                    if three:
                        vel[1, i] = 0.0

    @njit(parallel=LIGHT_PARALLEL, fastmath=True)
    def corrector(n, dt, pos, vel, rho, ace, arho, xsph, kind, body, body_vel, pos0, vel0, rho0):
        half = 0.5 * dt
        for i in numba.prange(n):
            k = kind[i]
            e = -arho[i] / rho[i] * dt
            rn = rho0[i] * (2.0 - e) / (2.0 + e)
            if k == FLUID:
                ux = vel0[0, i] + dt * ace[0, i]
                uz = vel0[1, i] + dt * ace[1, i]
                mx = 0.5 * (vel0[0, i] + ux)
                mz = 0.5 * (vel0[1, i] + uz)
                if xsph_on:
                    mx += eps * xsph[0, i]
                    mz += eps * xsph[1, i]
                pos[0, i] = pos0[0, i] + dt * mx
                pos[1, i] = pos0[1, i] + dt * mz
                vel[0, i] = ux
                vel[1, i] = uz
                if three:
                    uw = vel0[2, i] + dt * ace[2, i]
                    mw = 0.5 * (vel0[2, i] + uw)
                    if xsph_on:
                        mw += eps * xsph[2, i]
                    pos[2, i] = pos0[2, i] + dt * mw
                    vel[2, i] = uw
                rho[i] = rn
            elif k >= INLET:
                pos[0, i] = pos0[0, i] + dt * vel0[0, i]
                pos[1, i] = pos0[1, i] + dt * vel0[1, i]
                if three:
                    pos[2, i] = pos0[2, i] + dt * vel0[2, i]
                rho[i] = rho0[i]
            else:
                rho[i] = max(rn, rho_floor)
                if k == MOVING:
                    b = body[i]
                    pos[0, i] = pos0[0, i] + dt * body_vel[b, 0]
                    pos[zr, i] = pos0[zr, i] + dt * body_vel[b, 1]

    return predictor, corrector


@lru_cache(maxsize=None)
def make_verlet(config: SolverConfig):
    eps = config.xsph_eps
    xsph_on = eps > 0.0
    rho_floor = config.rho0
    three = config.dim == 3
    zr = config.dim - 1

    @njit(parallel=LIGHT_PARALLEL, fastmath=True)
    def verlet(n, dt, euler, pos, vel, rho, ace, arho, xsph, kind, body, body_vel, vel_m1, rho_m1):
        dt2 = 2.0 * dt
        half_dt2 = 0.5 * dt * dt
        for i in numba.prange(n):
            k = kind[i]
            r = rho[i]
            rb = r if euler else rho_m1[i]
            rnew = rb + (dt if euler else dt2) * arho[i]
            rho_m1[i] = r
            if k == FLUID:
                ux = vel[0, i]
                uz = vel[1, i]
                ax = ace[0, i]
                az = ace[1, i]
                if euler:
                    nx = ux + dt * ax
                    nz = uz + dt * az
                else:
                    nx = vel_m1[0, i] + dt2 * ax
                    nz = vel_m1[1, i] + dt2 * az
                mx = ux
                mz = uz
                if xsph_on:
                    mx += eps * xsph[0, i]
                    mz += eps * xsph[1, i]
                pos[0, i] += dt * mx + half_dt2 * ax
                pos[1, i] += dt * mz + half_dt2 * az
                vel_m1[0, i] = ux
                vel_m1[1, i] = uz
                vel[0, i] = nx
                vel[1, i] = nz
                if three:
                    uw = vel[2, i]
                    aw = ace[2, i]
                    nw = uw + dt * aw if euler else vel_m1[2, i] + dt2 * aw
                    mw = uw
                    if xsph_on:
                        mw += eps * xsph[2, i]
                    pos[2, i] += dt * mw + half_dt2 * aw
                    vel_m1[2, i] = uw
                    vel[2, i] = nw
                rho[i] = rnew
            elif k >= INLET:
                rho_m1[i] = r
                pos[0, i] += dt * vel[0, i]
                pos[1, i] += dt * vel[1, i]
                if three:
                    pos[2, i] += dt * vel[2, i]
            else:
                rho[i] = max(rnew, rho_floor)
                if k == MOVING:
                    b = body[i]
                    vel[0, i] = body_vel[b, 0]
                    vel[zr, i] = body_vel[b, 1]
                    pos[0, i] += dt * body_vel[b, 0]
                    pos[zr, i] += dt * body_vel[b, 1]
                    if three:
                        vel[1, i] = 0.0

    return verlet
