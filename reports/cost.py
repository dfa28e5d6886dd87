"""Error against run time: for each metric of a case with an error, |error| of each
solver at each resolution against its wall time and its CPU time (log axes), the
particle or cell count by each point, and a table of the same numbers. Drawn when the
case has runs at two resolutions or more."""
from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter  # noqa: E402

from benchmarks.scenes.base import RESOLUTIONS  # noqa: E402
from reports.collect import SOLVER_LABEL, Case  # noqa: E402
from reports.doc import Table, fmt  # noqa: E402
from reports.plots import DPI, RES_COLOUR  # noqa: E402

MARKER = {"sph": "o", "openfoam": "s"}


def error_metrics(case: Case) -> list[str]:
    names = []
    for r in case.runs:
        for name, m in (r.summary.get("metrics") or {}).items():
            if m.get("error") is not None and name not in names:
                names.append(name)
    return names


def points(case: Case, metric: str) -> dict[str, list[tuple]]:
    """{solver: [(resolution, count, wall s, cpu s, |error|, tolerance, unit)]}, coarsest
    first (by particle / cell count: a resolution given by its spacing sorts among the
    named ones)."""
    out: dict[str, list[tuple]] = {}
    for r in case.runs:
        m = (r.summary.get("metrics") or {}).get(metric)
        if not m or m.get("error") is None or not r.summary.get("stable", False):
            continue
        out.setdefault(r.solver, []).append(
            (r.resolution, r.count, r.summary.get("wall_time_s"), r.summary.get("cpu_time_s"),
             abs(float(m["error"])), m.get("tolerance"), m.get("unit", "")))
    for v in out.values():
        v.sort(key=lambda p: (p[1] if p[1] is not None else math.inf,
                              RESOLUTIONS.index(p[0]) if p[0] in RESOLUTIONS else len(RESOLUTIONS)))
    return out


def applies(case: Case) -> bool:
    return len(case.resolutions()) >= 2


def cost_plot(case: Case, files_dir: Path):
    """One row per metric, columns: wall time, CPU time. None if nothing to draw."""
    metrics = [m for m in error_metrics(case) if any(len(v) for v in points(case, m).values())]
    if not metrics:
        return None
    fig, axes = plt.subplots(len(metrics), 2, figsize=(10, 3.2 * len(metrics)), squeeze=False)
    for row, metric in zip(axes, metrics):
        pts = points(case, metric)
        for col, (ax, idx, xlabel) in enumerate(zip(row, (2, 3), ("wall time [s]", "CPU time [s]"))):
            for solver, ps in pts.items():
                xs = [p[idx] for p in ps]
                ys = [max(p[4], 1e-12) for p in ps]
                ax.plot(xs, ys, "-", color="0.6", lw=0.8)
                for p, x, y in zip(ps, xs, ys):
                    ax.plot(x, y, MARKER.get(solver, "^"), color=RES_COLOUR.get(p[0], "k"), ms=7,
                            label=f"{SOLVER_LABEL.get(solver, solver)} {p[0]}")
                    ax.annotate(f"{p[1]:,}", (x, y), textcoords="offset points", xytext=(5, 4), fontsize=7)
            tol = next((p[5] for ps in pts.values() for p in ps if p[5] is not None), None)
            if tol:
                ax.axhline(tol, color="k", linestyle=":", lw=0.8, label="tolerance")
            _log_axes(ax)
            ax.set_xlabel(xlabel)
            unit = next((p[6] for ps in pts.values() for p in ps), "")
            ax.set_ylabel(f"|{metric}| [{unit}]")
            ax.grid(alpha=0.3, which="both")
            if col == 0:
                ax.legend(fontsize=7)
    fig.suptitle(f"{case.title}: error against run time (numbers: particles / cells)", fontsize=10)
    fig.tight_layout()
    files_dir.mkdir(parents=True, exist_ok=True)
    name = f"{case.key}-cost.png"
    fig.savefig(files_dir / name, dpi=DPI, bbox_inches="tight")
    plt.close(fig)
    return name


def _log_axes(ax) -> None:
    """Log axes spanning at least a factor 4 around the data, ticks at 1, 2, 5 x 10^k
    labelled with plain numbers (matplotlib's default labels pile up on short ranges)."""
    for axis, get, put in ((ax.xaxis, ax.get_xlim, ax.set_xlim), (ax.yaxis, ax.get_ylim, ax.set_ylim)):
        (ax.set_xscale if axis is ax.xaxis else ax.set_yscale)("log")
        lo, hi = get()
        mid = (lo * hi) ** 0.5
        if hi / lo < 4:
            put(mid / 2, mid * 2)
        axis.set_major_locator(LogLocator(base=10, subs=(1.0, 2.0, 5.0)))
        axis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:.3g}"))
        axis.set_minor_formatter(NullFormatter())


def cost_table(case: Case) -> Table:
    rows = []
    for metric in error_metrics(case):
        for solver, ps in points(case, metric).items():
            for res, count, wall, cpu, err, tol, unit in ps:
                rows.append((metric, SOLVER_LABEL.get(solver, solver), res, fmt(count), fmt(wall, 3),
                             fmt(cpu, 3), fmt(err), fmt(tol), unit))
    return Table(("metric", "solver", "resolution", "particles / cells", "wall [s]", "CPU [s]",
                  "|error|", "tolerance", "unit"), tuple(rows),
                 caption="Stable runs only; wall time includes numba compilation (SPH) and meshing (OpenFOAM).")
