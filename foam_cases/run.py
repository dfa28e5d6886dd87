"""`run_case`: a scene through OpenFOAM, from its geometry to probes.csv.

Steps (each logged in the case folder, ``out_dir/case``):

1. the 2D scene meshed and extruded one cell thick (`foam_cases.mesh`),
   gmshToFoam, patch types set;
2. probe plan and function objects (`foam_cases.probes`), case dictionaries
   (`foam_cases.case`), provenance in ``case/spillbench.json``;
3. with a lifting gate, flow sections or an outlet sponge, topoSet (the gate's row
   cellSets and cellZones, `foam_cases.gate`; the sections' faceZones,
   `foam_cases.sections`; the sponge's slabs, `foam_cases.sponge`);
   setFields (initial alpha.water from the WATER regions), a hydrostatic initial
   p_rgh (`foam_cases.initial`), decomposePar when n_procs > 1;
4. interFoam (serial, or ``mpirun -np N interFoam -parallel``) under watch
   (`foam_cases.runner`);
5. the probes on every written time: depth from alpha.water over the cells each line
   crosses (found once, before the run), pressure by ``interFoam -postProcess -dict
   system/sampling`` (in parallel too), the flow sections' ``<section>:volume`` from
   the phase flux summed every step (`foam_cases.sections`); ``out_dir/probes.csv`` in
   the common probe-series format (what was measured up to a crash, too) and
   ``out_dir/foam_result.json`` (the `FoamResult`; benchmarks/ writes its own
   summary.json beside it).

Configuration errors (bad arguments, a scene feature the OpenFOAM case lacks, e.g. a
moving solid other than a lifting gate) raise; anything that goes wrong while OpenFOAM
runs -- a missing program, a failing utility, a crash or blow-up of the solver, gate
or sponge fvOptions the solver did not build -- is returned as ``stable=False`` with a one-line
`cause`.
"""
from __future__ import annotations

import json
import math
import platform
import shutil
import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from geometry.control import check_control
from geometry.model import BoundaryKind, SceneGeometry
from geometry.series import atomic_write
from foam_cases.case import CaseSettings, alpha_field, case_files, h_ref_value, \
    initial_velocities, open_boundaries, outlet_sponge, p_rgh_field, u_field, write_case
from foam_cases.controlled import run_controlled
from foam_cases.env import openfoam_version
from foam_cases.foamio import write_foam_file
from foam_cases.gate import Gate, applied_sources, check_topo_set_log, gate_of
from foam_cases.initial import cell_centres, hydrostatic_p_rgh, region_fields
from foam_cases.mesh import FoamMesh, bands_record, check_bands, check_supported, count_cells, \
    mesh_style, patch_type, read_points, set_patch_types, write_extruded_msh
from foam_cases.depth import CELL_INDEX, LINES_DICT, LineCells, read_line_cells, \
    write_line_sampling
from foam_cases.probes import ProbePlan, collect_series, function_objects, line_specs, \
    plan_probes, write_probe_series
from foam_cases.runner import FoamRunError, run_solver, run_utility
from foam_cases.sections import SectionPlan, plan_sections, read_volumes
from foam_cases.sections import check_topo_set_log as check_section_sets
from foam_cases.monitor import topo_set_sizes
from foam_cases.sponge import SpongeSlab

RESULT_FILE = "foam_result.json"
"""`FoamResult.to_dict()` of the run, in out_dir."""

VELOCITY_LIMIT = 100.0
"""m/s: a run whose Courant number and time step imply faster flow has blown up."""


