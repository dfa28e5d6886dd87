"""The comparison report of one results folder as a `Document`: an overview, then per
case (scene and preset): what was run (geometry, parameters, versions, machine), the
metrics with pass/fail against the stated tolerances, SPH against OpenFOAM at the same
resolution, the time series and depth profiles against the references, free-surface
snapshots, error against run time, the stability table and what is missing.

A case shows only the metrics its runs' summaries hold (the scene decided which apply).
A run that is not there is listed as missing, never counted as passed.
"""
from __future__ import annotations

import platform
import time
from pathlib import Path

import numpy as np

from benchmarks.metrics import rms_error
from benchmarks.scenes import SCENES
from geometry.series import probes_from_meta
from reports import cost, jump_plots, plots, renders
from reports.collect import SOLVER_LABEL, Case, Results, Run
from reports.doc import Bullets, Cell, Document, Heading, Image, Para, Section, Table, fmt, missing, verdict

FILES = "report_files"


def build(results: Results, files_dir: Path) -> Document:
    name = (results.matrix or {}).get("name") or results.root.name
    doc = Document(f"spillbench report: {name}")
    n_runs = sum(len(c.runs) for c in results.cases)
    doc.intro += [
        Para(f"Built {time.strftime('%Y-%m-%d %H:%M:%S %Z')} from the {n_runs} run summaries under "
             f"{results.root} (matrix {name}). SPH: the project's numba WCSPH solver; OpenFOAM: "
             f"interFoam on the same gmsh geometry and spacing. Missing runs are marked missing, never "
             f"passed.", "note"),
    ]
    doc.sections.append(overview(results))
    for case in results.cases:
        doc.sections.append(case_section(case, files_dir))
    if results.unreadable:
        s = Section("unreadable", "Unreadable run folders")
        s.add(Table(("folder", "why"), tuple((f, Cell(w, "fail")) for f, w in results.unreadable)))
        doc.sections.append(s)
    return doc


def _metric_counts(runs: list[Run]) -> tuple[int, int]:
    judged = passed = 0
    for r in runs:
        for m in (r.summary.get("metrics") or {}).values():
            if m.get("passed") is not None:
                judged += 1
                passed += bool(m["passed"])
    return passed, judged


def overview(results: Results) -> Section:
    s = Section("overview", "Overview")
    rows = []
    for case in results.cases:
        for solver in ("sph", "openfoam"):
            runs = [r for r in case.runs if r.solver == solver]
            gone = [m for m in case.missing if m.solver == solver]
            if not runs:
                why = "; ".join(sorted({m.why for m in gone})) or "no run"
                rows.append((case.title, SOLVER_LABEL[solver], missing(), "", "", why))
                continue
            passed, judged = _metric_counts(runs)
            unstable = [r for r in runs if not r.summary.get("stable", False)]
            if unstable:
                status = Cell(f"{len(unstable)} unstable", "unstable")
            elif judged == 0:
                status = Cell("no metric with a tolerance", "na")
            else:
                status = Cell("all pass", "pass") if passed == judged else Cell(f"{judged - passed} FAIL", "fail")
            res = ", ".join(r.resolution for r in runs)
            extra = "; ".join(f"{m.resolution or 'all'}: missing ({m.why})" for m in gone)
            rows.append((case.title, SOLVER_LABEL[solver], status, res, f"{passed}/{judged}", extra))
    s.add(Table(("case", "solver", "status", "resolutions run", "metrics passed", "missing"), tuple(rows)))
    total = sum(float(r.summary.get("wall_time_s") or 0.0) for c in results.cases for r in c.runs)
    s.add(Para(f"Total wall time of the runs in this folder: {total:.1f} s.", "note"))
    return s


