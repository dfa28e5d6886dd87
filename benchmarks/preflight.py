"""Checks a `spillbench run` makes before anything is compiled or meshed, beside the
scene and solver values (`benchmarks.scenes`): the checkpoint options, the checkpoint a
``--resume`` continues from, and the OpenFOAM programs an OpenFOAM run starts. Each
failure is a `SceneError`: one line naming the field, the value and what is allowed.
"""
from __future__ import annotations

import math
from pathlib import Path

from benchmarks.scenes import RunSpec, SceneError, fail


def checkpoint_interval(raw) -> float | None:
    """``--checkpoint-interval`` [s of wall time] as a float (None: the default)."""
    if raw is None:
        return None
    try:
        value = float(raw)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value >= 0.0):
        fail("--checkpoint-interval", raw, "a number of wall-clock seconds >= 0 (0: no checkpoints)")
    return value


def check_resume(spec: RunSpec, config, out: Path) -> None:
    """The checkpoint in `out` exists, is intact, matches this run's solver settings and
    output interval, and lies before the end time."""
    from sph.checkpoint import CheckpointError, checkpoint_path, fingerprint, read_checkpoint  # noqa: PLC0415

    if spec.solver != "sph":
        fail("--resume", True, "checkpoints exist for --solver sph only")
    try:
        ck = read_checkpoint(checkpoint_path(out), fingerprint(config, spec.output_interval))
    except CheckpointError as err:
        raise SceneError(str(err)) from None
    t = float(ck.header.get("t", math.nan))
    if not t < spec.end_time:
        fail("--end-time", spec.end_time, f"later than the checkpoint's t = {t:g} s to resume from it")


def check_openfoam(spec: RunSpec) -> None:
    """Every OpenFOAM program the run will start is on PATH."""
    from foam_cases.env import INSTALL_HINT, missing_programs  # noqa: PLC0415

    missing = missing_programs(int(spec.solver_options.get("n_procs", 1)))
    if missing:
        raise SceneError(f"--solver='openfoam' is not allowed: OpenFOAM program "
                         f"{', '.join(missing)} not found on PATH; {INSTALL_HINT}")


def preflight(spec: RunSpec, config, out: Path, *, resume: bool, interval) -> float | None:
    """All the checks above for one run; returns the checkpoint interval (None: default)."""
    value = checkpoint_interval(interval)
    if value is not None and spec.solver != "sph":
        fail("--checkpoint-interval", interval, "checkpoints exist for --solver sph only")
    if resume:
        check_resume(spec, config, out)
    if spec.solver == "openfoam":
        from benchmarks.scenes.foam_options import check_foam_options  # noqa: PLC0415

        check_foam_options(spec.solver_options)
        check_openfoam(spec)
    return value