@dataclass
class FoamResult:
    """Summary of one OpenFOAM run (what the benchmark's summary records)."""

    scene: str
    n_cells: int
    n_procs: int
    cell_size: float
    end_time: float
    t_end: float  # last simulated time reached [s]
    n_steps: int
    wall_time_s: float  # the solver alone
    cpu_time_s: float  # the solver, all processes (user + system)
    setup_time_s: float  # mesh, case files, setFields, decomposePar
    stable: bool
    cause: str = ""
    max_courant: float = 0.0
    monitors: dict = field(default_factory=dict)  # from the solver log (foam_cases.monitor)
    case_dir: Path | None = None
    series_path: Path | None = None
    log_path: Path | None = None
    patch_faces: dict[str, int] = field(default_factory=dict)

    def to_dict(self) -> dict:
        d = asdict(self)
        for k in ("case_dir", "series_path", "log_path"):
            d[k] = None if d[k] is None else str(d[k])
        return {k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                for k, v in d.items()}


def build_mesh(geometry: SceneGeometry, case_dir: str | Path, *, cell_size: float,
               thickness: float | None = None, style: str | None = None,
               bands: tuple[tuple[float, float], ...] = ()) -> FoamMesh:
    """Mesh the scene into ``case_dir/constant/polyMesh`` (gmsh -> gmshToFoam -> types).
    style: the `foam_cases.mesh.MeshStyle` name (None / "auto": by the scene's shape);
    bands: vertical grading of a structured mesh (`foam_cases.mesh.write_extruded_msh`).

    gmshToFoam needs a system/controlDict; a minimal one is written if absent (the
    case writer replaces it). FoamRunError when gmshToFoam fails or is missing.
    """
    case_dir = Path(case_dir)
    ext = write_extruded_msh(geometry, case_dir / "gmsh" / f"{geometry.scene}.msh",
                             cell_size=cell_size, thickness=thickness, style=style,
                             bands=bands)
    control = case_dir / "system" / "controlDict"
    if not control.exists():
        write_foam_file(control, {"application": "interFoam", "startFrom": "startTime",
                                  "startTime": 0, "stopAt": "endTime", "endTime": 0,
                                  "deltaT": 1, "writeControl": "timeStep",
                                  "writeInterval": 1}, location="system")
    poly = case_dir / "constant" / "polyMesh"
    if poly.exists():
        shutil.rmtree(poly)
    run_utility(case_dir, "gmshToFoam", [str(ext.msh_path.relative_to(case_dir))])
    types = {name: patch_type(kind) for name, kind in ext.patches.items()}
    faces = set_patch_types(case_dir, types)
    n_cells = count_cells(case_dir)
    if n_cells != ext.n_cells:
        raise FoamRunError(f"gmshToFoam made {n_cells} cells of the {ext.n_cells} in "
                           f"{ext.msh_path}")
    return FoamMesh(case_dir=case_dir, cell_size=float(cell_size), thickness=ext.thickness,
                    n_cells=n_cells, zones=ext.zones, patch_types=types,
                    patch_kinds=dict(ext.patches), patch_faces=faces,
                    conforming=ext.conforming)


def initialise_pressure(case: Path, geometry: SceneGeometry, mesh: FoamMesh, s: CaseSettings,
                        extra: Mapping[str, Mapping[str, Any]] | None) -> None:
    """Hydrostatic 0/p_rgh (`foam_cases.initial`) from the cell centres (written by
    ``postProcess -func writeCellCentres``, removed again); on a mesh that does not
    follow the regions also 0/alpha.water and 0/U (`region_fields`)."""
    run_utility(case, "postProcess", ["-func", "writeCellCentres", "-time", "0"],
                log_name="writeCellCentres")
    centres = cell_centres(case)
    for name in ("C", "Cx", "Cy", "Cz", "V"):
        (case / "0" / name).unlink(missing_ok=True)
    values = hydrostatic_p_rgh(geometry, centres, h_ref=h_ref_value(geometry),
                               rho_water=s.rho_water, rho_air=s.rho_air, gravity=s.gravity)
    open_ = open_boundaries(geometry, mesh, s)
    files = [p_rgh_field(mesh, values, open_)]
    if not mesh.conforming:
        alpha, u = region_fields(geometry, centres, initial_velocities(geometry))
        files += [alpha_field(mesh, alpha, open_), u_field(mesh, u, open_, s.no_slip)]
    paths = {f.path for f in files}
    write_case(case, files, {k: v for k, v in (extra or {}).items() if k in paths})


