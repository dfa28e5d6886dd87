"""Time-series, depth-profile and geometry figures of one case, SPH vs OpenFOAM vs the
references (matplotlib, Agg backend).

Every curve is read from a run's ``probes.csv``; derived curves use the project's one
metrics implementation (`benchmarks.metrics.front_position` with the scene's own
front threshold), so a plot shows the same front the metric judged. A reference is
drawn when the scene judged the run against it (its metric is in the summary): Martin &
Moyce when ``front_error`` is there, Lobovsky's gauges with ``gauge_*_rms``, Stoker's
bore with ``bore_speed``, the DualSPHysics front with ``front_at_0.5s``, rho g (d - z)
with ``pressure_error``.

Style: colour = resolution, line = solver (SPH solid, OpenFOAM dashed), black markers =
experiment, black dotted = analytic.
"""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from benchmarks.analytic import hydrostatic_pressure, ritter_depth, stoker, stoker_depth  # noqa: E402
from benchmarks.metrics import front_position  # noqa: E402
from benchmarks.references import LOBOVSKY_GAUGE_X, LOBOVSKY_H, lobovsky_gauge, martin_moyce  # noqa: E402
from benchmarks.scenes import SCENES  # noqa: E402
from geometry.series import probes_from_meta, read_series  # noqa: E402
from reports.collect import SOLVER_LABEL, Case, Run  # noqa: E402

G = 9.81
RES_COLOUR = {"ci": "#1f77b4", "coarse": "#2ca02c", "medium": "#ff7f0e", "fine": "#d62728"}
SOLVER_STYLE = {"sph": "-", "openfoam": "--"}
DPI = 110


def style(run: Run) -> dict:
    return {"color": RES_COLOUR.get(run.resolution, "#7f7f7f"),
            "linestyle": SOLVER_STYLE.get(run.solver, ":"), "label": run.label, "linewidth": 1.4}


def load_series(run: Run):
    """(meta, t, columns) of a run's probes.csv, or None when it is absent, unreadable or
    has no rows (a run that stopped at its first output: nothing to plot)."""
    path = run.file("probes", "probes.csv")
    try:
        meta, t, cols = read_series(path)
    except (OSError, ValueError):
        return None
    return (meta, t, cols) if t.size else None


def front_of(run: Run, meta, t, cols):
    """Front position x_f(t) [m] by the scene's own threshold; None without a profile."""
    scene = SCENES.get(run.scene)
    prof = next((p for p in probes_from_meta(meta) if type(p).__name__ == "DepthProfile"), None)
    if prof is None or scene is None or not hasattr(scene, "front_threshold"):
        return None
    keys = sorted((k for k in cols if k.startswith(prof.name + ":")), key=lambda k: int(k.rsplit(":", 1)[1]))
    depth = np.stack([cols[k] for k in keys], axis=1)
    x = np.linspace(prof.x0, prof.x1, len(keys))
    return front_position(x, depth, scene.front_threshold(run.params))


def _has(run: Run, metric: str) -> bool:
    return metric in (run.summary.get("metrics") or {})


