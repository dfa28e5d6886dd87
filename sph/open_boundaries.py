"""Inlet and outlet buffer zones (Federico et al. 2012; Tafuni et al. 2018), 2D and 3D.

3D (rows x, y, z): the segments are the x-z traces of planes across the slice's width;
buffers are the 2D lattice bands repeated on every y row (sph.run extrudes them), a
recycled buffer particle keeps its y, outlet particles take the y velocity from the
fluid too, and the level lines' kernel columns (the planar marginal of the 3D kernel)
are divided by the width, so d is the width-averaged depth.

Inlet (a straight segment p0-p1 of an INLET boundary, unit normal n into the fluid,
tangent t, length L): buffer particles fill the band of `layers` lattice rows behind the
segment (the same lattice as the fluid, so spacing is continuous), each with the
prescribed velocity U n and the hydrostatic density of a free surface at z_s,

    rho = rho0 (1 + rho0 g max(z_s - z, 0) / B)^(1/gamma),     m = rho dp^2.

They move with that velocity and take no forces, but count as fluid neighbours (they
give the fluid near the inlet full kernel support and the prescribed state). A *level*
inlet (a reservoir held at z_s, e.g. the tank behind a gate or a spillway's reservoir)
prescribes the level, not the flow: every step its speed is the radiation condition
    U = max(<v . n> + sqrt(g / H) (H - d), 0)
with <v . n> and d the mean normal velocity and the depth of the fluid on a line one
kernel support downstream (kernel columns, d = sum_j m_j W1(|s_j - 2h|) / rho0 as the
depth gauges; see `level_speeds`), H = z_s - z_foot the held depth, so the
inflow follows the fluid and rises while the reservoir is below its level: the flow
rate is whatever the downstream control (gate, crest) passes at that level. (Following
the fluid alone let the Vattenfall reservoir drain from 0.316 to 0.230 m in 3 s.) A *flow*
inlet (a pump feeding a tank) prescribes the flow and lets the level free: its speed is
the given U = q / L over the submerged segment, and the band's hydrostatic density
follows the tank's level, z_s = z_foot + d (relaxed over 4 sqrt(H / g)), d the depth on
the same measuring line (which here runs up to twice the segment's length above its
foot, so a level that rises above the segment's top is still measured): the reservoir
then fills or drains as L_tank dH/dt = q - Q_gate(H) until the gate passes q. When one
crosses the segment, (x - p0) . n >= 0, it becomes fluid, and a new buffer particle is
placed one band depth upstream, x - layers dp n, with the same state: the inflow is
U n over the segment, mass flux rho U L per unit width.

Outlet (segment q0-q1 of an OUTLET boundary, unit normal m out of the fluid), two kinds:

* free outflow (no level: a weir's or a spillway's end): a fluid particle that crosses
  the segment, (x - q0) . m > 0, becomes an outlet particle; outlet particles take the
  velocity and density interpolated (Shepard) from their fluid neighbours -- zero
  gradient across the outlet -- move with that velocity and are removed once a band
  depth (layers dp) past the segment;
* a held tailwater level z_out (as DualSPHysics's fixed-zsurf outlets): the band behind
  the segment is kept filled with outlet buffer particles on the lattice up to z_out,
  with the hydrostatic density of that level, so the fluid sees a full tailwater column
  however the flow arrives. They all move out at the velocity of a radiation condition
  (Flather 1976) anchored on the level,
      u_out = max(u_ext + sqrt(g / H) (d - H), 0),
  u_f and d the mean normal velocity and the depth of the fluid on the line one kernel
  support upstream (kernel columns, as for a level inlet), u_ext the slow mean of u_f
  or q / H where the flow is known (`level_speeds`), H the held
  depth over the segment's foot (with Adami walls the bed continues under the column,
  `sph.open_boundary_specs.buffer_floor`): the column moves with the fluid (no wall for a surge to
  slam into), faster while the tailwater is above its level and slower below it, so in
  a steady state d = H. A column faster than the water stretches it (through the
  continuity equation a speed jump dU at the segment is a tension of order rho0 c0 dU):
  under a flow far below the one the level was set for (DBC's throttled gate, half of q)
  the water beside the column clumps after 2.5 s (the tensile instability; measured
  2026-12-23). The two cures tried, each on the ci runs of the jump (inflow, DBC tank)
  and the chute, held the tailwater worse: Flather's relation in pressure form (the
  column moving at u_f with the hydrostatic pressure of z_out + sqrt(H / g) (u_f -
  u_ext)) drained the inflow jump's tailwater (Q_down +16 %, the toe +20 %) and moved
  the chute's jump 0.16 m downstream; the column never faster than u_f, the rest of the
  pull as a lowered pressure level, drowned the chute's jump. Both ran DBC's tank
  stable to 3 s. Column particles re-enter the band one band depth back when
  they leave it; fluid that crosses the segment is removed. (A column at a prescribed
  u_out = q / H held the jump's tailwater too, but the spillway's first surge slammed
  into it: density deviation 13 % at the outlet's foot at 1.3 s. Measured on case 5: letting
  the arriving fluid become the outlet drained the tailwater from 0.187 to 0.158 m in
  3.5 s; a column moving with the fluid's own velocity drained it to 0.162 m, because
  the roller's WCSPH pressure runs a few hundred Pa above hydrostatic and pushes the
  column out.)

Absorbing layer (``config.outlet_sponge`` > 0): ahead of every held outlet, over a length
L = outlet_sponge H, the velocity component along the segment is damped each step, the
sponge layer of `geometry.sponge` (one definition for both solvers),
    v_t <- v_t exp(-beta r^2 dt),   r = 1 - s / L,   beta = SPONGE_RATE sqrt(g / H),
s the distance upstream of the segment (a held level is a node of the surface elevation
and reflects every wave that reaches it).

Storage: particles are appended after the active ones and removed by moving them out of
the grid (they sort past the active range at the next neighbour update). When the arrays
are full, the pass stops adding and reports it; the caller grows the arrays (amortised
doubling) between calls, so the full state is never copied per step.

Counters (``ob_count``, int64): 0 inlet -> fluid, 1 fluid -> outlet, 2 removed,
3 buffer particles created; ``ob_budget`` (float64): 0 mass in, 1 mass out, 2 energy in,
3 energy out. A particle that crosses an open boundary (inlet -> fluid, fluid -> outlet)
carries the energy flux of the section (Bernoulli; e.g. White, Fluid Mechanics, eq. 3.71)
    e = m ( |v|^2 / 2 + g z + p / rho ),   p = B [ (rho / rho0)^gamma - 1 ],
kinetic and potential energy plus the flow work p / rho per unit mass that the pressure
on the section does as the particle's volume m / rho goes through it (`sph.energy` books
E(t) - E(0) against energy in - energy out).
"""
from __future__ import annotations

