"""Run the SPH solver on a scene geometry: sample, compile, advance, probe, write.

`simulate(geometry, config, options)` is the solver's single entry point. It writes into
``options.out_dir``:

* ``config.json``         the resolved solver configuration and run options;
* ``probes.csv``          the probe series (`geometry.series` format; `.partial` while
                          running, rewritten atomically at the end);
* ``vtk/particles.pvd``   plus one ``particles_NNNNN.vtp`` per frame;
* ``vtk/last_good.vtp``   when the run goes unstable: the last state that passed the
                          health checks;
* ``monitors.csv``        energy, mass balance, bed pressure noise and the health values
                          at every output (`sph.energy.MonitorLog`);
* ``checkpoint.npz``      while a run is going, the state at the latest checkpoint
                          (`sph.checkpoint`; removed when the run ends); ``resume``
                          continues from it;

and returns `SphResult` (counts, timings, stability) for the caller's summary.
"""
from __future__ import annotations

import json
import math
import os
import resource
import sys
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from geometry.control import OUTLET_LEVEL, BoundaryControl, check_control
from geometry.model import BoundaryKind, RegionKind, SceneGeometry
from geometry.particles import (ParticleKind, domain_lattice, extrude, near, points_in_polygon,
                                sample_particles, side_walls)
from geometry.probes import FlowSection
from geometry.series import SeriesWriter, atomic_write, probe_to_dict
from sph.checkpoint import DEFAULT_INTERVAL_S, Checkpointer, fingerprint, lattice_hash
from sph.config import SolverConfig, Wall
from sph.diagnostics import HealthCheck
from sph.energy import EnergyMonitor, MonitorLog
from sph.flow_count import section_array
from sph.initial import hydrostatic_initial_density
from sph.neighbours import make_grid
from sph.output import FrameWriter, write_vtp
from sph.held_level import check_held_outlets, set_held_level
from sph.open_boundary_specs import (FAR, N_COLUMNS, Inlet, Outlet, buffer_floor, buffer_particles,
                                     flux_consistent_speeds, from_geometry, spec_arrays)
from sph.particles import allocate_state, grow_state
from sph.probes import ProbeSampler
from sph.step import ARRAY_ARGS, ARRAYS_FULL, DT_COLLAPSE, dynamic_chunks, make_step

DIVIDED_BY_ZERO = -1  # not a step status: `advance` raised ZeroDivisionError


WALL_LAYERS = 3  # DBC layers (Crespo et al. 2007): the wall is at least one support 2h deep


@dataclass(frozen=True, kw_only=True)
class RunOptions:
    end_time: float
    out_dir: Path
    output_interval: float  # probes and health checks
    frame_every: int = 10  # a VTK frame every this many outputs (0: first and last only)
    max_density_deviation: float = 0.1
    progress: bool = True
    label: str = "sph"
    # open boundaries (config.open_boundaries must be on when any is given); with
    # config.open_boundaries and none given, they come from the geometry (from_geometry)
    inlets: tuple[Inlet, ...] = ()
    outlets: tuple[Outlet, ...] = ()
    # initial velocity (vx, vz) of the fluid in named WATER regions (e.g. a jump's inflow layer)
    region_velocity: tuple[tuple[str, tuple[float, float]], ...] = ()
    # checkpoints (sph.checkpoint): every this many wall-clock seconds, at an output; 0: none
    checkpoint_interval: float = DEFAULT_INTERVAL_S
    resume: bool = False  # continue from out_dir/checkpoint.npz
    max_energy_growth: float = 0.1  # stop when KE + PE grew by this times M0 g H (sph.energy)
    # fluid found deeper than this many dp behind a wall at an output is taken out of the
    # flow and counted (sph.diagnostics, "Fluid trapped in a wall"); 0: kept
    remove_through_wall: float = 1.0
    # 3D: side walls stand under the domain's lattice points within this distance of the
    # section's water and walls (0: under the whole domain), see `_extrude`
    side_wall_reach: float = 0.0
    # a boundary control (`geometry.control`): called with the probe values at every
    # output, it may move the level of the held outlets (`sph.held_level`)
    control: BoundaryControl | None = None