def _save(fig, files_dir: Path, name: str) -> str:
    files_dir.mkdir(parents=True, exist_ok=True)
    fig.savefig(files_dir / name, dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return name


def front_plot(case: Case, files_dir: Path):
    """Front position against time of every run; None when no run has a depth profile."""
    fig, ax = plt.subplots(figsize=(7, 4.2))
    drawn, notes = 0, []
    mm = any(_has(r, "front_error") for r in case.runs)
    for run in case.runs:
        s = load_series(run)
        if s is None:
            continue
        meta, t, cols = s
        xf = front_of(run, meta, t, cols)
        if xf is None:
            continue
        if mm and _has(run, "front_error"):
            a = run.params["column_width"]
            ax.plot(t * math.sqrt(2 * G / a), xf / a, **style(run))
        else:
            ax.plot(t, xf, **style(run))
        drawn += 1
    if not drawn:
        plt.close(fig)
        return None
    if mm:
        T, Z = martin_moyce()
        ax.plot(T, Z, "ko", ms=4, label="Martin & Moyce (1952)")
        t_max = max((r.summary.get("t_end") or 0.0) * math.sqrt(2 * G / r.params["column_width"])
                    for r in case.runs if _has(r, "front_error"))
        ax.set_xlim(0, 1.15 * t_max if t_max > 0 else None)
        ax.set_ylim(0, 1.15 * float(np.max(Z[T <= 1.15 * t_max], initial=2.0)) + 1)
        ax.set_xlabel("T = t sqrt(2g/a)")
        ax.set_ylabel("Z = x_front / a")
        shifts = [f"{r.label}: dT = {r.summary['metrics']['front_time_shift']['value']:.3g}"
                  for r in case.runs if _has(r, "front_time_shift")]
        notes.append("Experiment unshifted; the metric fits one bounded shift of its time origin "
                     "(" + "; ".join(shifts) + ").")
    else:
        ax.set_xlabel("t [s]")
        ax.set_ylabel("front position x [m]")
    ref = next((r for r in case.runs if _has(r, "bore_speed")), None)
    if ref is not None:
        p = ref.params
        st = stoker(p["column_height"], p["wet_bed_depth"])
        tt = np.linspace(0.0, float(ax.get_xlim()[1]), 50)
        x0 = p.get("gate_x") or p["column_width"]
        ax.plot(tt, x0 + st.bore_speed * tt, "k:", label=f"Stoker bore, S = {st.bore_speed:.3g} m/s")
        notes.append("Stoker: instantaneous removal; the gate is lifted at a finite speed, so the "
                     "bore speed is fitted on 0.15-0.4 s.")
    if any(_has(r, "front_at_0.5s") for r in case.runs):
        ref_run = next(r for r in case.runs if _has(r, "front_at_0.5s"))
        ax.plot([0.5], [ref_run.summary["metrics"]["front_at_0.5s"]["reference"]], "ks", ms=6,
                label="DualSPHysics 5.4 at 0.5 s")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{case.title}: surge front")
    return _save(fig, files_dir, f"{case.key}-front.png"), " ".join(notes)


def gauge_plot(case: Case, files_dir: Path):
    """Depth at every gauge against time; Lobovsky's records when the runs were judged by them."""
    series = [(r, load_series(r)) for r in case.runs]
    series = [(r, s) for r, s in series if s is not None]
    names = []
    for _, (meta, _, _) in series:
        for p in probes_from_meta(meta):
            if type(p).__name__ == "DepthGauge" and p.name not in names:
                names.append(p.name)
    if not names:
        return None
    lob = any(any(k.startswith("gauge_") for k in (r.summary.get("metrics") or {})) for r in case.runs)
    ncol = 2 if len(names) > 1 else 1
    nrow = math.ceil(len(names) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(7 * ncol / 1.4, 3.0 * nrow), squeeze=False)
    H = LOBOVSKY_H
    for ax, name in zip(axes.flat, names):
        for run, (meta, t, cols) in series:
            if name not in cols:
                continue
            if lob and name in LOBOVSKY_GAUGE_X:
                ax.plot(t * math.sqrt(G / H), cols[name] / H, **style(run))
            else:
                ax.plot(t, cols[name], **style(run))
        if lob and name in LOBOVSKY_GAUGE_X:
            T, h = lobovsky_gauge(name)
            ax.plot(T, h, "k.", ms=2, label="Lobovsky et al. (2014)")
            ax.set_xlim(0, 6.5)
            ax.set_xlabel("T = t sqrt(g/H)")
            ax.set_ylabel("h / H")
        else:
            ax.set_xlabel("t [s]")
            ax.set_ylabel("depth [m]")
            depth = next((r.params.get("water_depth") for r in case.runs if _has(r, "surface_depth")), None)
            if depth is not None:
                ax.axhline(depth, color="k", linestyle=":", label="still-water depth")
        ax.set_title(f"gauge {name}", fontsize=9)
        ax.grid(alpha=0.3)
    for ax in list(axes.flat)[len(names):]:
        ax.set_visible(False)
    axes.flat[0].legend(fontsize=7)
    fig.suptitle(f"{case.title}: depth at the gauges", fontsize=10)
    fig.tight_layout()
    note = ("Lobovsky: the mean of each gauge's sensor records; the metric is the RMS error "
            "for T <= 6.") if lob else ""
    return _save(fig, files_dir, f"{case.key}-gauges.png"), note


def pressure_plot(case: Case, files_dir: Path):
    """Hydrostatic tank: each sensor's pressure over rho g (d - z) against time."""
    runs = [r for r in case.runs if _has(r, "pressure_error")]
    if not runs:
        return None
    fig, ax = plt.subplots(figsize=(7, 4))
    for run in runs:
        s = load_series(run)
        if s is None:
            continue
        meta, t, cols = s
        d = run.params["water_depth"]
        for k, p in enumerate(pp for pp in probes_from_meta(meta) if type(pp).__name__ == "PressureSensor"):
            kw = style(run) | {"label": run.label if k == 0 else None, "alpha": 0.5 + 0.5 * k / 4}
            ax.plot(t, cols[p.name] / float(hydrostatic_pressure(d - p.z)), **kw)
    tol = runs[0].summary["metrics"]["pressure_error"].get("tolerance") or 0.0
    ax.axhspan(1 - tol, 1 + tol, color="k", alpha=0.08, label=f"tolerance +-{tol:.0%}")
    ax.axhline(1.0, color="k", linestyle=":", label="rho g (d - z)")
    ax.set_ylim(0.8, 1.2)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("p / (rho g (d - z))")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"{case.title}: pressure at the sensors (0.1, 0.3, 0.5, 0.7 of the depth)")
    return (_save(fig, files_dir, f"{case.key}-pressure.png"),
            "The metric is the time mean over the last half of the run.")