def case_section(case: Case, files_dir: Path) -> Section:
    s = Section(f"case-{case.key}", case.title)
    scene = SCENES.get(case.scene)
    if scene is not None:
        s.add(Para(scene.description, "note"))
    if not case.runs:
        s.add(Para(f"missing: no runs of {case.title} for "
                   f"{' or '.join(SOLVER_LABEL[m.solver] for m in case.missing) or 'any solver'}.", "missing"))
        s.add(*missing_blocks(case))
        return s
    s.add(Heading(3, "What was run", f"{case.key}-run"))
    s.add(*run_blocks(case, files_dir))
    s.add(Heading(3, "Metrics", f"{case.key}-metrics"))
    s.add(metrics_table(case))
    s.add(*solver_comparison(case))
    s.add(Heading(3, "Time series and depth profiles", f"{case.key}-series"))
    figures = plots.case_plots(case, files_dir) + jump_plots.jump_plots(case, files_dir)
    if not figures:
        s.add(Para("No probe series to plot.", "note"))
    for name, caption in figures:
        s.add(_image(name, caption))
    s.add(Heading(3, "Free-surface snapshots", f"{case.key}-snapshots"))
    snap = renders.snapshot(case, files_dir)
    s.add(_image(*snap) if snap else Para("No VTK frames or OpenFOAM time folders to render.", "note"))
    if len(case.solvers()) < 2:
        other = [SOLVER_LABEL[x] for x in ("sph", "openfoam") if x not in case.solvers()]
        s.add(Para(f"missing: {', '.join(other)} (no run to show beside it).", "missing"))
    s.add(Heading(3, "Error against run time", f"{case.key}-cost"))
    if cost.applies(case):
        name = cost.cost_plot(case, files_dir)
        if name:
            s.add(_image(name, "Each metric's |error| against wall and CPU time, log axes; "
                               "colour: resolution, circle: SPH, square: OpenFOAM; numbers: particles / cells."))
        s.add(cost.cost_table(case))
    else:
        s.add(Para(f"One resolution only ({', '.join(case.resolutions())}): the error-against-run-time "
                   f"plot needs two or more (the full matrix, `make bench`, has coarse, medium and fine).",
                   "note"))
    s.add(Heading(3, "Stability", f"{case.key}-stability"))
    s.add(stability_table(case))
    if case.missing:
        s.add(Heading(3, "Missing", f"{case.key}-missing"))
        s.add(*missing_blocks(case))
    return s


def _image(name: str | None, caption: str):
    if name is None:
        return Para(caption, "note")
    return Image(f"{FILES}/{name}", name.rsplit(".", 1)[0], caption)


def run_blocks(case: Case, files_dir: Path) -> list:
    rows = []
    for r in case.runs:
        s = r.summary
        extra = s.get("compile_time_s") if r.solver == "sph" else s.get("setup_time_s")
        rows.append((r.rel, SOLVER_LABEL.get(r.solver, r.solver), r.resolution, fmt(s.get("dp")),
                     f"{fmt(r.count)} {r.count_name}", fmt(s.get("n_steps")), fmt(s.get("t_end")),
                     fmt(s.get("wall_time_s"), 3), fmt(s.get("cpu_time_s"), 3), fmt(extra, 3),
                     fmt(s.get("peak_memory_mb"), 3), s.get("started", "")))
    out = [Table(("run", "solver", "resolution", "dp [m]", "size", "steps", "end time [s]", "wall [s]",
                  "CPU [s]", "compile (SPH) / mesh+setup (OpenFOAM) [s]", "peak memory [MB]", "started"),
                 tuple(rows))]
    geo = plots.geometry_plot(case, files_dir)
    if geo is not None:
        out.append(_image(*geo))
    out.append(Heading(4, "Parameters"))
    out.append(_param_table(case, "scene_parameters", "scene"))
    for solver in case.solvers():
        first = next(r for r in case.runs if r.solver == solver)
        out.append(_param_table(case, "solver_parameters", SOLVER_LABEL[solver], runs=[
            r for r in case.runs if r.solver == solver], sample=first))
    out.append(Heading(4, "Versions and machine"))
    out.append(versions_table(case))
    return out


#: SPH options whose `auto` the run resolves, and the step stage that shows it resolved on
#: (sph.step's plan, the summary's `stages`): wall_function auto is smooth where the run has
#: Adami no-slip walls and a laminar viscosity (benchmarks.scenes.sph_options), none otherwise
AUTO_STAGES = {"wall_function": ("wall_function", "smooth", "none")}