@dataclass
class SphResult:
    n_particles: int
    n_fluid: int
    n_steps: int
    t_end: float
    wall_time_s: float
    cpu_time_s: float
    compile_time_s: float
    peak_memory_mb: float
    state_memory_bytes: int
    stable: bool
    cause: str = ""
    where: dict = field(default_factory=dict)
    monitors: dict = field(default_factory=dict)
    series_path: Path | None = None
    stages: tuple[str, ...] = ()
    checkpoint: dict = field(default_factory=dict)

    @property
    def particle_steps_per_s(self) -> float:
        run = self.wall_time_s - self.compile_time_s
        return self.n_particles * self.n_steps / run if run > 0 else float("nan")


def _bodies(geometry: SceneGeometry):
    solids = [i for i, r in enumerate(geometry.regions) if r.kind == RegionKind.SOLID]
    nb = max(len(geometry.regions), 1)
    velocity = np.zeros((nb, 2))
    travel = np.zeros(nb)
    for i in solids:
        r = geometry.regions[i]
        velocity[i] = r.velocity
        travel[i] = r.travel if math.isfinite(r.travel) else 1e30
    return velocity, travel, np.zeros(nb), np.zeros((nb, 2))


class _Progress:
    """tqdm bar on a terminal; plain log lines (every ~10 %) otherwise."""

    def __init__(self, end_time: float, enabled: bool, label: str):
        self.end = end_time
        self.enabled = enabled
        self.label = label
        self.tty = sys.stderr.isatty()
        self.bar = None
        self.next_log = 0.1
        self.t0 = time.perf_counter()
        if enabled and self.tty:
            from tqdm import tqdm

            self.bar = tqdm(total=end_time, unit="s(sim)", desc=label, leave=False,
                            bar_format="{desc}: {n:.4f}/{total:.4f} s sim |{bar}| {elapsed}<{remaining} {postfix}")

    def update(self, t: float, steps: int):
        if not self.enabled:
            return
        rate = steps / max(time.perf_counter() - self.t0, 1e-9)
        if self.bar is not None:
            self.bar.n = min(t, self.end)
            self.bar.set_postfix_str(f"{rate:.0f} steps/s")
            return
        frac = t / self.end
        if frac >= self.next_log or t >= self.end:
            elapsed = time.perf_counter() - self.t0
            eta = elapsed * (1.0 - frac) / max(frac, 1e-9)
            print(f"[{self.label}] t = {t:.4f}/{self.end:.4f} s, {steps} steps, "
                  f"{rate:.0f} steps/s, ETA {eta:.0f} s", file=sys.stderr, flush=True)
            self.next_log = math.floor(frac * 10 + 1) / 10

    def close(self):
        if self.bar is not None:
            self.bar.close()


def simulate(geometry: SceneGeometry, config: SolverConfig, options: RunOptions) -> SphResult:
    """Run the scene to options.end_time (or until it goes unstable); the threaded loops
    hand out their iterations in chunks (`sph.step.dynamic_chunks`)."""
    with dynamic_chunks():
        return _simulate(geometry, config, options)