def profile_plot(case: Case, files_dir: Path, n_times: int = 4):
    """Depth profiles h(x) at a few common times; Ritter (dry bed) or Stoker (wet bed)
    while the shallow-water solution applies (the rarefaction has not reached the back
    wall)."""
    loaded = []
    for run in case.runs:
        s = load_series(run)
        if s is None:
            continue
        meta, t, cols = s
        prof = next((p for p in probes_from_meta(meta) if type(p).__name__ == "DepthProfile"), None)
        if prof is not None:
            loaded.append((run, prof, t, cols))
    if not loaded:
        return None
    t_end = min(t[-1] for _, _, t, _ in loaded)
    times = np.linspace(0.0, t_end, n_times + 1)[1:]
    fig, axes = plt.subplots(n_times, 1, figsize=(7.5, 2.0 * n_times), sharex=True)
    for ax, tk in zip(np.atleast_1d(axes), times):
        for run, prof, t, cols in loaded:
            i = int(np.argmin(np.abs(t - tk)))
            keys = sorted((k for k in cols if k.startswith(prof.name + ":")), key=lambda k: int(k.rsplit(":", 1)[1]))
            x = np.linspace(prof.x0, prof.x1, len(keys))
            ax.plot(x, [cols[k][i] for k in keys], **style(run))
        p = loaded[0][0].params
        h0, x0 = p.get("column_height"), p.get("column_width")
        if h0 and x0 and tk < x0 / math.sqrt(G * h0):
            x = np.linspace(loaded[0][1].x0, loaded[0][1].x1, 400)
            if p.get("wet_bed_depth", 0.0) > 0:
                ax.plot(x, stoker_depth(x, tk, h0, p["wet_bed_depth"], x0=p.get("gate_x") or x0), "k:",
                        label="Stoker (shallow water)")
            else:
                ax.plot(x, ritter_depth(x, tk, h0, x0=x0), "k:", label="Ritter (shallow water)")
        ax.set_ylabel("depth [m]")
        ax.text(0.99, 0.9, f"t = {tk:.3g} s", transform=ax.transAxes, ha="right", va="top", fontsize=8)
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(fontsize=7, loc="upper right", bbox_to_anchor=(0.85, 1.0))
    np.atleast_1d(axes)[-1].set_xlabel("x [m]")
    fig.suptitle(f"{case.title}: depth profiles (clear-water depth)", fontsize=10)
    fig.tight_layout()
    return (_save(fig, files_dir, f"{case.key}-profiles.png"),
            "Nearest output time of each run to the time shown. Shallow-water solutions are drawn "
            "only before the rarefaction reaches the back wall (t < column width / sqrt(g H)).")


def geometry_plot(case: Case, files_dir: Path):
    """The scene's gmsh geometry (water, walls, gates, probes), rebuilt from the first
    run's parameters with the scene's own builder (no mesh)."""
    scene = SCENES.get(case.scene)
    if scene is None or not case.runs:
        return None
    try:
        geo = scene.build_geometry(case.runs[0].params, None)
    except Exception as err:  # noqa: BLE001 - a figure is not worth failing the report for
        return None, f"geometry picture not drawn: {err}"
    fig, ax = plt.subplots(figsize=(7, 3.2))
    colours = {"water": "#6fa8dc", "air": "#f3f6fa", "solid": "#999999"}
    for reg in geo.regions:
        poly = np.vstack([reg.polygon, reg.polygon[:1]])
        ax.fill(poly[:, 0], poly[:, 1], color=colours.get(str(reg.kind), "#eee"), alpha=0.9,
                label=f"{reg.kind}: {reg.name}")
    for b in geo.boundaries:
        ax.plot(b.points[:, 0], b.points[:, 1], lw=2, label=f"{b.kind}: {b.name}")
    for p in geo.probes:
        kind = type(p).__name__
        if kind == "DepthGauge":
            ax.plot([p.x, p.x], [p.z_bed, p.z_top], "k--", lw=0.8)
            ax.text(p.x, p.z_top, p.name, fontsize=7, ha="center", va="bottom")
        elif kind == "PressureSensor":
            ax.plot(p.x, p.z, "r^", ms=5)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title(f"{case.title}: geometry (both solvers)", fontsize=10)
    return (_save(fig, files_dir, f"{case.key}-geometry.png"),
            "From the scene's gmsh model; dashed: depth gauges, triangles: pressure sensors.")


def case_plots(case: Case, files_dir: Path) -> list[tuple[str | None, str]]:
    """[(image file name or None, caption)] of every figure that applies to the case."""
    out = []
    for fn in (front_plot, gauge_plot, pressure_plot, profile_plot):
        res = fn(case, files_dir)
        if res is not None:
            out.append(res)
    return out


def solver_names(case: Case) -> str:
    return " vs ".join(SOLVER_LABEL[s] for s in case.solvers())
