"""A boundary control, the protocol both solvers run: something (a scene's controller,
`benchmarks.toe_control`) that reads the probes as the run goes and moves a boundary's
held value, as a flume's operator turns the tailwater gate.

The solver calls ``control(t, values)`` at every output time with the probe values it
just sampled (``values``: column name -> value, the common probe format's columns); it
returns None (nothing changes) or a mapping of the boundary values to hold from then on.
Only ``OUTLET_LEVEL`` (the still-water level [m] every held outlet holds) is defined.
A returned value changes only at multiples of ``control.interval`` [s], so a solver that
can change a boundary only between runs (interFoam: a restart from the last written
time) applies it at the same times as one that changes it while it runs (SPH).
``control.initial`` holds the values at t = 0.
"""
from __future__ import annotations

import math
from typing import Mapping, Protocol

OUTLET_LEVEL = "outlet_level"
KNOWN = (OUTLET_LEVEL,)


class BoundaryControl(Protocol):
    interval: float
    initial: Mapping[str, float]

    def __call__(self, t: float, values: Mapping[str, float]) -> Mapping[str, float] | None: ...


def check_control(control, output_interval: float) -> None:
    """ValueError (naming the field) unless `control` fits the protocol: an interval that
    is a whole number (>= 1) of output intervals, and only known boundary values."""
    interval = getattr(control, "interval", None)
    if not (isinstance(interval, (int, float)) and math.isfinite(interval) and interval > 0):
        raise ValueError(f"control interval={interval!r} is not allowed: a finite number of "
                         "seconds > 0")
    ratio = interval / output_interval
    if ratio < 1.0 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
        raise ValueError(f"control interval={interval:g} s is not allowed: a whole number of "
                         f"output intervals ({output_interval:g} s)")
    unknown = sorted(set(getattr(control, "initial", {})) - set(KNOWN))
    if unknown:
        raise ValueError(f"control values {unknown} are not allowed: one of {list(KNOWN)}")