def _auto_resolved(name: str, runs: list[Run]) -> str:
    """What an `auto` option became in these runs, read from the stages each ran."""
    stage, on, off = AUTO_STAGES[name]
    seen = {on if stage in (r.summary.get("stages") or ()) else off
            for r in runs if r.summary.get("stages") is not None}
    if not seen:
        return "resolved: not recorded (no stages in the summary)"
    return "resolved: " + " / ".join(sorted(seen)) + (f" (the step's stage {stage} ran)" if on in seen else "")


def _param_table(case: Case, key: str, label: str, runs: list[Run] | None = None,
                 sample: Run | None = None) -> Table:
    runs = runs or case.runs
    sample = sample or runs[0]
    values = (sample.summary.get("parameters") or {}).get(key) or {}
    rows = []
    for name, v in values.items():
        others = {str(((r.summary.get("parameters") or {}).get(key) or {}).get(name)) for r in runs}
        note = "" if len(others) <= 1 else "differs between runs: " + ", ".join(sorted(others))
        if key == "solver_parameters" and v == "auto" and name in AUTO_STAGES:
            note = "; ".join(filter(None, (_auto_resolved(name, runs), note)))
        rows.append((name, fmt(v), note))
    overrides = sorted({f"{k}={v}" for r in runs for k, v
                        in ((r.summary.get("parameters") or {}).get("overrides") or {}).items()})
    cap = f"{label} parameters as resolved (defaults, preset, --set)" + (
        f"; --set: {', '.join(overrides)}" if overrides else "; no --set overrides")
    if key == "solver_parameters" and sample.solver == "openfoam" and sample.summary.get("solver_settings"):
        rows += [(k, fmt(v), "case setting") for k, v in sample.summary["solver_settings"].items()]
    return Table((f"{label} parameter", "value", ""), tuple(rows), caption=cap)


def versions_table(case: Case) -> Table:
    rows = []
    for r in case.runs:
        v, m = r.summary.get("versions") or {}, r.summary.get("machine") or {}
        foam = r.foam_versions().get("openfoam", "") if r.solver == "openfoam" else "-"
        cpu = m.get("cpu_model") or f"not recorded ({m.get('processor', '?')})"
        rows.append((r.rel, v.get("spillbench", ""), v.get("python", ""), v.get("numpy", ""),
                     v.get("numba", "") if r.solver == "sph" else "-", foam, v.get("gmsh", ""),
                     cpu, fmt(m.get("cpu_count")), fmt(m.get("threads")), m.get("platform", "")))
    return Table(("run", "spillbench", "python", "numpy", "numba", "OpenFOAM", "gmsh", "CPU model",
                  "cores", "threads", "platform"), tuple(rows),
                 caption=f"From each run's summary (OpenFOAM: the case's spillbench.json). Report built on "
                         f"{platform.node() or 'this machine'}.")


def metrics_table(case: Case) -> Table:
    rows = []
    for r in case.runs:
        metrics = r.summary.get("metrics") or {}
        if not metrics:
            why = r.summary.get("metrics_error") or ("run unstable" if not r.summary.get("stable") else "none")
            rows.append((r.label, Cell(f"no metrics: {why}", "fail"), "", "", "", "", "", Cell("-", "na")))
        for name, m in metrics.items():
            rows.append((r.label, name, fmt(m.get("value")), fmt(m.get("reference")), fmt(m.get("error")),
                         fmt(m.get("tolerance")), m.get("unit", ""), verdict(m.get("passed"))))
    for g in case.missing:
        rows.append((f"{SOLVER_LABEL.get(g.solver, g.solver)} {g.resolution or ''}".strip(), missing(),
                     "", "", "", "", "", missing()))
    return Table(("run", "metric", "value", "reference", "error", "tolerance", "unit", "verdict"), tuple(rows),
                 caption="'-': reported, no tolerance. Errors: relative where the unit is '-', else in the unit.")