def _simulate(geometry: SceneGeometry, config: SolverConfig, options: RunOptions) -> SphResult:
    wall0 = time.perf_counter()
    cpu0 = time.process_time()
    out = Path(options.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    particles = sample_particles(geometry, config.dp, n_layers=WALL_LAYERS)
    # the grid covers the geometry's box plus the wall layers and a support radius
    margin = (WALL_LAYERS + 1) * config.dp + config.support
    xmin, zmin, xmax, zmax = geometry.bbox
    zmin, zmax = zmin - margin, zmax + margin
    if config.periodic_x == 0.0:  # a periodic grid spans exactly one period in x
        xmin, xmax = xmin - margin, xmax + margin
    if config.dim == 3:  # rows (x, y, z): the slice 0 <= y <= width and its side walls
        grid = make_grid(3, (xmin, -margin, zmin), (xmax, config.width + margin, zmax),
                         config.support, config.periodic_x)
    else:
        grid = make_grid(2, (xmin, zmin), (xmax, zmax), config.support, config.periodic_x)
    pos, kind, body = particles.pos, particles.kind, particles.body
    rho = hydrostatic_initial_density(config, pos, kind)
    if config.open_boundaries and not (options.inlets or options.outlets):
        inlets, outlets, region_velocity = from_geometry(geometry)
        options = replace(options, inlets=inlets, outlets=outlets,
                          region_velocity=options.region_velocity or region_velocity)
    vel = _initial_velocity(geometry, options, pos, kind)
    open_specs = _open_specs(geometry, config, options, particles.origin)
    if options.control is not None:  # bad input fails here, before any compilation
        check_control(options.control, options.output_interval)
        check_held_outlets(config, open_specs[1] if open_specs is not None else np.zeros((0, N_COLUMNS)),
                           options.control.initial.get(OUTLET_LEVEL))
    if open_specs is not None:
        bpos, bvel, brho, bkind = buffer_particles(config, open_specs[0], particles.origin, config.dp,
                                                   open_specs[1])
        keep = _clear_of(pos, kind, bpos, config.dp)
        pos, kind, body, rho, vel = pos[:, keep], kind[keep], body[keep], rho[keep], vel[:, keep]
        floor = _new_points(buffer_floor(open_specs[0], open_specs[1], particles.origin, config.dp,
                                         WALL_LAYERS, _touches_wall(geometry), config.wall == Wall.ADAMI),
                            pos, config.dp)
        bpos = np.concatenate([bpos, floor], axis=1)
        bvel = np.concatenate([bvel, np.zeros_like(floor)], axis=1)
        brho = np.concatenate([brho, np.full(floor.shape[1], config.rho0)])
        bkind = np.concatenate([bkind, np.full(floor.shape[1], ParticleKind.FIXED_WALL, np.int8)])
        pos = np.concatenate([pos, bpos], axis=1)
        vel = np.concatenate([vel, bvel], axis=1)
        rho = np.concatenate([rho, brho])
        kind = np.concatenate([kind, bkind])
        body = np.concatenate([body, np.full(brho.size, -1, np.int16)])
    if config.dim == 3:
        pos, vel, rho, kind, body = _extrude(geometry, config, particles.origin, pos, vel, rho, kind, body,
                                             options.side_wall_reach)
    capacity = pos.shape[1] + (max(pos.shape[1] // 4, 1024) if open_specs is not None else 0)
    state = allocate_state(config, grid, pos, kind, body, rho, capacity=capacity, vel=vel)
    if open_specs is not None:
        state.arrays["inlets"], state.arrays["outlets"] = open_specs
    if config.count_sections:
        state.arrays["sections"] = _count_sections(geometry, config)
    n = state.n
    n_fluid = int(np.sum(kind == 0))
    plan = make_step(config, grid)
    bodies = _bodies(geometry)
    args = [state[k] for k in ARRAY_ARGS]
    resolved = json.dumps({
        "solver": config.to_dict(),
        "options": {"end_time": options.end_time, "output_interval": options.output_interval,
                    "frame_every": options.frame_every,
                    "max_density_deviation": options.max_density_deviation},
        "n_particles": n, "stages": list(plan.stages),
    }, indent=2)
    atomic_write(out / "config.json", lambda fh: fh.write(resolved))

    dt_floor = 1e-4 * config.cfl * config.h / config.c0
    sampler = ProbeSampler(config, grid, geometry.probes, z_limit=zmax)
    health = HealthCheck(
        rho0=config.rho0, max_density_deviation=options.max_density_deviation,
        container=geometry.domain_polygon,
        wall_lines=[b.points for b in geometry.boundaries_of(BoundaryKind.WALL)],
        open_lines=[b.points for b in geometry.boundaries_of(
            BoundaryKind.ATMOSPHERE, BoundaryKind.INLET, BoundaryKind.OUTLET)],
        width=config.width, dp=config.dp,
        boundary_lines=[b.points for b in geometry.boundaries_of(BoundaryKind.INLET, BoundaryKind.OUTLET)],
    )
    frames = FrameWriter(out / "vtk")
    meta = {"solver": "sph", "scene": geometry.scene, "dp": config.dp,
            "probes": [probe_to_dict(p) for p in geometry.probes]}

    # compile (and take the first neighbour sort) with a zero-length advance
    tc = time.perf_counter()
    t, _, n, _, _ = plan.advance(0.0, 0.0, 0, dt_floor, 0, n, *args, *bodies)  # runs no step
    n = plan.refresh(n, *args)
    sampler.sample(state, n)  # compiles the probe kernels too: compile_time is all the JIT
    compile_time = time.perf_counter() - tc

    steps, k0 = 0, 0
    stable, cause, where = True, "", {}
    monitors = {"max_density_deviation": 0.0, "max_escaped": 0, "max_through_wall": 0,
                "min_dt": float("inf")}
    last_good = None
    energy = EnergyMonitor(rho0=config.rho0, gravity=config.gravity, dp=config.dp, support=config.support,
                           state=state, n=n, limit=options.max_energy_growth,
                           body_force_x=config.body_force_x,
                           wall_lines=[b.points for b in geometry.boundaries_of(BoundaryKind.WALL)])
    ckpt = Checkpointer(out, options.checkpoint_interval, fingerprint(
        config, options.output_interval, scene=geometry.scene, n_particles=int(pos.shape[1]),
        lattice=lattice_hash(pos, kind)))
    if options.resume:  # the whole state as it was after output k of the checkpointed run
        head = ckpt.restore(state.arrays, bodies).header
        args = [state[k] for k in ARRAY_ARGS]
        t, steps, n, k0 = head["t"], head["steps"], head["n"], head["k"] + 1
        monitors.update(head["monitors"])
        frames.frames = [(ft, name) for ft, name in head["frames"]]
        last_good = {name: state[name][..., :n].copy() for name in ("pos", "vel", "rho", "press", "mass", "kind")}
    progress = _Progress(options.end_time, options.progress, options.label)
    n_out = int(round(options.end_time / options.output_interval))
    series_path = out / "probes.csv"
    with SeriesWriter(series_path, sampler.names, meta) as writer, \
            MonitorLog(out / "monitors.csv", energy, meta, ckpt.record) as mlog:
        ckpt.replay("probes", writer)
        if options.control is not None:  # the controller's state again, from the same samples
            for row in ckpt.rows.get("probes", []):
                options.control(row[0], dict(zip(sampler.names, row[1:])))
        mlog.replay(ckpt.rows.get("monitors", []))
        for k in range(k0, n_out + 1):
            t_target = min(k * options.output_interval, options.end_time)
            while True:
                try:
                    t, s, n, status, dt = plan.advance(t, t_target, 2**62, dt_floor, steps, n, *args, *bodies)
                except ZeroDivisionError:  # numba's checked float division: a density reached 0
                    s, status = 0, DIVIDED_BY_ZERO
                    break
                steps += s
                if s:
                    monitors["min_dt"] = min(monitors["min_dt"], dt)
                if status != ARRAYS_FULL:
                    break
                grow_state(state, n, 2 * state["pos"].shape[1])  # rare: amortised doubling
                args = [state[k] for k in ARRAY_ARGS]
            if status == DIVIDED_BY_ZERO:
                stable = False
                cause = (f"division by zero in the step after t = {t:.6g} s (output {k - 1}; "
                         f"a particle's density or sound speed reached zero): the step blew up")
                break
            if status == DT_COLLAPSE:
                stable = False
                cause = (f"time step collapsed below {dt_floor:.3g} s at t = {t:.6g} s "
                         f"(step {steps}): forces or sound speed blew up")
                break
            gone = np.zeros(0, dtype=int)
            if options.remove_through_wall > 0.0:
                gone = health.trapped(state, n, options.remove_through_wall * config.dp)
                if gone.size:
                    state["pos"][:, gone] = FAR  # dropped by the neighbour sort, as outlets do
                    state["vel"][:, gone] = 0.0
                    monitors["removed_through_wall"] = monitors.get("removed_through_wall", 0) + int(gone.size)
            n = plan.refresh(n, *args)  # cell list and pressure at the current positions
            h = health(t, state, n, n_fluid + _net_open_inflow(state)
                       - monitors.get("removed_through_wall", 0))
            h.n_through_wall += int(gone.size)  # the removed ones were through a wall too
            monitors["max_density_deviation"] = max(monitors["max_density_deviation"], h.density_deviation)
            monitors["max_escaped"] = max(monitors["max_escaped"], h.n_escaped)
            monitors["max_through_wall"] = max(monitors["max_through_wall"], h.n_through_wall)
            if not h.ok:
                stable, cause, where = False, h.cause, h.where
                break
            e_cause, e_where = mlog.update(t, state, n, h, dt, monitors)
            if e_cause:
                stable, cause, where = False, e_cause, e_where
                break
            values = sampler.sample(state, n)
            writer.append(t, values)
            if options.control is not None:
                change = options.control(t, values)
                if change:
                    n = set_held_level(state, n, config, particles.origin, change[OUTLET_LEVEL])
                    args = [state[k] for k in ARRAY_ARGS]  # the band may have grown the arrays
                    n = plan.refresh(n, *args)
            ckpt.record("probes", t, [values[c] for c in sampler.names])
            last_good = {name: state[name][..., :n].copy() for name in ("pos", "vel", "rho", "press", "mass", "kind")}
            if k == 0 or k == n_out or (options.frame_every and k % options.frame_every == 0):
                frames.write(t, state, n)
            progress.update(t, steps)
            if ckpt.due(k, n_out):
                ckpt.save(t=t, steps=steps, k=k, n=n, state_arrays=state.arrays, bodies=bodies,
                          frames=frames.frames, monitors=monitors, wall_time_s=time.perf_counter() - wall0)
        if not stable:
            writer.close()  # keep what was measured up to the last good output
            mlog.close()
    ckpt.finish()  # the run ended (stable or not): nothing left to resume
    progress.close()
    if not stable and last_good is not None:
        write_vtp(out / "vtk" / "last_good.vtp", _Frozen(last_good), last_good["rho"].size)
    wall = time.perf_counter() - wall0
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    if open_specs is not None:
        count, budget = state["ob_count"], state["ob_budget"]
        monitors.update({"inflow_particles": int(count[0]), "outflow_particles": int(count[1]),
                         "inflow_mass": float(budget[0]), "outflow_mass": float(budget[1]),
                         "inflow_energy": float(budget[2]), "outflow_energy": float(budget[3])})
    return SphResult(
        n_particles=state.n, n_fluid=n_fluid, n_steps=steps, t_end=t,
        wall_time_s=wall, cpu_time_s=time.process_time() - cpu0, compile_time_s=compile_time,
        peak_memory_mb=peak, state_memory_bytes=state.nbytes, stable=stable, cause=cause,
        where=where, monitors=monitors, series_path=series_path, stages=plan.stages,
        checkpoint=ckpt.summary(),
    )


def _extrude(geometry: SceneGeometry, config: SolverConfig, origin, pos, vel, rho, kind, body,
             reach: float = 0.0):
    """The 2D section's particles (fluid, walls, buffers) repeated on every lattice row
    across the slice 0 <= y <= width, plus WALL_LAYERS side-wall layers on both sides
    under the section's particles and every lattice point of the domain (where the
    water may go) -- or, with `reach` > 0, only those within reach of the section's
    initial water, buffers and walls (the air far above the flow needs no side wall; the
    side walls are most of a narrow slice's particles). A side-wall particle takes the initial density of the section's
    particle it stands beside (hydrostatic for fluid, as the other walls), rho0 elsewhere
    (sph.initial: the nearest fluid is the one across, at the same height)."""
    dp = config.dp
    pos3, src = extrude(pos, config.width, dp)
    vel3 = np.zeros((3, src.size))
    vel3[0], vel3[2] = vel[0, src], vel[1, src]
    air = _new_points(domain_lattice(geometry, origin, dp), pos, dp)
    if reach > 0.0:
        air = air[:, near(air, pos, origin, dp, reach)]
    foot = np.concatenate([pos, air], axis=1)
    foot_rho = np.concatenate([rho, np.full(air.shape[1], config.rho0)])
    sides = side_walls(foot, config.width, dp, WALL_LAYERS)
    reps = sides.shape[1] // foot.shape[1]
    side_rho = np.tile(foot_rho, reps)
    n_side = sides.shape[1]
    return (np.concatenate([pos3, sides], axis=1),
            np.concatenate([vel3, np.zeros((3, n_side))], axis=1),
            np.concatenate([rho[src], side_rho]),
            np.concatenate([kind[src], np.full(n_side, ParticleKind.FIXED_WALL, np.int8)]),
            np.concatenate([body[src], np.full(n_side, -1, np.int16)]))


def _initial_velocity(geometry: SceneGeometry, options: RunOptions, pos, kind) -> np.ndarray:
    """(2, N) initial velocity: zero, except fluid in the regions options name."""
    vel = np.zeros(pos.shape)
    regions = {r.name: r for r in geometry.regions}
    fluid = kind == ParticleKind.FLUID
    for name, v in options.region_velocity:
        if name not in regions:
            raise ValueError(f"region_velocity={name!r} is not allowed: one of {', '.join(regions)}")
        poly = np.asarray(regions[name].polygon, float)
        inside = fluid & points_in_polygon(poly, pos[0], pos[1])
        vel[0, inside], vel[1, inside] = v
    return vel


def _open_specs(geometry: SceneGeometry, config: SolverConfig, options: RunOptions, origin):
    """(inlet spec, outlet spec) arrays for the compiled buffer pass, or None."""
    if not (options.inlets or options.outlets):
        if config.open_boundaries:
            raise ValueError("open_boundaries=True is not allowed without an inlet or an outlet")
        return None
    if not config.open_boundaries:
        raise ValueError("inlets/outlets given but open_boundaries=False: switch them on in the config")
    from matplotlib.path import Path as MplPath

    container = MplPath(np.asarray(geometry.domain_polygon, float))
    layers = int(math.ceil(config.support / config.dp - 1e-9))
    inlets, outlets = spec_arrays(options.inlets, options.outlets, config.dp, layers, config.support,
                                  inside=lambda p: bool(container.contains_point(p)))
    return flux_consistent_speeds(inlets, origin, config.dp), outlets


def _count_sections(geometry: SceneGeometry, config: SolverConfig) -> np.ndarray:
    """The (x, z0, z1) of the scene's flow sections, in probe order, for sph.flow_count."""
    flows = [p for p in geometry.probes if isinstance(p, FlowSection)]
    if len(flows) != config.count_sections:
        raise ValueError(f"count_sections={config.count_sections} is not allowed: the scene has "
                         f"{len(flows)} flow sections")
    return section_array([(p.x, p.z0, p.z1) for p in flows])


def _touches_wall(geometry: SceneGeometry):
    """point -> whether a WALL polyline has a vertex there (within 1e-9 m)."""
    ends = [np.asarray(b.points, float) for b in geometry.boundaries_of(BoundaryKind.WALL)]
    pts = np.concatenate(ends) if ends else np.zeros((0, 2))
    return lambda p: bool(pts.size and np.min(np.hypot(pts[:, 0] - p[0], pts[:, 1] - p[1])) < 1e-9)


BUFFER_GAP = 0.75  # [dp] the closest a wall particle may start to a buffer particle


def _clear_of(pos: np.ndarray, kind: np.ndarray, buffers: np.ndarray, dp: float) -> np.ndarray:
    """Mask of the particles to keep: all but the wall particles closer than BUFFER_GAP dp
    to a buffer particle. Where a wall meets an open boundary off the fluid lattice (the
    tank's back wall above its level inlet: the wall layers sit at (l + 1/2) dp from the
    wall, the buffer on the lattice), a wall particle can start half a spacing from a
    buffer one; as the buffer moves past it, a DBC wall particle's density rose 25 % in
    0.45 s and shot the tank's corner water out at 2.7 m/s (case 5, tank layout, ci)."""
    keep = np.ones(kind.size, dtype=bool)
    walls = np.nonzero(kind != ParticleKind.FLUID)[0]
    if walls.size == 0 or buffers.shape[1] == 0:
        return keep
    lo, hi = buffers.min(axis=1) - dp, buffers.max(axis=1) + dp
    near = walls[np.all((pos[:, walls] >= lo[:, None]) & (pos[:, walls] <= hi[:, None]), axis=0)]
    d2 = np.sum((pos[:, near, None] - buffers[:, None, :]) ** 2, axis=0)  # (near walls, buffers)
    keep[near[d2.min(axis=1, initial=np.inf) < (BUFFER_GAP * dp) ** 2]] = False
    return keep


def _new_points(points: np.ndarray, existing: np.ndarray, dp: float) -> np.ndarray:
    """The points of `points` (2, k) not already taken by a particle: at t = 0 every
    particle sits on the one lattice, so half-spacing keys identify them."""
    def keys(a):
        return map(tuple, np.round(a.T / (0.5 * dp)).astype(np.int64))

    have = set(keys(existing))
    keep = np.array([k not in have for k in keys(points)], dtype=bool)
    return points[:, keep] if points.shape[1] else points


def _net_open_inflow(state) -> int:
    """Fluid particles gained through the inlets minus those handed to the outlets."""
    count = state["ob_count"]
    return int(count[0] - count[1]) if count.size else 0


class _Frozen:
    def __init__(self, arrays):
        self.arrays = arrays

    def __getitem__(self, name):
        return self.arrays[name]