def make_sets(case: Path, gate: Gate | None, sections: SectionPlan,
              sponge: tuple[SpongeSlab, ...] = ()) -> dict[str, int]:
    """topoSet (system/topoSetDict): the gate's row cellSets (`foam_cases.gate`), each
    checked to hold one row of the gate's cells, the flow sections' faceZones
    (`foam_cases.sections`), each checked to hold its line's faces, and the sponge's
    slabs (`foam_cases.sponge`), each checked to hold cells. Returns {slab: cells}."""
    log = run_utility(case, "topoSet")
    try:
        if gate is not None:
            check_topo_set_log(log, gate)
        check_section_sets(log, sections)
        sizes = topo_set_sizes(log.read_text(errors="replace"), "cellSet")
        empty = [sl.name for sl in sponge if not sizes.get(sl.name)]
        if empty:
            raise ValueError(f"topoSet: the sponge slab cellSet {empty[0]} holds no cell "
                             f"(see {log})")
    except ValueError as exc:
        raise FoamRunError(str(exc), log) from None
    return {sl.name: sizes[sl.name] for sl in sponge}


def check_sources_applied(log: Path, what: str, expected: Mapping[str, int]) -> str:
    """'' when the solver log shows every fvOption of `expected` ({name: cells}) built
    on its cells, else the cause (a gate that is silently not there would let the
    column go at t = 0; a sponge that is not there would reflect the waves)."""
    if not expected:
        return ""
    try:
        found = applied_sources(log.read_text(errors="replace"))
    except OSError as exc:
        return f"{what} fvOptions: cannot read {log}: {exc}"
    bad = [name for name, n in expected.items() if found.get(name) != n]
    if bad:
        return (f"{what} fvOptions not applied as written: {len(bad)} of {len(expected)} "
                f"(first {bad[0]}: {found.get(bad[0])} cells, expected {expected[bad[0]]}) "
                f"in {log}")
    return ""


def find_line_cells(case: Path, mesh: FoamMesh, plan: ProbePlan) -> list[LineCells] | None:
    """The cells every depth / flow line crosses (`foam_cases.depth`): 0/cellIndex
    sampled by ``postProcess`` on time 0, then removed (before decomposePar)."""
    if not plan.columns:
        return None
    specs = line_specs(plan)
    write_line_sampling(case, mesh, specs)
    try:
        run_utility(case, "postProcess", ["-dict", LINES_DICT, "-time", "0",
                                          "-fields", f"({CELL_INDEX})"], log_name="depthLines")
    finally:
        (case / "0" / CELL_INDEX).unlink(missing_ok=True)
    try:
        return read_line_cells(case, [name for name, _, _ in specs])
    except ValueError as exc:
        raise FoamRunError(f"depth lines: {exc}", case / "log.depthLines") from None


def _versions() -> dict[str, str]:
    import foamlib
    import gmsh

    return {"openfoam": openfoam_version() or "unknown", "foamlib": foamlib.__version__,
            "gmsh": gmsh.__version__, "python": platform.python_version()}


def _write_json(path: Path, data: Mapping[str, Any]) -> None:
    atomic_write(path, lambda f: f.write(json.dumps(data, indent=2, default=str) + "\n"))


