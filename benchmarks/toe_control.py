"""The tailwater set to place the jump's toe, as the flume's operator set it.

Chachereau & Chanson (2011) placed the toe 1.5 m downstream of the gate by adjusting
the tailwater gate at the flume's end; the measured d2 is what that took. A model held
at the measured d2 leaves the toe wherever its own jet decay puts it, so toe and d2
cannot both be compared. `ToeController` does what the operator did: it moves the
level the outlet holds (`geometry.control.OUTLET_LEVEL`) until the toe sits at its
target, and the d2 the model then needs is its result.

Control law (a PI controller on the filtered toe position, actuated every `interval`):

    e = x_f - x_target,   L = L0 + K_p (e + (1 / T_i) sum e interval),   L in [L_lo, L_hi]

x_f: the toe (`benchmarks.metrics.toe_position` on one sample of the toe profile, the
same definition as the metrics) low-pass filtered over `filter_time`; positive e (toe
downstream of its target) raises the tailwater.

The plant. A jump whose tailwater is dL above its conjugate depth runs upstream at w
with Fr1 + w / sqrt(g d1) the Froude number that conjugates d2 + dL, and d2 / d1 ~
sqrt(2) Fr1 (Fr1 >> 1; Chanson 2004, eq. 4.4) gives w ~ k' dL, k' = sqrt(g / (2 d1)):
an integrating process, the toe's speed proportional to the level error, seen after a
dead time theta -- the level's long wave travelling from the outlet up to the toe,
(x_out - x_target) / (sqrt(g d2) - q / d2) (`wave_delay`), plus the filter's lag and half
an actuation interval:

    theta = wave_delay + filter_time + interval / 2.

The tuning is Skogestad's SIMC rule for an integrating process with dead time
(Skogestad 2003, J. Process Control 13, 291-309; the SIMC rules) with the closed-loop time
tau_c = theta (its choice for robustness):

    K_p = 1 / (k' (tau_c + theta)),   T_i = 4 (tau_c + theta).

Measured on the four case-5 runs of 2026-12-23 (20 s, the level moved every 0.5 s, the
toe speed against the level fitted with a dead time and a lag): k' = 10.8-11.8 1/s in
SPH (both layouts) and interFoam's tank layout (the estimate: 10.5), 21.5 1/s in
interFoam's inflow layout, dead time + lag 0.75-2.25 s. The previous tuning (K_p =
1 / (4 k'), T_i = 12 s) left that last plant a phase margin of 14 deg and a gain margin
of 1.3: its toe swung by 0.30 m (std) with a 10-12 s period. SIMC with theta = 2.75 s
(case 5: a 2.0 s wave delay) gives the four fitted plants phase margins of 33-66 deg and
gain margins of 2.0-7.6; interFoam's inflow run under it swung half as far (toe std 0.13
m over its last 5 s), but one slow cycle took its 20 s (the loop's time is about
2 theta + T_i). The integral stops accumulating while the level is clamped
(anti-windup). Before `start` (the jump still forming) the level stays at L0.
"""
from __future__ import annotations

import math
from typing import Mapping

import numpy as np

from benchmarks.metrics import toe_position
from geometry.control import OUTLET_LEVEL

G = 9.81
SIMC_INTEGRAL = 4.0  # T_i = SIMC_INTEGRAL (tau_c + theta) (Skogestad 2003)
FILTER_TIME = 0.5  # s: the toe's low-pass filter (its std is about 0.1 m at 1-2 Hz)
INTERVAL = 0.5  # s between level changes (interFoam restarts this often)
START = 2.0  # s: the level stays at L0 while the jump forms


