"""Running OpenFOAM programs in a case folder: utilities, and the solver under watch.

* `run_utility` runs a utility (gmshToFoam, setFields, decomposePar, ...) to
  ``<case>/log.<name>`` and raises `FoamRunError` with a one-line cause (the FATAL
  ERROR message, or the exit code) when it fails or is missing.
* `run_solver` runs the solver serially or as ``mpirun -np N <solver> -parallel``
  (after decomposePar), streaming its output to ``<case>/log.<solver>`` through a
  `LogMonitor`; a blow-up (Courant number, time-step collapse, NaN) or a wall-clock
  limit stops it (SIGTERM to the process group it was started in, then SIGKILL), and a
  crash is reported as one line with the last time reached. It returns a `SolverRun`
  (wall and CPU time of all the solver's processes, steps, stability, cause).

All programs run with `foam_env()` (WM_PROJECT_DIR set) in their own session, so the
runner can stop exactly the processes it started.
"""
from __future__ import annotations

import math
import os
import resource
import signal
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from foam_cases.env import OpenFOAMMissing, foam_env, mpirun_command, require
from foam_cases.monitor import LogMonitor


class FoamRunError(RuntimeError):
    """An OpenFOAM utility failed; the message is one line, `log` the full output."""

    def __init__(self, message: str, log: Path | None = None):
        super().__init__(message)
        self.log = log


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def _stop(proc: subprocess.Popen, grace: float = 5.0) -> None:
    """SIGTERM, then SIGKILL, to the process group of `proc` (which we started)."""
    for sig in (signal.SIGTERM, signal.SIGKILL):
        if proc.poll() is not None:
            return
        try:
            os.killpg(proc.pid, sig)
        except ProcessLookupError:
            return
        try:
            proc.wait(timeout=grace)
            return
        except subprocess.TimeoutExpired:
            continue


def run_utility(case: str | Path, program: str, args: list[str] = (), *,
                log_name: str | None = None, timeout: float = 600.0,
                parallel: int = 1) -> Path:
    """Run ``program -case <case> args`` (with ``mpirun -np N ... -parallel`` when
    parallel > 1); the log goes to ``<case>/log.<log_name or program>``. Returns the
    log path; FoamRunError (one line) when it fails, times out or is missing."""
    case = Path(case)
    log = case / f"log.{log_name or program}"
    env = foam_env()
    try:
        cmd = [require(program, env), "-case", str(case), *args]
        if parallel > 1:
            cmd = mpirun_command(parallel, env) + cmd + ["-parallel"]
    except OpenFOAMMissing as exc:
        raise FoamRunError(str(exc)) from None
    with open(log, "w") as out:
        proc = subprocess.Popen(cmd, cwd=case, env=env, stdout=out, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True)
        try:
            rc = proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            _stop(proc)
            raise FoamRunError(f"{program} did not finish within {timeout:g} s (see {log})", log)
    if rc != 0:
        mon = LogMonitor()
        with open(log, errors="replace") as f:
            for line in f:
                mon.feed(line)
        what = mon.fatal or (f"killed by signal {-rc}" if rc < 0 else f"exit code {rc}")
        raise FoamRunError(f"{program} failed: {what} (see {log})", log)
    return log


@dataclass
class SolverRun:
    """Outcome of one solver run."""

    stable: bool
    cause: str  # '' when the run reached its end time
    t_end: float  # last simulated time reached [s] (nan before the first step)
    n_steps: int
    wall_time_s: float
    cpu_time_s: float  # user + system of all the solver's processes
    max_courant: float
    log_path: Path
    returncode: int | None
    monitors: dict = field(default_factory=dict)  # LogMonitor.monitors(): Courant, continuity, alpha


