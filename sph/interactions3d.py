"""The 3D particle-interaction gather loop: `sph.interactions` with a y component.

Same physics, same pair terms, same branch-free structure as the 2D loop (see its
docstring for the terms and references); positions, velocities and accelerations are
rows (x, y, z), so z (gravity, the Fourtakas hydrostatic density difference) is row 2.
The neighbour walk is the 9 cell rows of `sph.neighbours.make_row_walk` on a 3D grid.

Per pair, with dx, dy, dz = x_i - x_j and v_ij = v_i - v_j:
  pressure   -m_j (P_i/rho_i^2 + P_j/rho_j^2) F (dx, dy, dz)       (thesis 3.23)
  viscosity  artificial (3.24-3.25) or laminar (3.27), `sph.momentum`'s 3D twins
  SPS        m_j (tau_i/rho_i^2 + tau_j/rho_j^2) . F (dx, dy, dz)  (3.28, six components)
  continuity m_j v_ij . F (dx, dy, dz) + density diffusion (Molteni / Fourtakas)
  XSPH       m_j / rho_ij v_ji W_ij                                 (3.34)
and the velocity gradient for SPS, grad v_i = -sum_j V_j v_ij (x) grad_i W_ij (9 terms);
with a wall function (sph.wall_function) the law of the wall's shear instead of the walls'
laminar pair term, as in 2D.
"""
from __future__ import annotations

import numba
import numpy as np

from sph.config import SolverConfig, Wall
from sph.continuity import continuity_pair, make_density_diffusion
from sph.jit import njit
from sph.kernels import make_kernel
from sph.momentum import make_viscosity, pressure_pair3
from sph.neighbours import Grid, make_row_walk
from sph.sps import sps_force_pair3
from sph.wall_function import make_wall_shear, wall_pair_weights
from sph.xsph import xsph_pair3