class ToeController:
    """A `geometry.control.BoundaryControl` that places the toe at `target` [m] by the
    outlet level (module docstring). `stations` [m]: x of the toe profile's columns
    `columns`; `threshold` [m]: the depth that marks the toe ((d1 + d2) / 2, the
    metrics'); `level0` [m]: the level at t = 0; `d1` [m]: the supercritical depth the
    gain is made for; `bounds`: (lowest, highest) level allowed; `wave_delay` [s]: the
    level's travel time from the outlet to the target (`wave_delay`). `tau_c` [s]: the
    closed-loop time (default: the dead time theta, SIMC's choice)."""

    def __init__(self, stations, columns, threshold: float, target: float, level0: float,
                 d1: float, bounds: tuple[float, float], *, wave_delay: float,
                 tau_c: float | None = None, filter_time: float = FILTER_TIME,
                 interval: float = INTERVAL, start: float = START):
        self.stations = np.asarray(stations, float)
        self.columns = tuple(columns)
        if self.stations.size != len(self.columns) or self.stations.size < 2:
            raise ValueError(f"toe control: {self.stations.size} stations for "
                             f"{len(self.columns)} columns (>= 2 each, as many)")
        self.threshold, self.target = float(threshold), float(target)
        self.level0, self.bounds = float(level0), (float(bounds[0]), float(bounds[1]))
        if not self.bounds[0] <= self.level0 <= self.bounds[1]:
            raise ValueError(f"toe control: level0={level0:g} m outside the bounds {bounds}")
        if not (math.isfinite(wave_delay) and wave_delay >= 0.0):
            raise ValueError(f"toe control: wave_delay={wave_delay!r} s is not allowed: a finite "
                             "number >= 0")
        self.dead_time = wave_delay + filter_time + 0.5 * interval
        closed = self.dead_time if tau_c is None else float(tau_c)
        self.gain = math.sqrt(2.0 * d1 / G) / (closed + self.dead_time)  # 1 / (k' (tau_c + theta))
        self.integral_time = SIMC_INTEGRAL * (closed + self.dead_time)
        self.filter_time, self.interval, self.start = filter_time, interval, start
        self.initial = {OUTLET_LEVEL: self.level0}
        self.level = self.level0
        self._x = math.nan  # filtered toe
        self._t = math.nan  # last sample time
        self._sum = 0.0  # sum of e * interval
        self._next = start
        self.t, self.toe, self.toe_filtered, self.levels = [], [], [], []

    def __call__(self, t: float, values: Mapping[str, float]) -> Mapping[str, float] | None:
        depth = np.array([values[c] for c in self.columns], float)[None, :]
        x = float(toe_position(self.stations, depth, self.threshold)[0])
        if math.isfinite(x):
            if not math.isfinite(self._x):
                self._x = x
            else:
                dt = max(t - self._t, 0.0)
                self._x += (x - self._x) * dt / (self.filter_time + dt)
        self._t = t
        changed = None
        if t >= self._next - 1e-9 and math.isfinite(self._x):
            self._next += self.interval * max(1, math.floor((t - self._next) / self.interval + 1e-9) + 1)
            e = self._x - self.target
            total = self._sum + e * self.interval
            level = self.level0 + self.gain * (e + total / self.integral_time)
            clamped = min(max(level, self.bounds[0]), self.bounds[1])
            if clamped == level:
                self._sum = total  # anti-windup: no accumulation against a bound
            self.level = clamped
            changed = {OUTLET_LEVEL: self.level}
        self.t.append(t)
        self.toe.append(x)
        self.toe_filtered.append(self._x)
        self.levels.append(self.level)
        return changed

    def history(self) -> dict[str, np.ndarray]:
        """Per output: time, the toe it saw, the filtered toe and the level held after it."""
        return {"t": np.array(self.t), "toe": np.array(self.toe),
                "toe_filtered": np.array(self.toe_filtered), OUTLET_LEVEL: np.array(self.levels)}


def wave_delay(x_outlet: float, target: float, d2: float, q: float) -> float:
    """Travel time [s] of the tailwater's long wave from the outlet at x_outlet up to the
    toe's target: (x_outlet - target) / (sqrt(g d2) - q / d2), the wave's speed against a
    subcritical flow of depth d2 and unit discharge q (Fr2 < 1)."""
    speed = math.sqrt(G * d2) - q / d2
    if not speed > 0.0:
        raise ValueError(f"toe control: the tailwater d2={d2:g} m with q={q:g} m2/s is "
                         "supercritical: no wave travels up from the outlet")
    return max(x_outlet - target, 0.0) / speed
