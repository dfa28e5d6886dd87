"""The particle-interaction gather loop, built from the configuration's terms.

`make_interactions(config, grid)` returns one njit function that, for every particle i
(prange, no atomics), walks the contiguous neighbour rows of the cell list and sums

* fluid i:  acceleration (pressure + viscosity [+ SPS]), continuity [+ diffusion],
            [grad v for SPS], [XSPH sum], and the viscous time-step bound;
* wall i (DBC, Crespo et al. 2007): only the continuity sum over fluid neighbours, so
  the wall particle's density (hence pressure) rises as fluid approaches;
* wall i (Adami et al. 2012): nothing -- its state comes from sph.walls before the loop;
  with no-slip the viscous terms (and the SPS velocity gradient, and XSPH) of fluid i
  use the wall's extrapolated velocity v_j + wall_dv_j, the continuity and the time-step
  bound its body velocity v_j (Adami et al. 2012, sec. 2.3).

With a wall function (``config.wall_function``, sph.wall_function) fluid i also gathers
G_i = sum_wall V_j grad_i W_ij and its nearest wall particle; the walls' laminar pair term
is then left out and the law of the wall's shear -2 u*^2 |G_i| t_i added instead.

Open-boundary buffer particles (kinds inlet/outlet) count as fluid neighbours; the
integrator ignores the sums computed for them. A uniform body force ``body_force_x``
(channel flows) is added beside gravity.

Terms that are off are compile-time constants False: numba prunes their branches, so a
scene without SPS or XSPH compiles and runs none of their code (tests check this).

The inner loop is branch-free (pair kinds are 0/1 factors; out-of-range pairs have zero
kernel weight) with unsigned neighbour indices, one sqrt and one division per pair
(DESIGN.md performance notes). The time-step bound max_j |h vr / (r2 + eta2)| of
eq. 3.44 is replaced by the L4 norm (sum_j mu_ij^4)^(1/4) >= max_j |mu_ij|: it can only
shorten the step and, unlike a running max, it vectorises.

With ``config.dim == 3`` the loop is `sph.interactions3d`'s (positions (x, y, z)).
"""
from __future__ import annotations

from functools import lru_cache

import numba
import numpy as np

from sph.config import SolverConfig, Wall
from sph.continuity import continuity_pair, make_density_diffusion
from sph.jit import njit
from sph.kernels import make_kernel
from sph.momentum import make_viscosity, pressure_pair
from sph.neighbours import Grid, make_row_walk
from sph.sps import sps_force_pair
from sph.wall_function import make_wall_shear, wall_pair_weights
from sph.xsph import xsph_pair

FLUID = 0


