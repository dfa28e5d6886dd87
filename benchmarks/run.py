"""One benchmark run: a resolved `RunSpec` -> solver -> probe series -> metrics ->
summary.json. The only place that calls the solvers (each through its own public
entry), so both are judged by the same metric code.
"""
from __future__ import annotations

import dataclasses
import math
import os
from pathlib import Path

import numpy as np

from benchmarks.scenes import RunSpec, SceneError, Series
from benchmarks.scenes.sph_options import SPH_PARAMS, diffusion_number, spec_config
from benchmarks.summary import now, write_summary
from geometry.model import BoundaryKind
from geometry.probes import FlowSection
from geometry.control import OUTLET_LEVEL
from geometry.series import read_series, write_series
from sph.config import Integrator

CONTROL_FILE = "control.csv"


def solver_params(solver: str):
    if solver == "sph":
        return SPH_PARAMS
    if solver == "openfoam":
        from benchmarks.scenes.foam_options import FOAM_PARAMS  # noqa: PLC0415

        return FOAM_PARAMS
    raise SceneError(f"--solver={solver!r} is not allowed: one of sph, openfoam")


def check_writable(out_dir: Path) -> Path:
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise SceneError(f"--out={str(out)!r} is not allowed: cannot create it ({err.strerror})") from None
    if not os.access(out, os.W_OK):
        raise SceneError(f"--out={str(out)!r} is not allowed: the folder is not writable")
    return out


def run(spec: RunSpec, out_dir: Path, *, progress: bool = True, resume: bool = False,
        checkpoint_interval: float | None = None) -> dict:
    """Run ``spec`` into ``out_dir`` and return the summary record (also written).

    SPH only: `resume` continues from ``out_dir/checkpoint.npz``; `checkpoint_interval`
    is the wall-clock time between checkpoints [s] (None: `sph.run.RunOptions`' default,
    0: none)."""
    out = check_writable(out_dir).resolve()
    started = now()
    scene = spec.scene
    check_control_options(spec)
    if spec.solver == "sph":
        config = spec_config(spec)
        geometry = _geometry(spec, out)
        if geometry.boundaries_of(BoundaryKind.INLET, BoundaryKind.OUTLET):
            config = dataclasses.replace(config, open_boundaries=True)  # buffer zones (sph.open_boundaries)
        sections = sum(isinstance(p, FlowSection) for p in geometry.probes)
        if sections and config.integrator is Integrator.SYMPLECTIC:  # particle counts (sph.flow_count)
            config = dataclasses.replace(config, count_sections=sections)
        control = _control(spec, geometry, out)
        record = _run_sph(spec, geometry, config, out, progress, resume, checkpoint_interval, control)
    else:
        geometry = _geometry(spec, out)
        control = _control(spec, geometry, out)
        record = _run_openfoam(spec, geometry, out, progress, control)
    record.update({"started": started, "finished": now()})
    if control is not None:
        record["files"]["control"] = write_control(out / CONTROL_FILE, control, geometry.scene, spec.solver)
    metrics = {}
    series_path = out / "probes.csv"
    if series_path.exists():
        _, t, cols = read_series(series_path)
        if control is not None and (out / CONTROL_FILE).exists():
            cols.update(control_columns(out / CONTROL_FILE, t))
        if t.size >= 2:
            try:
                metrics = scene.metrics(spec.params, Series(t, cols), spec.dp)
            except ValueError as err:
                record["metrics_error"] = str(err)
    write_summary(out, record, metrics)
    record["metrics"] = {k: m.to_dict() for k, m in metrics.items()}
    return record


def _geometry(spec: RunSpec, out: Path):
    """The scene's geometry; a ValueError of the geometry's own parameter checks (they
    run before gmsh and name the field, e.g. a channel too short for a weir) becomes a
    SceneError, the CLI's one-line bad-input error."""
    try:
        return spec.scene.build_geometry(spec.params, out / "geometry")
    except SceneError:
        raise
    except ValueError as err:
        raise SceneError(str(err)) from None


def check_control_options(spec: RunSpec) -> None:
    """SceneError (before any geometry, compilation or meshing) for the solver options a
    boundary control rules out: SPH in 3D (a moving outlet level is 2D only,
    `sph.held_level`), interFoam decomposed (a controlled run restarts serially,
    `foam_cases.controlled`)."""
    if not spec.scene.has_control(spec.params):
        return
    o = spec.solver_options
    if spec.solver == "sph" and o.get("width3d", 0.0):
        raise SceneError(f"--set width3d={o['width3d']!r} is not allowed with this scene's boundary "
                         "control (a moving outlet level is 2D only): 0")
    if spec.solver == "openfoam" and o.get("n_procs", 1) != 1:
        raise SceneError(f"--set n_procs={o['n_procs']} is not allowed with this scene's boundary "
                         "control (interFoam restarts serially between its actions): 1")


def _control(spec: RunSpec, geometry, out: Path):
    """The scene's boundary control; its history of an earlier run in `out` is removed."""
    (out / CONTROL_FILE).unlink(missing_ok=True)
    return spec.scene.control(spec.params, geometry)


def write_control(path: Path, control, scene: str, solver: str) -> str:
    """The control's history (time, toe seen, filtered toe, level held) as a series in
    the common format; returns the file name."""
    h = control.history()
    write_series(path, h["t"], {k: v for k, v in h.items() if k != "t"},
                 {"solver": solver, "scene": scene, "what": "boundary control (geometry.control)"})
    return path.name


def control_columns(path: Path, t) -> dict:
    """The control's held values on the probe times `t` (the level held after each)."""
    _, tc, cols = read_series(path)
    return {OUTLET_LEVEL: np.interp(t, tc, cols[OUTLET_LEVEL])} if tc.size else {}