def run_case(geometry: SceneGeometry, *, cell_size: float, end_time: float,
             output_interval: float, out_dir: str | Path, n_procs: int = 1,
             max_co: float = 0.5, extra: Mapping[str, Mapping[str, Any]] | None = None,
             timeout_s: float | None = None, settings: Mapping[str, Any] | None = None,
             progress: bool = False, style: str | None = None,
             bands: tuple[tuple[float, float], ...] = (), control=None) -> FoamResult:
    """Run `geometry` with interFoam; write ``out_dir/probes.csv`` and keep the case in
    ``out_dir/case`` (replaced if it exists).

    cell_size: mesh size [m] (also the slab thickness); end_time, output_interval [s]
    (probes and fields every output_interval); n_procs > 1 runs decomposePar +
    mpirun; max_co: maxCo and maxAlphaCo. extra: overrides deep-merged into case files,
    keyed by their path in the case, e.g. ``{"system/fvSolution": {"PIMPLE":
    {"nCorrectors": 2}}}`` (None deletes a keyword). settings: further `CaseSettings`
    fields (rho_water, sigma, ...). timeout_s: wall-clock limit of the solver.
    progress: a status line on stderr every few seconds while interFoam runs.
    style: the mesh style (`foam_cases.mesh.MeshStyle` name; None / "auto": structured
    for rectilinear scenes, staircase for a channel over a curved bed).
    bands: ((z_top, factor), ...), vertical grading of a structured mesh: cells
    cell_size * factor high below each z_top (`foam_cases.mesh.write_extruded_msh`).
    control: a boundary control (`geometry.control`): the run goes in chunks and the
    outlet level moves between them (`foam_cases.controlled`; serial; an outlet sponge
    keeps the layout of the initial level).
    """
    check_supported(geometry)
    mesh_style(style)  # a bad name fails here, before any meshing
    bands = check_bands(bands)
    gate = gate_of(geometry, cell_size, bands)  # NotImplementedError before any meshing
    s = CaseSettings(end_time=end_time, output_interval=output_interval, max_co=max_co,
                     n_procs=n_procs, **dict(settings or {}))
    if control is not None:  # bad input fails here, before any meshing
        check_control(control, output_interval)
        if n_procs != 1:
            raise ValueError(f"n_procs={n_procs} is not allowed with a boundary control: 1 (the "
                             "controlled run restarts serially, foam_cases.controlled)")
        if geometry.parameters.get("derived", {}).get("outlet_level") is None:
            raise ValueError("a boundary control of the outlet level needs an outlet that holds "
                             "a level (the scene's outlet_level is None)")
    if not (isinstance(cell_size, (int, float)) and math.isfinite(cell_size) and cell_size > 0):
        raise ValueError(f"cell_size must be a finite number > 0, got {cell_size!r}")
    out = Path(out_dir).resolve()  # OpenFOAM utilities run with -case from other folders
    case = out / "case"
    if case.exists():
        shutil.rmtree(case)
    case.mkdir(parents=True)
    series_path = out / "probes.csv"
    series_path.unlink(missing_ok=True)

    t0 = time.perf_counter()

    def failed(cause: str, mesh: FoamMesh | None = None, log: Path | None = None) -> FoamResult:
        res = FoamResult(scene=geometry.scene, n_cells=mesh.n_cells if mesh else 0,
                         n_procs=n_procs, cell_size=float(cell_size), end_time=float(end_time),
                         t_end=math.nan, n_steps=0, wall_time_s=0.0, cpu_time_s=0.0,
                         setup_time_s=time.perf_counter() - t0, stable=False, cause=cause,
                         case_dir=case, log_path=log,
                         patch_faces=mesh.patch_faces if mesh else {})
        _write_json(out / RESULT_FILE, res.to_dict())
        return res

    mesh = None
    try:
        mesh = build_mesh(geometry, case, cell_size=cell_size, style=style, bands=bands)
        plan = plan_probes(geometry, cell_size=cell_size, thickness=mesh.thickness)
        tallest = cell_size * max([1.0] + [factor for _, factor in bands])
        sections = plan_sections(geometry, read_points(case), cell_size=cell_size,
                                 thickness=mesh.thickness, max_cell_height=tallest) \
            if plan.flows else SectionPlan()
        sponge = outlet_sponge(geometry, mesh, s)
        files = case_files(geometry, mesh, s, function_objects(plan), gate, sections, sponge)
        write_case(case, files, extra)
        _write_json(case / "spillbench.json", {
            "scene": geometry.scene, "parameters": geometry.parameters,
            "cell_size": cell_size, "bands": bands_record(bands), "settings": asdict(s),
            "extra": extra or {},
            "n_cells": mesh.n_cells, "patches": mesh.patch_types,
            "zones": {k: v.value for k, v in mesh.zones.items()},
            "probe_columns": plan.names, **sections.meta(), "versions": _versions(),
        })
        sponge_cells = {}
        if gate is not None or sections.sections or sponge:
            sponge_cells = make_sets(case, gate, sections, sponge)
        run_utility(case, "setFields")
        initialise_pressure(case, geometry, mesh, s, extra)
        lines = find_line_cells(case, mesh, plan)
        if n_procs > 1:
            run_utility(case, "decomposePar", ["-force"])
    except FoamRunError as exc:
        return failed(str(exc), mesh, exc.log)
    setup = time.perf_counter() - t0

    dt_min = max_co * cell_size / VELOCITY_LIMIT
    wall_start = time.perf_counter()

    def run_chunk(end: float, first: bool = True):
        left = None if timeout_s is None else timeout_s - (time.perf_counter() - wall_start)
        return run_solver(case, end_time=end, n_procs=n_procs, co_limit=max(20.0 * max_co, 5.0),
                          dt_min=dt_min, timeout=left, progress=progress,
                          label=f"interFoam {geometry.scene}", append=not first)

    if control is None:
        run = run_chunk(end_time)
    else:
        patches = [name for name, kind in mesh.patch_kinds.items() if kind == BoundaryKind.OUTLET]
        run = run_controlled(case, control, run_chunk, end_time=end_time, plan=plan, lines=lines,
                             n_cells=mesh.n_cells, patches=patches,
                             open_=open_boundaries(geometry, mesh, s))
    cause = run.cause
    if run.n_steps > 0:
        gate_cells = {r.name: gate.n_across for r in gate.rows} if gate is not None else {}
        for what, expected in (("gate", gate_cells), ("sponge", sponge_cells)):
            missing = check_sources_applied(run.log_path, what, expected)
            cause = "; ".join(c for c in (cause, missing) if c)
    t, columns = np.zeros(0), {}
    if plan.names:
        try:
            if plan.sensors:
                run_utility(case, "interFoam", ["-postProcess", "-dict", "system/sampling"],
                            log_name="sampling", parallel=n_procs)
            t, columns = collect_series(case, plan, mesh.n_cells, lines)
        except (FoamRunError, ValueError) as exc:
            cause = "; ".join(c for c in (cause, f"probe sampling: {exc}") if c)
    if t.size and sections.sections:
        try:
            columns.update(read_volumes(case, sections, t))
        except (OSError, ValueError) as exc:
            cause = "; ".join(c for c in (cause, f"section flux: {exc}") if c)
    if t.size:
        write_probe_series(series_path, geometry, t, columns, {
            "cell_size": cell_size, "n_cells": mesh.n_cells, "stable": not cause,
            "cause": cause, **sections.meta()})
    res = FoamResult(scene=geometry.scene, n_cells=mesh.n_cells, n_procs=n_procs,
                     cell_size=float(cell_size), end_time=float(end_time), t_end=run.t_end,
                     n_steps=run.n_steps, wall_time_s=run.wall_time_s,
                     cpu_time_s=run.cpu_time_s, setup_time_s=setup, stable=not cause,
                     cause=cause, max_courant=run.max_courant, monitors=run.monitors, case_dir=case,
                     series_path=series_path if t.size else None, log_path=run.log_path,
                     patch_faces=mesh.patch_faces)
    _write_json(out / RESULT_FILE, res.to_dict())
    return res