def _progress_line(label: str, mon: LogMonitor, end_time: float, elapsed: float) -> str:
    t = 0.0 if math.isnan(mon.time) else mon.time
    frac = min(max(t / end_time, 0.0), 1.0)
    eta = elapsed * (1.0 - frac) / frac if frac > 0 else math.nan
    eta_text = "?" if math.isnan(eta) else f"{eta:.0f} s"
    return (f"{label}: t = {t:.4g} / {end_time:.4g} s ({100 * frac:.0f} %), {mon.steps} steps, "
            f"{mon.steps / elapsed if elapsed > 0 else 0:.0f} steps/s, ETA {eta_text}")


def run_solver(case: str | Path, *, end_time: float, solver: str = "interFoam",
               n_procs: int = 1, co_limit: float = math.inf, dt_min: float = 0.0,
               timeout: float | None = None, poll: float = 0.2,
               progress: bool = False, label: str = "interFoam",
               progress_every: float = 2.0, append: bool = False) -> SolverRun:
    """Run `solver` in `case` to `end_time` under a `LogMonitor` (see module docstring).

    The run is stable when the solver printed its End line, exited with 0, reached
    end_time (to 1e-9 relative, or within half a fixed step) and no blow-up was seen.
    `timeout` is a wall-clock limit in seconds (None: none). progress: a status line
    (simulated time, steps/s, ETA) on stderr every `progress_every` seconds. append: the
    log goes on after what it holds (a restarted run, `foam_cases.controlled`).
    """
    case = Path(case)
    log = case / f"log.{solver}"
    env = foam_env()
    mon = LogMonitor(co_limit=co_limit, dt_min=dt_min)
    try:
        cmd = [require(solver, env), "-case", str(case)]
        if n_procs > 1:
            cmd = mpirun_command(n_procs, env) + cmd + ["-parallel"]
    except OpenFOAMMissing as exc:
        log.write_text(f"{exc}\n")
        return SolverRun(False, str(exc), math.nan, 0, 0.0, 0.0, 0.0, log, None)

    cpu0 = _children_cpu()
    wall0 = time.perf_counter()
    with open(log, "a" if append else "w") as out:
        proc = subprocess.Popen(cmd, cwd=case, env=env, stdout=subprocess.PIPE,
                                stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                text=True, errors="replace", bufsize=1,
                                start_new_session=True)

        def pump() -> None:
            for line in proc.stdout:
                out.write(line)
                mon.feed(line)

        reader = threading.Thread(target=pump, daemon=True)
        reader.start()
        limit = ""
        shown = wall0
        while proc.poll() is None:
            if mon.abort:
                break
            now = time.perf_counter()
            if progress and now - shown >= progress_every:
                print(_progress_line(label, mon, end_time, now - wall0), file=sys.stderr,
                      flush=True)
                shown = now
            if timeout is not None and time.perf_counter() - wall0 > timeout:
                limit = (f"wall-clock limit of {timeout:g} s reached at {mon.time_text()} "
                         f"(end time {end_time:g} s)")
                break
            time.sleep(poll)
        if proc.poll() is None:
            _stop(proc)
        reader.join(timeout=10.0)
        rc = proc.wait()
    wall = time.perf_counter() - wall0
    cpu = _children_cpu() - cpu0
    cause = limit or mon.cause(rc, solver)
    if mon.abort and not limit:
        cause = f"{mon.abort}; stopped at {mon.time_text()}"
    # OpenFOAM stops once t > endTime - deltaT / 2 (a fixed step need not land on it)
    slack = 0.0 if math.isnan(mon.delta_t) else 0.5 * mon.delta_t
    reached = not math.isnan(mon.time) and mon.time >= end_time * (1.0 - 1e-9) - slack
    if not cause and not reached:
        cause = f"{solver} ended at {mon.time_text()} before the end time {end_time:g} s"
    return SolverRun(stable=not cause, cause=cause, t_end=mon.time, n_steps=mon.steps,
                     wall_time_s=wall, cpu_time_s=cpu, max_courant=mon.max_courant,
                     log_path=log, returncode=rc, monitors=mon.monitors())