def _base_record(spec: RunSpec) -> dict:
    rec = spec.record()
    return {"scene": rec["scene"], "solver": rec["solver"], "preset": rec["preset"],
            "resolution": rec["resolution"], "dp": rec["dp"], "parameters": rec}


def _run_sph(spec: RunSpec, geometry, config, out: Path, progress: bool, resume: bool = False,
             checkpoint_interval: float | None = None, control=None) -> dict:
    from sph.run import RunOptions, simulate  # noqa: PLC0415 (numba import is slow)

    options = RunOptions(end_time=spec.end_time, out_dir=out, output_interval=spec.output_interval,
                         frame_every=10, progress=progress, label=f"{spec.scene.name}/{spec.preset}",
                         max_density_deviation=spec.solver_options["stop_density_deviation"],
                         max_energy_growth=spec.solver_options["stop_energy_growth"],
                         remove_through_wall=spec.solver_options["remove_through_wall"],
                         side_wall_reach=spec.solver_options["side_wall_reach"],
                         resume=resume, control=control, **({} if checkpoint_interval is None
                                           else {"checkpoint_interval": checkpoint_interval}))
    res = simulate(geometry, config, options)
    rec = _base_record(spec)
    rec.update({
        "c0": config.c0, "h": config.h, "delta": config.delta,
        "diffusion_number": diffusion_number(config, spec.scene.reference_discharge(spec.params)),
        "stages": list(res.stages),
        "n_particles": res.n_particles, "n_fluid": res.n_fluid, "n_steps": res.n_steps,
        "t_end": res.t_end, "wall_time_s": res.wall_time_s, "cpu_time_s": res.cpu_time_s,
        "compile_time_s": res.compile_time_s, "peak_memory_mb": res.peak_memory_mb,
        "state_memory_bytes": res.state_memory_bytes,
        "particle_steps_per_s": res.particle_steps_per_s, "stable": res.stable,
        "cause": res.cause or None, "where": res.where, "monitors": res.monitors,
        "checkpoint": res.checkpoint,
        "files": {"probes": "probes.csv", "frames": "vtk/particles.pvd", "config": "config.json",
                  "monitors": "monitors.csv",
                  "geometry": f"geometry/{geometry.scene}.msh",
                  **({"last_good": "vtk/last_good.vtp"}
                     if not res.stable and (out / "vtk" / "last_good.vtp").exists() else {})},
    })
    return rec


def _run_openfoam(spec: RunSpec, geometry, out: Path, progress: bool, control=None) -> dict:
    from foam_cases import run_case  # noqa: PLC0415
    from foam_cases.mesh import bands_record  # noqa: PLC0415

    o = spec.solver_options
    bands = foam_bands(spec.scene.mesh_bands(spec.params), o)
    res = run_case(geometry, cell_size=spec.dp * o.get("cell_factor", 1.0), end_time=spec.end_time,
                   output_interval=spec.output_interval, out_dir=out, n_procs=o["n_procs"],
                   max_co=o["max_co"], timeout_s=o["timeout_s"] or None, progress=progress,
                   style=o.get("mesh", "auto"), bands=bands, control=control,
                   settings={"outlet_sponge": o.get("outlet_sponge", 0.0),
                             "turbulence": o.get("turbulence", "laminar"),
                             "no_slip": o.get("no_slip", True)})
    rec = _base_record(spec)
    d = res.to_dict()
    rec.update({
        "n_cells": d["n_cells"], "n_steps": d["n_steps"], "t_end": d["t_end"],
        "wall_time_s": d["wall_time_s"] + d["setup_time_s"], "solver_wall_time_s": d["wall_time_s"],
        "setup_time_s": d["setup_time_s"], "cpu_time_s": d["cpu_time_s"],
        "peak_memory_mb": _children_peak_mb(), "stable": d["stable"], "cause": d["cause"] or None,
        "monitors": {"max_courant": d["max_courant"], **(d.get("monitors") or {})},
        "mesh": {"cell_size": d["cell_size"], "n_cells": d["n_cells"], "patch_faces": d["patch_faces"]},
        "solver_settings": {"max_co": o["max_co"], "n_procs": d["n_procs"],
                            "mesh": o.get("mesh", "auto"), "bands": bands_record(bands),
                            "outlet_sponge": o.get("outlet_sponge", 0.0),
                            "turbulence": o.get("turbulence", "laminar"),
                            "no_slip": o.get("no_slip", True)},
        "files": {"probes": "probes.csv", "case": "case", "log": d["log_path"],
                  "geometry": f"geometry/{geometry.scene}.msh"},
    })
    return rec


def foam_bands(levels: tuple[float | None, float | None],
               options: dict) -> tuple[tuple[float, float], ...]:
    """The scene's (jet_top, water_top) levels and the options' cell height factors as
    `foam_cases.mesh` bands ((z_top, factor), ...): jet_cell_factor below jet_top, 1 up to
    water_top, air_cell_factor above; a band whose factor is 1 is left out."""
    jet_top, water_top = levels
    jet, air = options.get("jet_cell_factor", 1.0), options.get("air_cell_factor", 1.0)
    bands = []
    if jet_top is not None and jet != 1.0:
        bands.append((jet_top, jet))
    if water_top is not None and air != 1.0:
        bands += [(water_top, 1.0), (math.inf, air)]
    return tuple(bands)


def _children_peak_mb() -> float:
    """Peak resident memory of the largest finished child process (interFoam) [MB]."""
    import resource  # noqa: PLC0415

    return resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0