def solver_comparison(case: Case) -> list:
    """RMS difference SPH - OpenFOAM at the same resolution, by `benchmarks.metrics.rms_error`
    (SPH interpolated onto OpenFOAM's times), of every gauge and of the front position,
    over the depth scale H of the scene."""
    rows = []
    for res in case.resolutions():
        pair = {r.solver: r for r in case.runs if r.resolution == res}
        if not ("sph" in pair and "openfoam" in pair):
            continue
        a, b = plots.load_series(pair["sph"]), plots.load_series(pair["openfoam"])
        if a is None or b is None:
            continue
        scene = SCENES.get(case.scene)
        params = pair["sph"].params
        H = scene.reference_depth(params) if scene else 1.0
        # a flow section's scale: the scene's q = its fastest velocity times the length it
        # divides (the jump: q / a times a; the spillway: q / d1 times d1)
        q = scene.reference_velocity(params) * scene.reference_length(params) if scene else 1.0
        scales = {"PressureSensor": (1000.0 * 9.81 * H, "p / (rho g H)"), "FlowSection": (q, "Q/q")}
        kinds = {p.name: type(p).__name__ for p in probes_from_meta(a[0])}
        for name in [k for k in a[2] if ":" not in k and k in b[2]]:
            try:
                d = rms_error(a[1], a[2][name], b[1], b[2][name])
            except ValueError:
                continue
            scale, unit = scales.get(kinds.get(name), (H, "h/H"))
            rows.append((res, name, fmt(d / scale), unit))
        fa, fb = plots.front_of(pair["sph"], *a), plots.front_of(pair["openfoam"], *b)
        if fa is not None and fb is not None:
            ok_a, ok_b = np.isfinite(fa), np.isfinite(fb)
            if ok_a.sum() > 1 and ok_b.sum() > 1:
                d = rms_error(a[1][ok_a], fa[ok_a], b[1][ok_b], fb[ok_b])
                rows.append((res, "front position", fmt(d / H), "x/H"))
    if not rows:
        return [Para("SPH against OpenFOAM: no resolution with runs of both solvers"
                     + (" (missing: " + ", ".join(sorted({SOLVER_LABEL[m.solver] for m in case.missing})) + ")"
                        if case.missing else "") + ".", "note")]
    return [Heading(4, "SPH against OpenFOAM at the same resolution"),
            Table(("resolution", "series", "RMS difference", "unit"), tuple(rows),
                  caption="RMS of SPH - OpenFOAM over OpenFOAM's output times (benchmarks.metrics.rms_error), "
                          "over the scene's depth scale H (pressures over rho g H, flow sections "
                          "over the scene's q); no tolerance is stated for it.")]


_MONITORS = ("max_density_deviation", "max_escaped", "max_through_wall", "min_dt", "max_courant")


def stability_table(case: Case) -> Table:
    rows = []
    for r in case.runs:
        s, mon = r.summary, r.summary.get("monitors") or {}
        stable = Cell("stable", "pass") if s.get("stable") else Cell(f"UNSTABLE: {s.get('cause')}", "unstable")
        where = s.get("where") or {}
        other = "; ".join(f"{k} {fmt(v)}" for k, v in mon.items() if k not in _MONITORS)
        rows.append((r.label, stable, fmt(where) if where else "", fmt(mon.get("max_density_deviation")),
                     fmt(mon.get("max_escaped")), fmt(mon.get("max_through_wall")), fmt(mon.get("min_dt")),
                     fmt(mon.get("max_courant")), other, fmt(s.get("n_steps")), fmt(s.get("wall_time_s"), 3),
                     fmt(s.get("particle_steps_per_s"), 3)))
    return Table(("run", "stable", "where", "max |rho/rho0 - 1|", "max escaped", "max through wall", "min dt [s]",
                  "max Courant", "other monitors", "steps", "wall [s]", "particle-steps/s"), tuple(rows),
                 caption="Monitors' maxima over the run (SPH: density, escaped and through-wall particles, "
                         "time step; OpenFOAM: Courant number).")


def missing_blocks(case: Case) -> list:
    rows = tuple((SOLVER_LABEL.get(m.solver, m.solver), m.preset or "", m.resolution or "all",
                  missing(), m.why) for m in case.missing)
    out = [Table(("solver", "preset", "resolution", "status", "why"), rows)]
    if case.scene == "hydraulic-jump" and not case.runs:
        out.append(Bullets(("Flow rate, d1/d2, Fr1/Fr2, jump-toe and roller statistics, spectra of the "
                            "free-surface fluctuation (Strouhal number vs Chachereau & Chanson) and the "
                            "standard-deviation profile are shown once the case has runs.",)))
    return out