def make_interactions3d(config: SolverConfig, grid: Grid):
    """njit interactions(...) with the signature of `sph.interactions.make_interactions`."""
    if config.dim != 3 or grid.dim != 3:
        raise ValueError(f"dim={config.dim!r} is not allowed here: the 3D loop needs dim=3")
    w_kernel, fac_kernel = make_kernel(config.kernel, 3, config.h)
    viscosity = make_viscosity(config, 3)
    diffusion = make_density_diffusion(config)
    sps_on = config.sps
    grad_on = config.density_gradient  # Antuono's diffusion: the linear part removed
    xsph_on = config.xsph_eps > 0.0
    h = config.h
    eta2 = 0.01 * h * h
    g = config.gravity
    gx = config.body_force_x
    dbc = config.wall is Wall.DBC
    no_slip = (not dbc) and config.no_slip
    wf_on = config.wall_shear  # the law of the wall instead of the walls' laminar term
    wall_shear = make_wall_shear()
    nu = config.nu
    half_dp = 0.5 * config.dp
    ncx = grid.shape[0]
    n_rows, neighbour_row = make_row_walk(grid)

    @njit(parallel=True, fastmath=True, boundscheck=False)
    def interactions3d(
        n, pos, vel, mass, rho, p_rho2, cs, inv_rho, fluid, cell, start,
        ace, arho, visc_bound, tau, grad_v, xsph, wall_dv, grad_rho,
    ):
        x = pos[0]
        y = pos[1]
        z = pos[2]
        vx = vel[0]
        vy = vel[1]
        vz = vel[2]
        for i in numba.prange(n):
            c = cell[i]
            ix = c % ncx
            xi = x[i]
            yi = y[i]
            zi = z[i]
            vxi = vx[i]
            vyi = vy[i]
            vzi = vz[i]
            rhoi = rho[i]
            if fluid[i] == 0.0:
                dr = 0.0
                for row in range(n_rows if dbc else 0):
                    lo, hi, sh = neighbour_row(start, c, ix, row)
                    for jj in range(lo, hi):
                        j = np.uint64(jj)
                        dx = xi - (x[j] + sh)
                        dy = yi - y[j]
                        dz = zi - z[j]
                        f = fac_kernel(dx * dx + dy * dy + dz * dz)
                        vr = (vxi - vx[j]) * dx + (vyi - vy[j]) * dy + (vzi - vz[j]) * dz
                        dr += continuity_pair(mass[j], f, vr) * fluid[j]
                arho[i] = dr
                ace[0, i] = 0.0
                ace[1, i] = 0.0
                ace[2, i] = 0.0
                visc_bound[i] = 0.0
                continue
            pri = p_rho2[i]
            ci = cs[i]
            ax = 0.0
            ay = 0.0
            az = 0.0
            dr = 0.0
            mu4 = 0.0
            g00 = 0.0
            g01 = 0.0
            g02 = 0.0
            g10 = 0.0
            g11 = 0.0
            g12 = 0.0
            g20 = 0.0
            g21 = 0.0
            g22 = 0.0
            sx = 0.0
            sy = 0.0
            sz = 0.0
            t0 = 0.0
            t1 = 0.0
            t2 = 0.0
            t3 = 0.0
            t4 = 0.0
            t5 = 0.0
            gxi = 0.0
            gyi = 0.0
            gzi = 0.0
            gwx = 0.0
            gwy = 0.0
            gwz = 0.0
            r16 = 0.0
            uwx = 0.0
            uwy = 0.0
            uwz = 0.0
            wsum = 0.0
            if grad_on:
                gxi = grad_rho[0, i]
                gyi = grad_rho[1, i]
                gzi = grad_rho[2, i]
            if sps_on:
                t0 = tau[0, i]
                t1 = tau[1, i]
                t2 = tau[2, i]
                t3 = tau[3, i]
                t4 = tau[4, i]
                t5 = tau[5, i]
            for row in range(n_rows):
                lo, hi, sh = neighbour_row(start, c, ix, row)
                for jj in range(lo, hi):
                    j = np.uint64(jj)
                    dx = xi - (x[j] + sh)
                    dy = yi - y[j]
                    dz = zi - z[j]
                    r2 = dx * dx + dy * dy + dz * dz
                    f = fac_kernel(r2)
                    dvx = vxi - vx[j]
                    dvy = vyi - vy[j]
                    dvz = vzi - vz[j]
                    vr = dvx * dx + dvy * dy + dvz * dz
                    if no_slip:  # wall_dv is 0 for fluid j
                        dvx = dvx - wall_dv[0, j]
                        dvy = dvy - wall_dv[1, j]
                        dvz = dvz - wall_dv[2, j]
                        vr_v = dvx * dx + dvy * dy + dvz * dz
                    else:
                        vr_v = vr
                    rhoj = rho[j]
                    mj = mass[j]
                    rho_sum = rhoi + rhoj
                    r2eta = r2 + eta2
                    inv = 1.0 / (r2eta * rho_sum)
                    px, py, pz = pressure_pair3(mj, f, dx, dy, dz, pri + p_rho2[j])
                    qx, qy, qz = viscosity(mj, f, dx, dy, dz, r2, dvx, dvy, dvz, vr_v, ci + cs[j], inv)
                    fj = fluid[j]
                    if wf_on:  # the wall's shear comes from the law of the wall (below)
                        qx *= fj
                        qy *= fj
                        qz *= fj
                        wv, q16 = wall_pair_weights(fj, mj, inv_rho[j], f, rho_sum, inv)
                        r16 += q16  # the nearest wall particle's distance, as a norm
                        wsum += wv  # G and the walls' velocity near i
                        gwx += wv * dx
                        gwy += wv * dy
                        gwz += wv * dz
                        uwx += wv * vx[j]
                        uwy += wv * vy[j]
                        uwz += wv * vz[j]
                    ax += px + qx
                    ay += py + qy
                    az += pz + qz
                    lin = 0.0
                    if grad_on:
                        lin = -0.5 * ((gxi + grad_rho[0, j]) * dx + (gyi + grad_rho[1, j]) * dy
                                      + (gzi + grad_rho[2, j]) * dz)
                    dr += continuity_pair(mj, f, vr) + diffusion(
                        mj, f, r2, dz, rhoi, rhoj, inv_rho[j], rho_sum, inv, fj, lin
                    )
                    mu = h * vr * rho_sum * inv
                    mu2 = mu * mu
                    mu4 += mu2 * mu2
                    if sps_on:
                        tx, ty, tz = sps_force_pair3(
                            mj, f, dx, dy, dz, t0 + tau[0, j], t1 + tau[1, j], t2 + tau[2, j],
                            t3 + tau[3, j], t4 + tau[4, j], t5 + tau[5, j],
                        )
                        ax += tx
                        ay += ty
                        az += tz
                        vj = mj * inv_rho[j] * f * fj  # fluid neighbours only (see sph.sps)
                        g00 -= vj * dvx * dx
                        g01 -= vj * dvx * dy
                        g02 -= vj * dvx * dz
                        g10 -= vj * dvy * dx
                        g11 -= vj * dvy * dy
                        g12 -= vj * dvy * dz
                        g20 -= vj * dvz * dx
                        g21 -= vj * dvz * dy
                        g22 -= vj * dvz * dz
                    if xsph_on:
                        wx, wy, wz = xsph_pair3(mj, w_kernel(r2), dvx, dvy, dvz, r2eta, inv, fj)
                        sx += wx
                        sy += wy
                        sz += wz
            if wf_on and wsum != 0.0:
                # (sum_wall (r2 + eta2)^-8)^(-1/8) - eta2 <= the nearest wall particle's r2,
                # as the time step's L4 norm: it vectorises where a running min does not
                r2w = r16 ** -0.125 - eta2
                fx, fy, fz = wall_shear(gwx, gwy, gwz, vxi - uwx / wsum, vyi - uwy / wsum,
                                        vzi - uwz / wsum, r2w, half_dp, nu)
                ax += fx
                ay += fy
                az += fz
            ace[0, i] = ax + gx
            ace[1, i] = ay
            ace[2, i] = az - g
            arho[i] = dr
            visc_bound[i] = mu4**0.25
            if sps_on:
                grad_v[0, i] = g00
                grad_v[1, i] = g01
                grad_v[2, i] = g02
                grad_v[3, i] = g10
                grad_v[4, i] = g11
                grad_v[5, i] = g12
                grad_v[6, i] = g20
                grad_v[7, i] = g21
                grad_v[8, i] = g22
            if xsph_on:
                xsph[0, i] = sx
                xsph[1, i] = sy
                xsph[2, i] = sz

    return interactions3d