import math
from functools import lru_cache

import numba
import numpy as np

from geometry.sponge import SPONGE_RATE
from sph.config import LIGHT_PARALLEL, SolverConfig
from sph.jit import njit
from sph.kernels import make_kernel
from sph.neighbours import Grid, make_row_walk
from sph.open_boundary_specs import (BAND, DEPTH, FAR, FLOW, FLUID, INLET, LENGTH, LEVEL_MODE,
                                    LEVEL_WAVE_TIMES, MEAN, MEAN_FIXED, NX, NZ, OUTLET, P0X,
                                    P0Z, RELAX_WAVE_TIMES, SPEED, SPEED_FILTER_CROSSINGS, SURFACE,
                                    TX, TZ)
from sph.probes import kernel_marginal_table, marginal_at
from sph.sps import sps_rows


@lru_cache(maxsize=None)
def make_open_boundaries(config: SolverConfig, grid: Grid):
    """(outlet_state, open_pass) njit functions for this configuration and grid.

    outlet_state(n, pos, vel, rho, kind, cell, start, outlets): Shepard velocity (and,
        without a level, density) of outlet particles from their fluid neighbours;
        hydrostatic density with a level. Run after the neighbour update.
    open_pass(n, pos, vel, rho, mass, kind, body, fluid, vel_m1, rho_m1, tau, inlets,
        outlets, ob_count, ob_budget, dt) -> (n, full): conversions, recycling and removal at
        the end of a step; `full` when the arrays had no room for a new buffer particle.
    """
    w_kernel, _ = make_kernel(config.kernel, config.dim, config.h)
    ncx = grid.shape[0]
    n_rows, neighbour_row = make_row_walk(grid)
    rho0 = config.rho0
    g_b = config.rho0 * config.gravity / config.tait_b
    inv_gamma = 1.0 / config.gamma
    tait_b, gamma, gravity = config.tait_b, config.gamma, config.gravity
    verlet = config.integrator.value == "verlet"
    sps_on = config.sps
    three = config.dim == 3  # rows (x, y, z): y is carried (the slice's lattice row)
    zr = config.dim - 1
    n_tau = sps_rows(config.dim)[0]
    # kernel columns sum over the slice's width in 3D: depth = column / (rho0 width)
    inv_width = 1.0 / config.width if three else 1.0

    @njit(parallel=LIGHT_PARALLEL, fastmath=True, boundscheck=False)
    def outlet_state(n, pos, vel, rho, kind, cell, start, outlets):
        x = pos[0]
        y = pos[1]  # z in 2D: read only in 3D
        z = pos[zr]
        for i in numba.prange(n):
            if kind[i] != OUTLET:
                continue
            c = cell[i]
            ix = c % ncx
            wsum = 0.0
            ux = 0.0
            uy = 0.0
            uz = 0.0
            rs = 0.0
            for row in range(n_rows):
                lo, hi, sh = neighbour_row(start, c, ix, row)
                for jj in range(lo, hi):
                    j = np.uint64(jj)
                    if kind[j] != FLUID:
                        continue
                    dx = x[i] - (x[j] + sh)
                    dz = z[i] - z[j]
                    r2 = dx * dx + dz * dz
                    if three:
                        dy = y[i] - y[j]
                        r2 += dy * dy
                    w = w_kernel(r2)
                    wsum += w
                    ux += vel[0, j] * w
                    uz += vel[zr, j] * w
                    if three:
                        uy += vel[1, j] * w
                    rs += rho[j] * w
            # the outlet this particle belongs to: the nearest segment line
            best = 0
            dbest = 1.0e300
            for k in range(outlets.shape[0]):
                d = abs((x[i] - outlets[k, P0X]) * outlets[k, NX] + (z[i] - outlets[k, P0Z]) * outlets[k, NZ])
                if d < dbest:
                    dbest = d
                    best = k
            if outlets[best, LEVEL_MODE] != 0.0:
                continue  # a held level: state set by open_pass and at creation
            if wsum > 0.0:
                vel[0, i] = ux / wsum
                vel[zr, i] = uz / wsum
                if three:
                    vel[1, i] = uy / wsum
                rho[i] = rs / wsum

    sqrt_g = math.sqrt(config.gravity)
    inv_rho0 = 1.0 / config.rho0

    table = kernel_marginal_table(config)
    inv_ds = (table.size - 1) / config.support
    support = config.support

    @njit
    def level_speeds(n, pos, vel, kind, mass, inlets, side, dt):
        """Level inlets (side 1) and held-tailwater outlets (side -1), Flather's (1976)
        radiation condition anchored on the held level:
            U = max(u_ext + sqrt(g / H) (H - d), 0) into an inlet,
            U = max(u_ext + sqrt(g / H) (d - H), 0) out of an outlet,
        H the held depth over the segment's foot, d the depth on the measuring line one
        band (one kernel support) inside the fluid, and u_ext (column MEAN) the *slow*
        mean of the fluid's normal velocity u_f on that line, relaxed every step,
            u_ext += dt / T (u_f - u_ext),     T = 40 sqrt(H / g) (5.5 s at d2 = 0.187 m),
        or u_ext = q / H held fixed where the flow is known (MEAN_FIXED: the jump's
        outlet when the inflow is prescribed -- the slow mean then chased the jump's own
        storage changes, and the case-5 tailwater settled 4 % under its level at 10 s):
        a long wave leaving through the boundary (u' = -+ sqrt(g / H) eta) then passes
        out (Flather), and in a steady state u_ext = u_f = U, so d = H. With the
        instantaneous u_f for u_ext the boundary moved at twice the wave's velocity and
        reflected it: the Vattenfall reservoir kept a +-7 mm seiche of 1.2 s. A flow inlet
        (mode FLOW) keeps its prescribed U; its level follows the measured one,
            z_s += dt / T_l (z_foot + d - z_s),     T_l = 4 sqrt(H / g),
        its line running from one segment length below the foot to two above it (a tank
        fed with q rises above the segment's top). Depth and flux on that line are
        kernel columns, d = sum_j m_j W1(|s_j - band|) / rho0 and
        q = sum_j m_j (v_j . n) W1(|s_j - band|) / rho0 (s_j the distance from the
        segment, W1 the kernel's 1D marginal, as the depth gauges), u_f = q / d: a count
        of the particles in the band instead jumped by a whole lattice column as the
        flow passed (2.83 columns at 3 dp across d1), and the inlet speed of the
        Vattenfall reservoir swung between 0 and 0.34 m/s.

        The boundary's speed follows U through a first-order filter,
            U_b += dt / T_f (U - U_b),     T_f = 8 tau,     tau = band / sqrt(g H),
        tau the time a long wave takes from the segment to the measuring line
        (`SPEED_FILTER_CROSSINGS`). Set directly, U closes a loop of gain about one
        (Flather's impedance: a piston step dU raises the level at the line by
        H dU / sqrt(g H), which returns -dU) with a delay of order tau, which rings
        unless the fluid damps it: the Vattenfall reservoir at dp 5.4 and 4.9 mm (not at
        6.0 mm and above) rang at the inlet (the water next to the buffer at 0.05-0.13 m/s
        rms against 0.01, the buffer's speed 0.07-0.31 m/s within 0.1 s, the depth there
        +-1.5 cm) and the reservoir sagged 6 mm under its held level; with half of
        Flather's gain it stayed calm (0.011-0.015 m/s) but reflects a third of a long
        wave; with T_f = 2 tau the ringing came back after 2 s. T_f = 8 tau (70 ms there,
        150 ms at the jump's ci outlet) kept it calm (0.009-0.011 m/s) and still passes
        the reservoir's seiche (1.1 s: 93 % of Flather's response)."""
        nin = inlets.shape[0]
        flux = np.zeros(nin)
        column = np.zeros(nin)
        for i in range(n):
            if kind[i] != FLUID:
                continue
            for b in range(nin):
                mode = inlets[b, LEVEL_MODE]
                if mode == 0.0:
                    continue
                rx = pos[0, i] - inlets[b, P0X]
                rz = pos[zr, i] - inlets[b, P0Z]
                off = abs(side * (rx * inlets[b, NX] + rz * inlets[b, NZ]) - inlets[b, BAND])
                if off >= support:
                    continue
                along = rx * inlets[b, TX] + rz * inlets[b, TZ]
                # the line runs past the segment's ends, so water above a held level counts
                reach = inlets[b, BAND] + (inlets[b, LENGTH] if mode == FLOW else 0.0)
                if -reach <= along <= inlets[b, LENGTH] + reach:
                    w = mass[i] * marginal_at(table, off * inv_ds)
                    flux[b] += w * (vel[0, i] * inlets[b, NX] + vel[zr, i] * inlets[b, NZ])
                    column[b] += w
        for b in range(nin):
            if inlets[b, LEVEL_MODE] == 0.0:
                continue
            foot = min(inlets[b, P0Z], inlets[b, P0Z] + inlets[b, LENGTH] * inlets[b, TZ])
            held = max(inlets[b, SURFACE] - foot, 1.0e-12)
            if inlets[b, LEVEL_MODE] == FLOW:
                relax = min(dt * sqrt_g / (LEVEL_WAVE_TIMES * math.sqrt(held)), 1.0)
                inlets[b, SURFACE] += relax * (foot + column[b] * inv_rho0 * inv_width - inlets[b, SURFACE])
                continue
            if column[b] > 0.0 and inlets[b, MEAN_FIXED] == 0.0:
                relax = min(dt * sqrt_g / (RELAX_WAVE_TIMES * math.sqrt(held)), 1.0)
                inlets[b, MEAN] += relax * (flux[b] / column[b] - inlets[b, MEAN])
            depth = column[b] * inv_rho0 * inv_width
            u = max(inlets[b, MEAN] + side * sqrt_g / math.sqrt(held) * (held - depth), 0.0)
            follow = min(dt * sqrt_g * math.sqrt(held) / (SPEED_FILTER_CROSSINGS * inlets[b, BAND]), 1.0)
            inlets[b, SPEED] += follow * (u - inlets[b, SPEED])

    sponge_on = config.outlet_sponge > 0.0
    sponge_length = config.outlet_sponge
    zrow = config.dim - 1  # the vertical row of pos / vel (segments lie in the x-z plane)

    @njit(parallel=LIGHT_PARALLEL)
    def absorb(n, pos, vel, kind, outlets, dt):
        """The absorbing layer of the module docstring ahead of every held outlet."""
        for b in range(outlets.shape[0]):
            if outlets[b, LEVEL_MODE] != 1.0:
                continue
            foot = min(outlets[b, P0Z], outlets[b, P0Z] + outlets[b, LENGTH] * outlets[b, TZ])
            held = max(outlets[b, SURFACE] - foot, 1.0e-12)
            length = sponge_length * held
            beta = SPONGE_RATE * sqrt_g / math.sqrt(held)
            tx = outlets[b, TX]
            tz = outlets[b, TZ]
            for i in numba.prange(n):
                if kind[i] != FLUID:
                    continue
                rx = pos[0, i] - outlets[b, P0X]
                rz = pos[zrow, i] - outlets[b, P0Z]
                s = -(rx * outlets[b, NX] + rz * outlets[b, NZ])
                along = rx * tx + rz * tz
                if s <= 0.0 or s >= length or along < -length or along > outlets[b, LENGTH] + length:
                    continue
                r = 1.0 - s / length
                vt = (vel[0, i] * tx + vel[zrow, i] * tz) * (1.0 - math.exp(-beta * r * r * dt))
                vel[0, i] -= vt * tx
                vel[zrow, i] -= vt * tz

    @njit
    def crossing_energy(i, pos, vel, rho, mass):
        """m (|v|^2 / 2 + g z + p / rho) of particle i (the module docstring)."""
        v2 = vel[0, i] * vel[0, i] + vel[zr, i] * vel[zr, i]
        if three:
            v2 += vel[1, i] * vel[1, i]
        p = tait_b * ((rho[i] / rho0) ** gamma - 1.0)
        return mass[i] * (0.5 * v2 + gravity * pos[zr, i] + p / rho[i])

    @njit
    def open_pass(n, pos, vel, rho, mass, kind, body, fluid, vel_m1, rho_m1, tau,
                  inlets, outlets, ob_count, ob_budget, dt):
        if sponge_on:
            absorb(n, pos, vel, kind, outlets, dt)
        capacity = pos.shape[1]
        full = False
        m = n
        level_inlets = False
        for b in range(inlets.shape[0]):
            level_inlets = level_inlets or inlets[b, LEVEL_MODE] != 0.0
        if level_inlets:
            level_speeds(n, pos, vel, kind, mass, inlets, 1.0, dt)
        level_outlets = False
        for b in range(outlets.shape[0]):
            level_outlets = level_outlets or outlets[b, LEVEL_MODE] == 1.0
        if level_outlets:
            level_speeds(n, pos, vel, kind, mass, outlets, -1.0, dt)
        for i in range(n):
            k = kind[i]
            if k == INLET:
                for b in range(inlets.shape[0]):
                    rx = pos[0, i] - inlets[b, P0X]
                    rz = pos[zr, i] - inlets[b, P0Z]
                    along = rx * inlets[b, TX] + rz * inlets[b, TZ]
                    normal = rx * inlets[b, NX] + rz * inlets[b, NZ]
                    if along < -0.5 * inlets[b, LENGTH] or along > 1.5 * inlets[b, LENGTH]:
                        continue
                    if normal < -1.5 * inlets[b, DEPTH]:
                        continue  # another inlet's buffer
                    if inlets[b, LEVEL_MODE] != 0.0:
                        vel[0, i] = inlets[b, SPEED] * inlets[b, NX]
                        vel[zr, i] = inlets[b, SPEED] * inlets[b, NZ]
                    if inlets[b, LEVEL_MODE] == FLOW:  # the band's pressure under the tank's level
                        rho[i] = rho0 * (1.0 + g_b * max(inlets[b, SURFACE] - pos[zr, i], 0.0)) ** inv_gamma
                        if verlet:
                            rho_m1[i] = rho[i]
                    if normal < 0.0:
                        break
                    if m >= capacity:
                        full = True
                        break
                    # the new buffer particle one band depth upstream, same state
                    depth = inlets[b, DEPTH]
                    pos[0, m] = pos[0, i] - depth * inlets[b, NX]
                    pos[zr, m] = pos[zr, i] - depth * inlets[b, NZ]
                    vel[0, m] = vel[0, i]
                    vel[zr, m] = vel[zr, i]
                    if three:
                        pos[1, m] = pos[1, i]
                        vel[1, m] = 0.0
                    rho[m] = rho[i]
                    mass[m] = mass[i]
                    kind[m] = INLET
                    body[m] = -1
                    fluid[m] = 1.0
                    if verlet:
                        vel_m1[0, m] = vel[0, i]
                        vel_m1[zr, m] = vel[zr, i]
                        if three:
                            vel_m1[1, m] = 0.0
                        rho_m1[m] = rho[i]
                    if sps_on:
                        for d in range(n_tau):
                            tau[d, m] = 0.0
                    m += 1
                    kind[i] = FLUID
                    ob_count[0] += 1
                    ob_count[3] += 1
                    ob_budget[0] += mass[i]
                    ob_budget[2] += crossing_energy(i, pos, vel, rho, mass)
                    break
            elif k == FLUID or k == OUTLET:
                for b in range(outlets.shape[0]):
                    rx = pos[0, i] - outlets[b, P0X]
                    rz = pos[zr, i] - outlets[b, P0Z]
                    along = rx * outlets[b, TX] + rz * outlets[b, TZ]
                    normal = rx * outlets[b, NX] + rz * outlets[b, NZ]
                    if along < -outlets[b, DEPTH] or along > outlets[b, LENGTH] + outlets[b, DEPTH]:
                        continue
                    if normal < -1.5 * outlets[b, DEPTH]:
                        continue
                    held = outlets[b, LEVEL_MODE] != 0.0
                    if held and k == OUTLET:
                        vel[0, i] = outlets[b, SPEED] * outlets[b, NX]
                        vel[zr, i] = outlets[b, SPEED] * outlets[b, NZ]
                        if normal > outlets[b, DEPTH]:  # re-enter the band one depth back
                            pos[0, i] -= outlets[b, DEPTH] * outlets[b, NX]
                            pos[zr, i] -= outlets[b, DEPTH] * outlets[b, NZ]
                        break
                    if normal <= 0.0:
                        break
                    if k == FLUID:
                        kind[i] = OUTLET
                        ob_count[1] += 1
                        ob_budget[1] += mass[i]
                        ob_budget[3] += crossing_energy(i, pos, vel, rho, mass)
                    if held or normal > outlets[b, DEPTH]:
                        pos[0, i] = FAR
                        pos[zr, i] = FAR
                        if three:
                            pos[1, i] = FAR
                        ob_count[2] += 1
                    break
            if full:
                break
        return m, full

    return outlet_state, open_pass