@lru_cache(maxsize=None)
def make_interactions(config: SolverConfig, grid: Grid):
    if config.dim == 3:  # the same physics with a y component (a separate loop: 2D stays as is)
        from sph.interactions3d import make_interactions3d  # noqa: PLC0415

        return make_interactions3d(config, grid)
    w_kernel, fac_kernel = make_kernel(config.kernel, config.dim, config.h)
    viscosity = make_viscosity(config)
    diffusion = make_density_diffusion(config)
    sps_on = config.sps
    grad_on = config.density_gradient  # Antuono's diffusion: the linear part removed
    xsph_on = config.xsph_eps > 0.0
    h = config.h
    eta2 = 0.01 * h * h
    g = config.gravity
    gx = config.body_force_x
    dbc = config.wall is Wall.DBC
    no_slip = (not dbc) and config.no_slip  # Adami: the viscous terms see 2 v_b - v~ at walls
    wf_on = config.wall_shear  # the law of the wall instead of the walls' laminar term
    wall_shear = make_wall_shear()
    nu = config.nu
    half_dp = 0.5 * config.dp
    ncx = grid.shape[0]
    n_rows, neighbour_row = make_row_walk(grid)

    @njit(parallel=True, fastmath=True, boundscheck=False)
    def interactions(
        n, pos, vel, mass, rho, p_rho2, cs, inv_rho, fluid, cell, start,
        ace, arho, visc_bound, tau, grad_v, xsph, wall_dv, grad_rho,
    ):
        x = pos[0]
        z = pos[1]
        vx = vel[0]
        vz = vel[1]
        for i in numba.prange(n):
            c = cell[i]
            ix = c % ncx
            xi = x[i]
            zi = z[i]
            vxi = vx[i]
            vzi = vz[i]
            rhoi = rho[i]
            if fluid[i] == 0.0:
                # DBC wall particle: continuity with fluid neighbours only
                dr = 0.0
                for row in range(n_rows if dbc else 0):
                    lo, hi, sh = neighbour_row(start, c, ix, row)
                    for jj in range(lo, hi):
                        j = np.uint64(jj)
                        dx = xi - (x[j] + sh)
                        dz = zi - z[j]
                        r2 = dx * dx + dz * dz
                        f = fac_kernel(r2)
                        vr = (vxi - vx[j]) * dx + (vzi - vz[j]) * dz
                        dr += continuity_pair(mass[j], f, vr) * fluid[j]
                arho[i] = dr
                ace[0, i] = 0.0
                ace[1, i] = 0.0
                visc_bound[i] = 0.0
                continue
            pri = p_rho2[i]
            ci = cs[i]
            ax = 0.0
            az = 0.0
            dr = 0.0
            mu4 = 0.0
            gxx = 0.0
            gxz = 0.0
            gzx = 0.0
            gzz = 0.0
            sx = 0.0
            sz = 0.0
            txi = 0.0
            tmi = 0.0
            tzi = 0.0
            gxi = 0.0
            gzi = 0.0
            gwx = 0.0
            gwz = 0.0
            r16 = 0.0
            uwx = 0.0
            uwz = 0.0
            wsum = 0.0
            if grad_on:
                gxi = grad_rho[0, i]
                gzi = grad_rho[1, i]
            if sps_on:
                txi = tau[0, i]
                tmi = tau[1, i]
                tzi = tau[2, i]
            for row in range(n_rows):
                lo, hi, sh = neighbour_row(start, c, ix, row)
                for jj in range(lo, hi):
                    j = np.uint64(jj)
                    dx = xi - (x[j] + sh)
                    dz = zi - z[j]
                    r2 = dx * dx + dz * dz
                    f = fac_kernel(r2)
                    dvx = vxi - vx[j]
                    dvz = vzi - vz[j]
                    vr = dvx * dx + dvz * dz
                    if no_slip:  # wall_dv is 0 for fluid j
                        dvx = dvx - wall_dv[0, j]
                        dvz = dvz - wall_dv[1, j]
                        vr_v = dvx * dx + dvz * dz
                    else:
                        vr_v = vr
                    rhoj = rho[j]
                    mj = mass[j]
                    rho_sum = rhoi + rhoj
                    r2eta = r2 + eta2
                    inv = 1.0 / (r2eta * rho_sum)
                    px, pz = pressure_pair(mj, f, dx, dz, pri + p_rho2[j])
                    qx, qz = viscosity(mj, f, dx, dz, r2, dvx, dvz, vr_v, ci + cs[j], inv)
                    fj = fluid[j]
                    if wf_on:  # the wall's shear comes from the law of the wall (below)
                        qx *= fj
                        qz *= fj
                        wv, q16 = wall_pair_weights(fj, mj, inv_rho[j], f, rho_sum, inv)
                        r16 += q16  # the nearest wall particle's distance, as a norm
                        wsum += wv  # G and the walls' velocity near i
                        gwx += wv * dx
                        gwz += wv * dz
                        uwx += wv * vx[j]
                        uwz += wv * vz[j]
                    ax += px + qx
                    az += pz + qz
                    lin = 0.0
                    if grad_on:
                        lin = -0.5 * ((gxi + grad_rho[0, j]) * dx + (gzi + grad_rho[1, j]) * dz)
                    dr += continuity_pair(mj, f, vr) + diffusion(
                        mj, f, r2, dz, rhoi, rhoj, inv_rho[j], rho_sum, inv, fj, lin
                    )
                    mu = h * vr * rho_sum * inv
                    mu2 = mu * mu
                    mu4 += mu2 * mu2
                    if sps_on:
                        tx, tz = sps_force_pair(
                            mj, f, dx, dz, txi + tau[0, j], tmi + tau[1, j], tzi + tau[2, j]
                        )
                        ax += tx
                        az += tz
                        vj = mj * inv_rho[j] * f * fj  # fluid neighbours only (see sph.sps)
                        gxx -= vj * dvx * dx
                        gxz -= vj * dvx * dz
                        gzx -= vj * dvz * dx
                        gzz -= vj * dvz * dz
                    if xsph_on:
                        wx, wz = xsph_pair(mj, w_kernel(r2), dvx, dvz, r2eta, inv, fj)
                        sx += wx
                        sz += wz
            if wf_on and wsum != 0.0:
                # (sum_wall (r2 + eta2)^-8)^(-1/8) - eta2 <= the nearest wall particle's r2,
                # as the time step's L4 norm: it vectorises where a running min does not
                r2w = r16 ** -0.125 - eta2
                wx, _, wz = wall_shear(gwx, 0.0, gwz, vxi - uwx / wsum, 0.0, vzi - uwz / wsum,
                                       r2w, half_dp, nu)
                ax += wx
                az += wz
            ace[0, i] = ax + gx
            ace[1, i] = az - g
            arho[i] = dr
            visc_bound[i] = mu4**0.25
            if sps_on:
                grad_v[0, i] = gxx
                grad_v[1, i] = gxz
                grad_v[2, i] = gzx
                grad_v[3, i] = gzz
            if xsph_on:
                xsph[0, i] = sx
                xsph[1, i] = sz

    return interactions
