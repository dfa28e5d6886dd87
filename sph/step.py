"""The time step, built from the configuration's needs, and the loop that advances it.

`make_step(config, grid)` composes the stage functions of the physics modules into one
njit `advance` that runs steps until a stop time, with no Python in between:

    neighbour update   assign cells, counting sort, reorder carried arrays by cell
    [outlet state]     outlet buffer velocity/density from the fluid (open boundaries)
    interactions       eos [-> Adami wall state -> eos] [-> density gradient] -> gather loop
                       (-> SPS stress)
    time step          dt = Ct min(dt_f, dt_cv)
    [flow count]       particles through the flow sections (after the corrector)
    body motion        prescribed gate velocity for this step
    update             symplectic predictor, eos, interactions, corrector  |  Verlet
    filter             Shepard every N steps (only when asked for)
    [open pass]        [absorbing layer ahead of held outlets,] inlet/outlet conversions,
                       buffer recycling, removal

Each optional stage is a closure constant: a configuration without SPS, XSPH, Shepard or
Verlet never references (hence never compiles) their functions. `StepPlan.stages` names
what was built, so tests can check that nothing unasked-for is there.
"""
from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass
from functools import lru_cache

import numba

from sph.boundaries import body_velocities
from sph.config import Integrator, LIGHT_PARALLEL, SolverConfig, Wall
from sph.eos import make_eos
from sph.filters import make_shepard
from sph.flow_count import make_flow_count
from sph.integrators import make_symplectic, make_verlet
from sph.density_gradient import make_density_gradient
from sph.interactions import make_interactions
from sph.jit import njit
from sph.neighbours import Grid, make_neighbour_functions
from sph.open_boundaries import make_open_boundaries
from sph.sps import make_sps_stress, sps_rows
from sph.timestep import make_time_step
from sph.walls import make_adami_walls

#: Iterations per chunk of the threaded neighbour loops, handed to the threads as they
#: come free (numba.set_parallel_chunksize: dynamic scheduling) instead of one equal
#: share each. A worker that sleeps between loops (passive waiting, sph/__init__.py) wakes
#: late; with equal shares the main thread then waits for it, with chunks it works on.
#: The ci jump / spillway, 0.8 s, two threads, light passes serial: 22.4 / 23.6 s of
#: stepping with equal shares, 17.2 / 19.3 s with chunks of 256, 15.9 / 19.8 s with 1024,
#: against 24.9 / 31.3 s on one thread (2026-12-15, quiet 2-core VM).
PARALLEL_CHUNK = 512
OK = 0
DT_COLLAPSE = 1
ARRAYS_FULL = 2  # open boundaries need room for new particles: grow the arrays and call again


@contextmanager
def dynamic_chunks(size: int = PARALLEL_CHUNK):
    """Within the block, threaded loops started from this thread take `size` iterations
    at a time (see PARALLEL_CHUNK); the previous setting is restored after."""
    old = numba.set_parallel_chunksize(size)
    try:
        yield
    finally:
        numba.set_parallel_chunksize(old)


@dataclass(frozen=True)
class StepPlan:
    advance: object  # the njit loop
    refresh: object  # njit: neighbour sort + eos at the current positions, no step
    stages: tuple[str, ...]  # names of the stages compiled into it


# The argument order of `advance` after (t, t_stop, max_steps, dt_floor, step0, n):
ARRAY_ARGS = (
    "pos", "vel", "rho", "mass", "kind", "body", "fluid", "press", "p_rho2", "cs",
    "inv_rho", "ace", "arho", "visc_bound", "cell", "order", "start", "scratch_rows",
    "scratch_f8", "scratch_i8", "scratch_i16", "pos0", "vel0", "rho0", "vel_m1", "rho_m1",
    "tau", "grad_v", "xsph", "rho_filtered", "inlets", "outlets", "ob_count", "ob_budget",
    "wall_dv", "sections", "section_volume", "grad_rho",
)


