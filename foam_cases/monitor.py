"""Reading an OpenFOAM solver log while it runs: time reached, steps, Courant, failure cause.

`LogMonitor.feed(line)` is called for every line of a solver's combined stdout/stderr
(interFoam, or mpirun's master output). It tracks

* the simulated time (``Time = ...``), the number of time steps after "Starting time
  loop", the last ``deltaT`` and the largest ``Courant Number ... max``;
* the continuity error of every step (``time step continuity errors : sum local = ...,
  global = ..., cumulative = ...``: the largest |sum local| and the last |cumulative|)
  and the bounds of alpha.water (``Min(alpha.water) = ... Max(alpha.water) = ...``:
  the lowest minimum and the highest maximum over the run) -- `monitors()`;
* a fatal condition, recorded once as `abort` (a one-line cause), which the runner
  uses to stop the process: a Courant number above `co_limit`, a time step below
  `dt_min` (the adaptive step collapsing because velocities blew up), NaN in a
  solver residual, alpha.water leaving [0, 1] by more than `alpha_limit` (or NaN);
* what OpenFOAM said when it died: ``FOAM FATAL ERROR`` / ``FOAM FATAL IO ERROR``
  with the message's first line, a floating point exception (``sigFpe``), a
  segmentation fault (``sigSegv``), Open MPI reporting a rank killed by a signal.

`cause(returncode)` turns all that into a single line with the last time reached.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

_NUM = r"([-+]?(?:\d+\.?\d*(?:[eE][-+]?\d+)?|nan|inf|-nan))"
_TIME = re.compile(r"^Time = " + _NUM + r"\s*$")
_CO = re.compile(r"^Courant Number mean: " + _NUM + r" max: " + _NUM)
_DT = re.compile(r"^deltaT = " + _NUM)
_EXEC = re.compile(r"^ExecutionTime = " + _NUM + r" s\s+ClockTime = " + _NUM + r" s")
_RESIDUAL_NAN = re.compile(r"Solving for .*(Initial residual|Final residual) = -?nan", re.I)
_SIGNAL = re.compile(r"exited on signal (\d+) \(([^)]*)\)")
_CONT = re.compile(r"^time step continuity errors : sum local = " + _NUM + r", global = " + _NUM
                   + r", cumulative = " + _NUM)
_ALPHA = re.compile(r"Min\(alpha\.\w+\) = " + _NUM + r"\s+Max\(alpha\.\w+\) = " + _NUM)


def _float(text: str) -> float:
    try:
        return float(text)
    except ValueError:
        return math.nan


@dataclass
class LogMonitor:
    """State read from a solver log so far (see the module docstring)."""

    co_limit: float = math.inf
    dt_min: float = 0.0
    alpha_limit: float = 0.1  # abort when alpha < -limit or > 1 + limit
    time: float = math.nan  # last "Time = " (the time being / last computed)
    steps: int = 0
    delta_t: float = math.nan
    max_courant: float = 0.0
    max_continuity_error: float = 0.0  # largest |sum local| of a time step
    cumulative_continuity_error: float = 0.0  # |cumulative| at the last step
    alpha_min: float = math.inf
    alpha_max: float = -math.inf
    execution_time: float = math.nan  # the solver's own CPU seconds (master)
    clock_time: float = math.nan
    ended: bool = False  # the "End" line of a normal finish
    abort: str = ""  # set once when the run must be stopped
    fatal: str = ""  # what OpenFOAM printed when it died
    _in_loop: bool = False
    _fatal_pending: bool = False
    _fatal_head: str = ""
    lines: int = field(default=0, repr=False)

    def _set_abort(self, reason: str) -> None:
        if not self.abort:
            self.abort = reason

    def feed(self, line: str) -> None:
        self.lines += 1
        s = line.strip()
        if self._fatal_pending:
            if s:
                self.fatal = f"{self._fatal_head}: {s}"
                self._fatal_pending = False
            return
        if s.startswith("--> FOAM FATAL"):
            self._fatal_head = s[4:].rstrip(": ").strip()
            self._fatal_pending = True
            return
        if s == "Starting time loop":
            self._in_loop = True
            return
        if s == "End":
            self.ended = True
            return
        m = _TIME.match(s)
        if m:
            self.time = _float(m.group(1))
            if self._in_loop:
                self.steps += 1
            return
        m = _CO.match(s)
        if m:
            co = _float(m.group(2))
            if math.isnan(co):
                self._set_abort(f"Courant number is NaN after t = {self.time:.6g} s")
            else:
                self.max_courant = max(self.max_courant, co)
                if co > self.co_limit:
                    self._set_abort(f"Courant number blew up (max Co = {co:.3g} > "
                                    f"{self.co_limit:.3g}) after t = {self.time:.6g} s")
            return
        m = _DT.match(s)
        if m:
            self.delta_t = _float(m.group(1))
            if self._in_loop and not math.isnan(self.delta_t) and self.delta_t < self.dt_min:
                self._set_abort(f"time step collapsed (deltaT = {self.delta_t:.3g} s < "
                                f"{self.dt_min:.3g} s: velocities blew up) after "
                                f"t = {self.time:.6g} s")
            return
        m = _CONT.match(s)
        if m:
            local, cumulative = _float(m.group(1)), _float(m.group(3))
            if math.isnan(local):
                self._set_abort(f"continuity error is NaN at t = {self.time:.6g} s")
            else:
                self.max_continuity_error = max(self.max_continuity_error, abs(local))
                self.cumulative_continuity_error = abs(cumulative)
            return
        m = _ALPHA.search(s)
        if m:
            lo, hi = _float(m.group(1)), _float(m.group(2))
            if math.isnan(lo) or math.isnan(hi):
                self._set_abort(f"alpha.water is NaN at t = {self.time:.6g} s")
                return
            self.alpha_min, self.alpha_max = min(self.alpha_min, lo), max(self.alpha_max, hi)
            if lo < -self.alpha_limit or hi > 1.0 + self.alpha_limit:
                self._set_abort(f"alpha.water unbounded (min {lo:.3g}, max {hi:.3g}, allowed "
                                f"[{-self.alpha_limit:g}, {1 + self.alpha_limit:g}]) at t = {self.time:.6g} s")
            return
        m = _EXEC.match(s)
        if m:
            self.execution_time = _float(m.group(1))
            self.clock_time = _float(m.group(2))
            return
        if _RESIDUAL_NAN.search(s):
            self._set_abort(f"NaN in the solution (a solver residual) at t = {self.time:.6g} s")
            return
        low = s.lower()
        if low.startswith("trapfpe") or low.startswith("setnan"):
            return  # the banner saying traps are enabled, not an exception
        if "sigfpe" in low or "floating point exception" in low:
            self.fatal = self.fatal or "floating point exception (SIGFPE)"
        elif "sigsegv" in low or "segmentation fault" in low:
            self.fatal = self.fatal or "segmentation fault (SIGSEGV)"
        else:
            m = _SIGNAL.search(s)
            if m:
                self.fatal = self.fatal or f"a rank was killed by signal {m.group(1)} ({m.group(2)})"

    def monitors(self) -> dict:
        """The log's monitors' extremes (None where the log had none)."""
        def num(v):
            return v if math.isfinite(v) else None
        return {"max_courant": self.max_courant, "max_continuity_error": self.max_continuity_error,
                "cumulative_continuity_error": self.cumulative_continuity_error,
                "alpha_min": num(self.alpha_min), "alpha_max": num(self.alpha_max)}

    def time_text(self) -> str:
        return "before the first time step" if math.isnan(self.time) else f"t = {self.time:.6g} s"

    def cause(self, returncode: int | None, program: str = "interFoam") -> str:
        """One line saying why the run did not finish ('' if it did)."""
        if self.abort:
            return self.abort
        if self.fatal:
            return f"{program}: {self.fatal} at {self.time_text()}"
        if returncode not in (0, None):
            if returncode < 0:
                return f"{program} was killed by signal {-returncode} at {self.time_text()}"
            return f"{program} exited with code {returncode} at {self.time_text()}"
        if not self.ended:
            return f"{program} stopped without its End line at {self.time_text()}"
        return ""


def topo_set_sizes(log_text: str, kind: str) -> dict[str, int]:
    """{set name: size} from topoSet's ``<kind> NAME now size N`` lines (kind: cellSet,
    faceSet, faceZoneSet, ...), the last size of each set."""
    return {m.group(1): int(m.group(2))
            for m in re.finditer(rf"\b{kind}\s+(\S+)\s+now size\s+(\d+)", log_text)}
