"""interFoam under a boundary control (`geometry.control`): the run in chunks of
``control.interval``, the boundary moved between them.

interFoam's outlet holds its level through per-face lists (`foam_cases.boundaries`:
prghPressure's p and alpha.water's inletValue under the level), which no function
object changes while it runs. So the run stops at every actuation time (a multiple of
the output interval, so the fields are written there), the control reads the probe
values of every time the chunk wrote (the depth columns, `foam_cases.depth.line_series`,
the values SPH hands it at the same times), the outlet patches' p_rgh and alpha.water
in the last written time take the new level's conditions, and interFoam restarts from
there (``startFrom latestTime``; it reads its time step back from the time's
``uniform/time``). The log is one file across the chunks; steps, times and monitors
are summed (or their extremes taken) over them. Serial runs only (a decomposed case
holds each patch's faces on its processors).
"""
from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
from foamlib import FoamFile

from foam_cases.boundaries import ALPHA, OpenBoundaries, held_level_bcs
from foam_cases.depth import line_series
from geometry.control import OUTLET_LEVEL


def chunk_ends(end_time: float, interval: float) -> list[float]:
    """The times the chunks end at: interval, 2 interval, ..., end_time."""
    k = max(int(math.floor(end_time / interval + 1e-9)), 0)
    ends = [round(i * interval, 12) for i in range(1, k + 1)]
    if not ends or ends[-1] < end_time * (1.0 - 1e-9):
        ends.append(float(end_time))
    return ends


def apply_level(case: Path, time_name: str, patches: list[str], open_: OpenBoundaries,
                level: float) -> None:
    """The held-level conditions of `level` on `patches` in the time folder `time_name`."""
    for patch in patches:
        for field, bc in held_level_bcs(patch, open_, level).items():
            f = FoamFile(case / time_name / field)
            f["boundaryField", patch] = bc


def run_controlled(case: Path, control, run_chunk, *, end_time: float, plan, lines, n_cells: int,
                   patches: list[str], open_: OpenBoundaries):
    """Run the case to end_time in chunks (module docstring). `run_chunk(end, first)`
    runs interFoam to `end` (first: the log is started, else appended) and returns its
    `SolverRun`. Returns the merged `SolverRun` of all chunks."""
    depths = [(d.columns, d.z_bed, d.z_top) for d in plan.depths]
    names = [d.name for d in plan.depths]
    control_dict = FoamFile(case / "system" / "controlDict")
    total, t_done = None, -math.inf
    ends = chunk_ends(end_time, control.interval)
    for k, end in enumerate(ends):
        control_dict["endTime"] = float(end)
        control_dict["startFrom"] = "startTime" if k == 0 else "latestTime"
        run = run_chunk(end, k == 0)
        total = run if total is None else _merged(total, run)
        if not run.stable:
            break
        samples = line_series(case, n_cells, lines, depths, [], [], since=t_done)
        change, last = None, None
        for t, row in zip(samples.t, samples.depth):
            change = control(float(t), dict(zip(names, map(float, row)))) or change
            last = float(t)
        if last is None:
            break
        t_done = last
        if change and k + 1 < len(ends):
            apply_level(case, _time_name(case, last), patches, open_, float(change[OUTLET_LEVEL]))
    control_dict["startFrom"] = "startTime"
    control_dict["endTime"] = float(end_time)
    return total


def _time_name(case: Path, t: float) -> str:
    """The time folder of `t` (the one written closest to it)."""
    best, err = None, math.inf
    for p in case.iterdir():
        try:
            v = float(p.name)
        except ValueError:
            continue
        if p.is_dir() and abs(v - t) < err:
            best, err = p.name, abs(v - t)
    if best is None:
        raise FileNotFoundError(f"no time folder near t = {t:g} s in {case}")
    return best


def _merged(a, b):
    """Two chunks' `SolverRun`s as one: b's end and outcome, summed steps and times,
    the extremes of the monitors (cumulative continuity errors added)."""
    ma, mb = a.monitors or {}, b.monitors or {}

    def pick(key, f):
        vals = [v for v in (ma.get(key), mb.get(key)) if v is not None and not
                (isinstance(v, float) and math.isnan(v))]
        return f(vals) if vals else None

    monitors = {"max_courant": pick("max_courant", max),
                "max_continuity_error": pick("max_continuity_error", max),
                "cumulative_continuity_error": pick("cumulative_continuity_error", sum),
                "alpha_min": pick("alpha_min", min), "alpha_max": pick("alpha_max", max)}
    return replace(b, n_steps=a.n_steps + b.n_steps, wall_time_s=a.wall_time_s + b.wall_time_s,
                   cpu_time_s=a.cpu_time_s + b.cpu_time_s,
                   max_courant=float(np.nanmax([a.max_courant, b.max_courant])), monitors=monitors)