@lru_cache(maxsize=None)
def make_step(config: SolverConfig, grid: Grid) -> StepPlan:
    assign_cells, counting_sort, _ = make_neighbour_functions(grid)
    eos = make_eos(config)
    interactions = make_interactions(config, grid)
    time_step = make_time_step(config)
    ncells = grid.ncells
    symplectic = config.integrator is Integrator.SYMPLECTIC
    sps_on = config.sps
    shepard_every = config.shepard_every
    shepard_on = shepard_every > 0
    euler_every = config.verlet_euler_every
    stages = ["neighbours", "eos", "interactions", "time_step", "bodies"]
    if symplectic:
        predictor, corrector = make_symplectic(config)
        verlet = None
        stages += ["symplectic"]
    else:
        verlet = make_verlet(config)
        predictor = corrector = None
        stages += ["verlet"]
    sps_stress = make_sps_stress(config) if sps_on else None
    if sps_on:
        stages.append("sps")
    if config.xsph_eps > 0.0:
        stages.append("xsph")
    shepard = make_shepard(config, grid) if shepard_on else None
    if shepard_on:
        stages.append("shepard")
    adami_on = config.wall is Wall.ADAMI
    adami = make_adami_walls(config, grid) if adami_on else None
    if adami_on:
        stages.append("adami_walls")
    if config.wall_shear:  # the law of the wall inside the interaction loops (sph.wall_function)
        stages.append("wall_function")
    open_on = config.open_boundaries
    outlet_state, open_pass = make_open_boundaries(config, grid) if open_on else (None, None)
    if open_on:
        stages.append("open_boundaries")
        if config.outlet_sponge > 0.0:
            stages.append("outlet_sponge")

    grad_on = config.density_gradient
    density_gradient = make_density_gradient(config, grid) if grad_on else None
    if grad_on:
        stages.append("density_gradient")

    count_on = config.count_sections > 0
    flow_count = make_flow_count(config) if count_on else None
    if count_on:
        stages.append("flow_count")

    dim = config.dim
    off_m1 = 2 * dim  # scratch_rows layout: pos | vel | [vel_m1] | [tau]
    off_tau = off_m1 + (0 if symplectic else dim)
    n_tau = sps_rows(dim)[0]  # tau/rho^2 components: 3 (2D), 6 (3D)
    off_ace = off_tau + (n_tau if sps_on else 0)
    carry_ace = config.carries_acceleration  # sph.walls reads the fluid's own acceleration

    @njit(parallel=LIGHT_PARALLEL, boundscheck=False)
    def permute(n, order, pos, vel, rho, mass, kind, body, fluid, vel_m1, rho_m1, tau,
                scratch_rows, scratch_f8, scratch_i8, scratch_i16, ace):
        """Apply the cell order to every carried array: one gather pass into the
        scratch arrays and one copy back (two parallel regions for all arrays)."""
        for i in numba.prange(n):
            j = order[i]
            for d in range(dim):
                scratch_rows[d, i] = pos[d, j]
                scratch_rows[dim + d, i] = vel[d, j]
            if not symplectic:
                for d in range(dim):
                    scratch_rows[off_m1 + d, i] = vel_m1[d, j]
                scratch_f8[3, i] = rho_m1[j]
            if sps_on:
                for d in range(n_tau):
                    scratch_rows[off_tau + d, i] = tau[d, j]
            if carry_ace:
                for d in range(dim):
                    scratch_rows[off_ace + d, i] = ace[d, j]
            scratch_f8[0, i] = rho[j]
            scratch_f8[1, i] = mass[j]
            scratch_f8[2, i] = fluid[j]
            scratch_i8[i] = kind[j]
            scratch_i16[i] = body[j]
        for i in numba.prange(n):
            for d in range(dim):
                pos[d, i] = scratch_rows[d, i]
                vel[d, i] = scratch_rows[dim + d, i]
            if not symplectic:
                for d in range(dim):
                    vel_m1[d, i] = scratch_rows[off_m1 + d, i]
                rho_m1[i] = scratch_f8[3, i]
            if sps_on:
                for d in range(n_tau):
                    tau[d, i] = scratch_rows[off_tau + d, i]
            if carry_ace:
                for d in range(dim):
                    ace[d, i] = scratch_rows[off_ace + d, i]
            rho[i] = scratch_f8[0, i]
            mass[i] = scratch_f8[1, i]
            fluid[i] = scratch_f8[2, i]
            kind[i] = scratch_i8[i]
            body[i] = scratch_i16[i]

    @njit
    def reorder(n, pos, vel, rho, mass, kind, body, fluid, cell, order, start,
                scratch_rows, scratch_f8, scratch_i8, scratch_i16, vel_m1, rho_m1, tau, ace):
        assign_cells(n, pos, cell)
        counting_sort(n, cell, start, order)
        permute(n, order, pos, vel, rho, mass, kind, body, fluid, vel_m1, rho_m1, tau,
                scratch_rows, scratch_f8, scratch_i8, scratch_i16, ace)
        n_active = start[ncells]
        assign_cells(n_active, pos, cell)
        return n_active

    @njit
    def forces(n, pos, vel, mass, rho, press, p_rho2, cs, inv_rho, fluid, cell, start,
               ace, arho, visc_bound, tau, grad_v, xsph, kind, body, body_vel_now, wall_dv,
               grad_rho):
        eos(n, rho, press, p_rho2, cs, inv_rho)
        if adami_on:
            adami(n, pos, vel, rho, press, fluid, kind, body, body_vel_now, cell, start, wall_dv, ace)
            eos(n, rho, press, p_rho2, cs, inv_rho)
        if grad_on:
            density_gradient(n, pos, mass, rho, inv_rho, fluid, cell, start, grad_rho)
        interactions(n, pos, vel, mass, rho, p_rho2, cs, inv_rho, fluid, cell, start,
                     ace, arho, visc_bound, tau, grad_v, xsph, wall_dv, grad_rho)
        if sps_on:
            sps_stress(n, grad_v, inv_rho, fluid, tau)

    @njit
    def advance(t, t_stop, max_steps, dt_floor, step0, n,
                pos, vel, rho, mass, kind, body, fluid, press, p_rho2, cs,
                inv_rho, ace, arho, visc_bound, cell, order, start, scratch_rows,
                scratch_f8, scratch_i8, scratch_i16, pos0, vel0, rho0, vel_m1, rho_m1,
                tau, grad_v, xsph, rho_filtered, inlets, outlets, ob_count, ob_budget, wall_dv,
                sections, section_volume, grad_rho, body_velocity, body_travel, body_moved,
                body_vel_now):
        steps = 0
        status = OK
        dt_min = 1.0e300  # smallest stability step of this call (before any shortening to t_stop)
        while t < t_stop and steps < max_steps:
            n = reorder(n, pos, vel, rho, mass, kind, body, fluid, cell, order, start,
                        scratch_rows, scratch_f8, scratch_i8, scratch_i16, vel_m1, rho_m1, tau, ace)
            if open_on:
                outlet_state(n, pos, vel, rho, kind, cell, start, outlets)
            forces(n, pos, vel, mass, rho, press, p_rho2, cs, inv_rho, fluid, cell, start,
                   ace, arho, visc_bound, tau, grad_v, xsph, kind, body, body_vel_now, wall_dv,
                   grad_rho)
            dt_cfl = time_step(n, ace, cs, visc_bound, fluid)
            if not dt_cfl >= dt_floor:  # also catches NaN
                status = DT_COLLAPSE
                break
            dt = dt_cfl
            dt_min = min(dt_min, dt_cfl)
            if t + dt > t_stop:
                dt = t_stop - t
            body_velocities(body_velocity, body_travel, body_moved, dt, body_vel_now)
            if symplectic:
                predictor(n, dt, pos, vel, rho, ace, arho, xsph, kind, body, body_vel_now,
                          pos0, vel0, rho0)
                forces(n, pos, vel, mass, rho, press, p_rho2, cs, inv_rho, fluid, cell,
                       start, ace, arho, visc_bound, tau, grad_v, xsph, kind, body, body_vel_now,
                       wall_dv, grad_rho)
                corrector(n, dt, pos, vel, rho, ace, arho, xsph, kind, body, body_vel_now,
                          pos0, vel0, rho0)
                if count_on:
                    flow_count(n, pos0, pos, kind, mass, sections, section_volume)
            else:
                k = step0 + steps
                euler = k == 0 or (k + 1) % euler_every == 0
                verlet(n, dt, euler, pos, vel, rho, ace, arho, xsph, kind, body,
                       body_vel_now, vel_m1, rho_m1)
            t += dt
            steps += 1
            if shepard_on:
                if (step0 + steps) % shepard_every == 0:
                    eos(n, rho, press, p_rho2, cs, inv_rho)
                    shepard(n, pos, mass, rho, inv_rho, fluid, cell, start, rho_filtered)
            if open_on:
                n, full = open_pass(n, pos, vel, rho, mass, kind, body, fluid, vel_m1, rho_m1,
                                    tau, inlets, outlets, ob_count, ob_budget, dt)
                if full:
                    status = ARRAYS_FULL
                    break
        return t, steps, n, status, dt_min

    @njit
    def refresh(n, pos, vel, rho, mass, kind, body, fluid, press, p_rho2, cs,
                inv_rho, ace, arho, visc_bound, cell, order, start, scratch_rows,
                scratch_f8, scratch_i8, scratch_i16, pos0, vel0, rho0, vel_m1, rho_m1,
                tau, grad_v, xsph, rho_filtered, inlets, outlets, ob_count, ob_budget, wall_dv,
                sections, section_volume, grad_rho):
        n = reorder(n, pos, vel, rho, mass, kind, body, fluid, cell, order, start,
                    scratch_rows, scratch_f8, scratch_i8, scratch_i16, vel_m1, rho_m1, tau, ace)
        eos(n, rho, press, p_rho2, cs, inv_rho)  # walls keep the state of the last step's forces
        return n

    return StepPlan(advance=advance, refresh=refresh, stages=tuple(stages))
