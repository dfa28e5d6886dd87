"""Metrics: one implementation for both solvers.

Every number that decides "which solver is closer" is computed here, from the probe
series both solvers write in the same format (`geometry.series`). Pure numpy; each
function's docstring is the metric's definition (the report quotes it).

Conventions: times in seconds (or a consistent dimensionless time), arrays 1-D unless a
docstring says otherwise, time arrays strictly increasing. A metric that cannot be
computed from the data it is given raises ValueError saying why, rather than returning
a number that looks meaningful.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np


# --------------------------------------------------------------------------------------
# Result record
# --------------------------------------------------------------------------------------
def _plain(v):
    """numpy scalars -> Python floats/bools (JSON-friendly); None stays None."""
    if v is None or isinstance(v, (bool, str)):
        return v
    if isinstance(v, np.bool_):
        return bool(v)
    return float(v)


@dataclass(frozen=True)
class Metric:
    """One scalar metric of one run, optionally compared with a reference.

    ``error`` is whatever the metric's definition compares with ``tolerance`` (an
    absolute or relative difference, an RMS, P of Crespo et al.); ``passed`` is
    ``|error| <= tolerance`` when both are known, else None (reported, not judged).
    """

    name: str
    value: float
    reference: float | None = None
    error: float | None = None
    unit: str = ""
    tolerance: float | None = None
    passed: bool | None = None

    @classmethod
    def against(
        cls,
        name: str,
        value: float,
        reference: float,
        unit: str = "",
        tolerance: float | None = None,
        relative: bool = False,
    ) -> "Metric":
        """Metric with ``error = value - reference`` (or ``(value - reference)/|reference|``
        if `relative`) and ``passed = |error| <= tolerance`` when a tolerance is given."""
        error = value - reference
        if relative:
            error = error / abs(reference) if reference != 0 else math.inf
        passed = None if tolerance is None else bool(abs(error) <= tolerance)
        return cls(name, value, reference, error, unit, tolerance, passed)

    def to_dict(self) -> dict:
        """``{value, reference, error, unit, tolerance, passed}`` with plain Python types."""
        return {
            "value": _plain(self.value),
            "reference": _plain(self.reference),
            "error": _plain(self.error),
            "unit": self.unit,
            "tolerance": _plain(self.tolerance),
            "passed": None if self.passed is None else bool(self.passed),
        }


# --------------------------------------------------------------------------------------
# Helpers
# --------------------------------------------------------------------------------------
def _increasing(name: str, t: np.ndarray) -> np.ndarray:
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D array, got shape {t.shape}")
    if t.size > 1 and not np.all(np.diff(t) > 0):
        raise ValueError(f"{name} must be strictly increasing")
    return t


def _model_on_reference(t_model, y_model, t_ref, y_ref, t_max):
    """Reference points inside the overlap (and t <= t_max) and the model there."""
    tm = _increasing("t_model", t_model)
    tr = _increasing("t_ref", t_ref)
    ym = np.asarray(y_model, dtype=float)
    yr = np.asarray(y_ref, dtype=float)
    if ym.shape != tm.shape or yr.shape != tr.shape:
        raise ValueError(
            f"shape mismatch: t_model {tm.shape} / y_model {ym.shape}, "
            f"t_ref {tr.shape} / y_ref {yr.shape}"
        )
    hi = tm[-1] if t_max is None else min(tm[-1], t_max)
    keep = (tr >= tm[0]) & (tr <= hi)
    if not np.any(keep):
        raise ValueError(
            f"no reference point in the overlap [{tm[0]:g}, {hi:g}] of model and reference"
        )
    return tr[keep], np.interp(tr[keep], tm, ym), yr[keep]


# --------------------------------------------------------------------------------------
# Series against a reference
# --------------------------------------------------------------------------------------
def rms_error(t_model, y_model, t_ref, y_ref, t_max: float | None = None) -> float:
    """Root-mean-square difference of a model series from a reference series.

    The model is linearly interpolated (np.interp) onto the reference times t_ref,i that
    lie inside the model's time range and, if given, not after t_max; then
    ``RMS = sqrt( mean_i (y_model(t_ref,i) - y_ref,i)^2 )`` over those points. Reference
    points outside the overlap are ignored (never extrapolated). NaN in the model
    propagates to the result.
    """
    _, ym, yr = _model_on_reference(t_model, y_model, t_ref, y_ref, t_max)
    return float(np.sqrt(np.mean((ym - yr) ** 2)))


class RelativeErrors(NamedTuple):
    """Result of `relative_errors_at`."""

    max_abs: float  # max_i |e_i| over the points with y_ref != 0 [-]
    t: np.ndarray  # the reference times used
    relative: np.ndarray  # e_i = (y_model(t_i) - y_ref,i) / |y_ref,i|; NaN where y_ref = 0


def relative_errors_at(t_model, y_model, t_ref, y_ref, t_max: float | None = None) -> RelativeErrors:
    """Per-point and maximum relative error of a model series at the reference points.

    The reference points are chosen and the model interpolated as in `rms_error`; then
    ``e_i = (y_model(t_i) - y_ref,i) / |y_ref,i|`` (signed: positive means the model is
    ahead/higher) and ``max_abs = max_i |e_i|``. Points where y_ref = 0 have no relative
    error: e_i = NaN there and they are left out of the maximum (ValueError if no point
    is left).
    """
    t, ym, yr = _model_on_reference(t_model, y_model, t_ref, y_ref, t_max)
    rel = np.full_like(yr, np.nan)
    nz = yr != 0.0
    if not np.any(nz):
        raise ValueError("relative_errors_at: every reference value in the overlap is 0")
    rel[nz] = (ym[nz] - yr[nz]) / np.abs(yr[nz])
    return RelativeErrors(float(np.max(np.abs(rel[nz]))), t, rel)


# --------------------------------------------------------------------------------------
# Fronts and bores
# --------------------------------------------------------------------------------------
def front_position(x_stations, depth_profile, threshold: float):
    """Position of the wet/dry front along a depth profile [m].

    Stations x_0 < x_1 < ... < x_{n-1} (downstream order). At each time the front is
    found from the downstream-most station k with ``depth_k >= threshold`` (the "last
    wet" station; an isolated wet station ahead of the main body, e.g. spray, counts):

    * if k is the last station, the front is at x_{n-1} (it has reached the end of the
      profile: the true front may be further);
    * otherwise the front lies between x_k and the first dry station x_{k+1}, where the
      linear interpolant of the depth crosses the threshold:
      ``x_f = x_k + (threshold - d_k) (x_{k+1} - x_k) / (d_{k+1} - d_k)``;
    * if no station is wet, the front is NaN.

    `depth_profile` has shape (n_stations,) -> a float, or (n_times, n_stations) -> an
    array (n_times,). NaN depths count as dry; threshold must be > 0.
    """
    if not threshold > 0.0:
        raise ValueError(f"front_position: threshold must be > 0 [m], got {threshold!r}")
    x = _increasing("x_stations", x_stations)
    d = np.asarray(depth_profile, dtype=float)
    single = d.ndim == 1
    d2 = np.atleast_2d(d)
    if d2.ndim != 2 or d2.shape[1] != x.size:
        raise ValueError(
            f"depth_profile must have shape (n_stations,) or (n_times, n_stations) with "
            f"n_stations = {x.size}, got {d.shape}"
        )
    wet = d2 >= threshold  # NaN >= thr is False: dry
    any_wet = wet.any(axis=1)
    n = x.size
    k = n - 1 - np.argmax(wet[:, ::-1], axis=1)  # downstream-most wet station
    front = np.full(d2.shape[0], np.nan)
    at_end = any_wet & (k == n - 1)
    front[at_end] = x[-1]
    inner = any_wet & (k < n - 1)
    if np.any(inner):
        rows = np.nonzero(inner)[0]
        kk = k[inner]
        dk, dk1 = d2[rows, kk], d2[rows, kk + 1]
        dk1 = np.where(np.isnan(dk1), 0.0, dk1)  # a NaN neighbour counts as dry (depth 0)
        frac = (threshold - dk) / (dk1 - dk)  # dk >= thr > dk1, so dk1 - dk < 0
        front[rows] = x[kk] + frac * (x[kk + 1] - x[kk])
    return float(front[0]) if single else front


def bore_speed(t, x_front, t0: float, t1: float) -> float:
    """Speed of a front or bore [m/s]: least-squares slope of x_front(t) on [t0, t1].

    Fits ``x = a + S t`` to the samples with t0 <= t <= t1 and finite x_front (ordinary
    least squares, all samples equally weighted) and returns S. ValueError if fewer
    than two samples are left.
    """
    t = np.asarray(t, dtype=float)
    x = np.asarray(x_front, dtype=float)
    if t.shape != x.shape or t.ndim != 1:
        raise ValueError(f"t and x_front must be 1-D of one shape, got {t.shape}, {x.shape}")
    keep = (t >= t0) & (t <= t1) & np.isfinite(x)
    if np.count_nonzero(keep) < 2:
        raise ValueError(f"bore_speed: fewer than 2 finite samples in [{t0:g}, {t1:g}]")
    slope, _ = np.polyfit(t[keep], x[keep], 1)
    return float(slope)


# --------------------------------------------------------------------------------------
# Depth statistics and flow rate
# --------------------------------------------------------------------------------------
def ap_statistics(d_model, d_theory) -> tuple[float, float]:
    """Agreement statistics A and P of a set of depths against theory.

    ``A = sqrt( sum_i d_model,i^2 / sum_i d_theory,i^2 )``,
    ``P = sqrt( sum_i (d_model,i - d_theory,i)^2 / sum_i d_theory,i^2 )``;
    perfect agreement gives A = 1, P = 0. A measures the overall level (A < 1: too
    shallow), P the scatter. Crespo et al. (2008), used for d2 in the thesis, paper C,
    eqs. (19)-(20). Both inputs are broadcast together; non-finite values raise
    ValueError (a missing depth must be dealt with by the caller, not dropped here).
    """
    dm, dt = np.broadcast_arrays(np.asarray(d_model, dtype=float), np.asarray(d_theory, dtype=float))
    if dm.size == 0:
        raise ValueError("ap_statistics: no data")
    bad = ~(np.isfinite(dm) & np.isfinite(dt))
    if np.any(bad):
        raise ValueError(f"ap_statistics: {int(bad.sum())} non-finite value(s)")
    s_th = float(np.sum(dt**2))
    if s_th == 0.0:
        raise ValueError("ap_statistics: the theoretical depths are all zero")
    return math.sqrt(float(np.sum(dm**2)) / s_th), math.sqrt(float(np.sum((dm - dt) ** 2)) / s_th)


def flow_rate_mean(t, q, t0: float, t1: float | None = None) -> float:
    """Time-averaged flow rate over [t0, t1] (t1 defaults to the end of the series).

    ``q_mean = (1 / (t1 - t0)) * integral_{t0}^{t1} q(t) dt`` with q linearly
    interpolated between samples (trapezoidal rule; the end points are interpolated,
    so the window need not fall on samples). Units of q (m^3/s, or m^2/s per unit
    width). ValueError if the window is empty or outside the series.
    """
    t = _increasing("t", t)
    q = np.asarray(q, dtype=float)
    if q.shape != t.shape:
        raise ValueError(f"t and q must have one shape, got {t.shape}, {q.shape}")
    t1 = t[-1] if t1 is None else t1
    if not (t[0] <= t0 < t1 <= t[-1]):
        raise ValueError(f"flow_rate_mean: window [{t0:g}, {t1:g}] not inside [{t[0]:g}, {t[-1]:g}]")
    inside = (t > t0) & (t < t1)
    tt = np.concatenate(([t0], t[inside], [t1]))
    qq = np.concatenate(([np.interp(t0, t, q)], q[inside], [np.interp(t1, t, q)]))
    return float(np.sum(0.5 * (qq[1:] + qq[:-1]) * np.diff(tt)) / (t1 - t0))


def momentum_coefficient(t, depth, flow, momentum, t0: float) -> float:
    """Boussinesq momentum coefficient of a section over [t0, end]:

    ``beta = d q_u2 / q^2``,  q = int u dz,  q_u2 = int u^2 dz  (per unit width)

    with d, q and q_u2 the time means (`flow_rate_mean`) of the section's depth [m],
    flow rate [m^2/s] and momentum flux [m^3/s^2] (the ``<section>:momentum`` column of
    both solvers). 1 for a uniform velocity profile; above 1 where the flow is
    concentrated, e.g. the wall jet under a jump's recovering tailwater (Chanson 2004,
    The Hydraulics of Open Channel Flow, 2nd ed., ch. 6; about 1.05 in fully developed
    turbulent open-channel flow)."""
    d, qm, mu = (flow_rate_mean(t, v, t0) for v in (depth, flow, momentum))
    return d * mu / (qm * qm) if qm != 0 else math.nan


def max_water_velocity(t, fraction, water_velocity, t0: float, min_fraction: float = 0.5) -> float:
    """Maximum over a vertical profile of the water's time-mean horizontal velocity.

    At each point the mean velocity of the water over [t0, end] is the ratio of time
    means ``u = <a u> / <a>`` of the water-weighted velocity and the water fraction
    (`geometry.probes.VelocityProfile`: alpha.water in OpenFOAM, the Shepard sum in
    SPH), taken where the water is there at least `min_fraction` of the window on
    average (<a> >= 1/2: below the mean free surface); the profile's maximum is the
    Vmax of the wall jet under a jump (Chanson 2010). `fraction`, `water_velocity`:
    (n_times, n_points). NaN when no point holds water."""
    fraction, water_velocity = np.asarray(fraction, float), np.asarray(water_velocity, float)
    a = np.array([flow_rate_mean(t, fraction[:, i], t0) for i in range(fraction.shape[1])])
    au = np.array([flow_rate_mean(t, water_velocity[:, i], t0) for i in range(fraction.shape[1])])
    wet = a >= min_fraction
    return float(np.max(au[wet] / a[wet])) if np.any(wet) else math.nan


def velocity_decay_rate(x_from_toe, vmax_ratio, d1: float, x_max: float) -> float:
    """The decay constant k of ``Vmax / v1 = exp(-k (x - x1) / d1)`` fitted to the
    stations with 0 < x - x1 <= x_max (least squares on ln(Vmax / v1), through 1 at the
    toe as the correlation is); Chanson (2010), Int. J. Multiphase Flow 36(10), finds
    k = 0.028 (`benchmarks.analytic.chanson_vmax_decay`). NaN with no such station."""
    xi = np.asarray(x_from_toe, float) / d1
    y = np.log(np.asarray(vmax_ratio, float))
    use = (xi > 0.0) & (xi <= x_max / d1) & np.isfinite(y)
    return float(-np.sum(xi[use] * y[use]) / np.sum(xi[use] ** 2)) if np.any(use) else math.nan


def counted_flow_rate(t, volume, t0: float, t1: float | None = None) -> float:
    """Mean flow rate over [t0, t1] from the cumulative volume V(t) of the particles
    counted through a section (sph.flow_count; the thesis's particle counting):
    (V(t1) - V(t0)) / (t1 - t0), V interpolated linearly to the window's ends [m^2/s].
    ValueError if the window is outside the series."""
    t = _increasing("t", t)
    v = np.asarray(volume, float)
    t1 = t[-1] if t1 is None else t1
    if v.shape != t.shape or not (t[0] <= t0 < t1 <= t[-1]):
        raise ValueError(f"counted_flow_rate: window [{t0:g}, {t1:g}] not inside [{t[0]:g}, {t[-1]:g}] "
                         f"or volume shape {v.shape} is not that of t {t.shape}")
    return float((np.interp(t1, t, v) - np.interp(t0, t, v)) / (t1 - t0))


def counted_flows(t, columns, sections, reference: float, t0: float) -> dict[str, "Metric"]:
    """``<section>_count`` metrics (reported, against `reference`) for every section whose
    counted volume ``<section>:volume`` is among `columns`; none for a solver that does
    not count particles."""
    out = {}
    for name in sections:
        volume = columns.get(f"{name}:volume")
        if volume is not None:
            key = f"{name}_count"
            out[key] = Metric.against(key, counted_flow_rate(t, volume, t0), reference, "m2/s", None,
                                      relative=True)
    return out


def balance_flows(t, columns, sections, t0: float) -> tuple[dict[str, float], str]:
    """The mean flow [m^2/s] over [t0, end] through each of `sections` for a continuity
    balance, and which measurement it is: ``"counted"`` -- the time-integrated volume
    through the section, (V(t1) - V(t0)) / (t1 - t0) (`counted_flow_rate`), when the
    series has ``<section>:volume`` for every section (SPH: the particles counted each
    step, sph.flow_count; OpenFOAM: the phase flux summed over the section's faces each
    step, foam_cases.sections) -- else ``"sampled"``, the trapezoidal mean of the
    section's flux sampled at the output times (`flow_rate_mean`).

    Why the integrated volumes where they exist: the stored volume changes by exactly
    integral (Q_in - Q_out) dt over the window, which the integrated volumes give to the
    solver's own bookkeeping, while flux samples every output interval alias the
    fluctuations of a wavy tailwater (measured on the interFoam ci jump, docs/jump-and-chute.md)."""
    volumes = [columns.get(f"{name}:volume") for name in sections]
    if all(v is not None for v in volumes):
        return {name: counted_flow_rate(t, v, t0) for name, v in zip(sections, volumes)}, "counted"
    return {name: flow_rate_mean(t, columns[name], t0) for name in sections}, "sampled"


BALANCE_TOLERANCE = 0.02  # |Q_in - Q_out - dV/dt| / q: continuity between two sections


def continuity_balance(name: str, t, columns, inflow: str, outflow: str, storage: float, q: float,
                       t0: float) -> tuple["Metric", str]:
    """Continuity between two sections over [t0, end], (Q_in - Q_out - dV/dt) / q, as the
    Metric `name` within BALANCE_TOLERANCE, the flows by `balance_flows` (counted where
    the solver integrates them), `storage` the dV/dt between the sections [m^2/s]
    (`storage_rate`); and which flows it used ("counted" or "sampled")."""
    flows, basis = balance_flows(t, columns, (inflow, outflow), t0)
    balance = (flows[inflow] - flows[outflow] - storage) / q
    return Metric(name, balance, 0.0, balance, "-", BALANCE_TOLERANCE,
                  bool(abs(balance) <= BALANCE_TOLERANCE)), basis


def storage_rate(t, x_stations, depth_profile, x0: float, x1: float, t0: float,
                 t1: float | None = None) -> float:
    """Mean rate of change of the water stored between two sections over [t0, t1]:

        dV/dt = (V(t1) - V(t0)) / (t1 - t0),   V(t) = integral_{x0}^{x1} d(x, t) dx,

    d the depth profile (trapezoidal rule over the stations, the profile interpolated to
    x0 and x1; V interpolated linearly in time to the window's ends). Per unit width,
    m^2/s. Continuity over the window says Q_in - Q_out = dV/dt: a jump that is still
    moving stores or releases water, and the outflow differs from the inflow by it.
    ValueError for a window or sections outside the series."""
    t = _increasing("t", t)
    x = _increasing("x_stations", x_stations)
    d = np.asarray(depth_profile, float)
    if d.shape != (t.size, x.size):
        raise ValueError(f"depth_profile must have shape (len(t), len(x)) = {(t.size, x.size)}, "
                         f"got {d.shape}")
    t1 = t[-1] if t1 is None else t1
    if not (t[0] <= t0 < t1 <= t[-1]):
        raise ValueError(f"storage_rate: window [{t0:g}, {t1:g}] not inside [{t[0]:g}, {t[-1]:g}]")
    if not (x[0] <= x0 < x1 <= x[-1]):
        raise ValueError(f"storage_rate: sections [{x0:g}, {x1:g}] not inside [{x[0]:g}, {x[-1]:g}]")
    inside = (x > x0) & (x < x1)
    xs = np.concatenate(([x0], x[inside], [x1]))

    def volume(k: int) -> float:
        row = np.nan_to_num(d[k], nan=0.0)
        ds = np.concatenate(([np.interp(x0, x, row)], row[inside], [np.interp(x1, x, row)]))
        return float(np.sum(0.5 * (ds[1:] + ds[:-1]) * np.diff(xs)))

    v = np.array([volume(k) for k in range(t.size)])
    return float((np.interp(t1, t, v) - np.interp(t0, t, v)) / (t1 - t0))


# --------------------------------------------------------------------------------------
# Hydraulic jumps
# --------------------------------------------------------------------------------------
def toe_position(x_stations, depth_profile, threshold: float) -> np.ndarray:
    """Jump-toe position per time [m]: the first x (from upstream) where the depth
    profile exceeds `threshold` (the scene uses (d1 + d2) / 2), the crossing linearly
    interpolated between that station and the one before; x_0 if the first station is
    already deep; NaN if no station is. NaN depths count as dry."""
    x = _increasing("x_stations", x_stations)
    d = np.atleast_2d(np.asarray(depth_profile, float))
    deep = np.nan_to_num(d, nan=0.0) > threshold
    out = np.full(d.shape[0], np.nan)
    for i, row in enumerate(deep):
        if not row.any():
            continue
        k = int(np.argmax(row))
        if k == 0:
            out[i] = x[0]
            continue
        d0, d1 = d[i, k - 1], d[i, k]
        out[i] = x[k - 1] + (threshold - d0) * (x[k] - x[k - 1]) / (d1 - d0)
    return out


class ToeStatistics(NamedTuple):
    mean: float  # [m]
    std: float  # [m]
    drift: float  # least-squares slope over the window [m/s]


def toe_statistics(t, x_toe, t0: float) -> ToeStatistics:
    """Mean, standard deviation and drift (least-squares slope) of the toe position
    over t >= t0, finite samples only; ValueError with fewer than two."""
    t = np.asarray(t, float)
    x = np.asarray(x_toe, float)
    keep = (t >= t0) & np.isfinite(x)
    if np.count_nonzero(keep) < 2:
        raise ValueError(f"toe_statistics: fewer than 2 toe positions after t = {t0:g} s")
    slope = float(np.polyfit(t[keep], x[keep], 1)[0])
    return ToeStatistics(float(np.mean(x[keep])), float(np.std(x[keep])), slope)


def roller_end(x_stations, mean_profile, x_toe: float, d2: float, fraction: float = 0.95) -> float:
    """End of the roller [m]: the first station downstream of the toe where the
    time-mean depth reaches `fraction` of the downstream depth d2 (the surface has
    levelled out); NaN if it never does."""
    x = _increasing("x_stations", x_stations)
    d = np.asarray(mean_profile, float)
    idx = np.nonzero((x > x_toe) & (d >= fraction * d2))[0]
    return float(x[idx[0]]) if idx.size else float("nan")


def quasi_steady_time(t, x_toe, mean: float, band: float) -> float:
    """The earliest time after which the toe stays within `band` of `mean` [s]
    (the jump is quasi-steady from then on); NaN if it is outside at the last sample."""
    t = np.asarray(t, float)
    x = np.asarray(x_toe, float)
    outside = ~(np.abs(x - mean) <= band)
    if outside[-1]:
        return float("nan")
    idx = np.nonzero(outside)[0]
    return float(t[0]) if idx.size == 0 else float(t[idx[-1] + 1])


# --------------------------------------------------------------------------------------
# Free-surface fluctuations
# --------------------------------------------------------------------------------------
UNIFORM_RTOL = 1e-6  # sampling counts as uniform when every step is within this of the mean step


def fluctuation_profile(depth_profile, late_mask) -> np.ndarray:
    """Free-surface fluctuation eta' per station [m] over a statistics window.

    ``eta'_k = sqrt( (1/N) sum_i (d_ik - dbar_k)^2 )``: the standard deviation (population,
    as `toe_statistics`) of the depth d_ik of station k over the N samples i where
    `late_mask` is true, dbar_k their mean. On a horizontal bed the depth's fluctuation
    is the free-surface elevation's, the eta' of Murzyn & Chanson (2009), Exp. Therm.
    Fluid Sci. 33(7) (`benchmarks.analytic.murzyn_chanson_fluctuation`). The probes'
    depth is the clear-water depth (entrained air does not count), not the aerated
    surface an acoustic sensor sees.

    `depth_profile` has shape (n_times, n_stations), `late_mask` is boolean of shape
    (n_times,); returns (n_stations,). A station with a NaN depth in the window gives
    NaN there. ValueError for other shapes or fewer than 2 samples in the window.
    """
    d = np.asarray(depth_profile, dtype=float)
    mask = np.asarray(late_mask)
    if d.ndim != 2:
        raise ValueError(f"fluctuation_profile: depth_profile must be (n_times, n_stations), got {d.shape}")
    if mask.dtype != bool or mask.shape != (d.shape[0],):
        raise ValueError(f"fluctuation_profile: late_mask must be boolean of shape ({d.shape[0]},), "
                         f"got {mask.dtype} {mask.shape}")
    if np.count_nonzero(mask) < 2:
        raise ValueError("fluctuation_profile: fewer than 2 samples in the window (late_mask)")
    return np.std(d[mask], axis=0)


def amplitude_spectrum(t, signal) -> tuple[np.ndarray, np.ndarray]:
    """One-sided amplitude spectrum of a uniformly sampled signal: (frequencies [Hz],
    amplitude [unit of the signal]).

    The least-squares line is removed (the mean, and a slow drift such as a jump toe
    moving through the window, which otherwise fills the lowest bin), the signal
    multiplied by a periodic Hann window
    ``w_i = 0.5 - 0.5 cos(2 pi i / N)`` and transformed (numpy.fft.rfft):
    ``A_k = 2 |X_k| / sum_i w_i`` at ``f_k = k / (N dt)``, k = 0 .. N/2 (the zero bin and,
    for even N, the Nyquist bin are not doubled), so a sine of amplitude a at a bin
    frequency reads A = a there. Resolution 1 / (N dt).

    `t` must be uniformly sampled: strictly increasing with every step within
    UNIFORM_RTOL (1e-6) of the mean step, else ValueError naming `t`; `signal` must be
    finite, of the shape of t, with at least 4 samples (ValueError naming `signal`).
    """
    t = _increasing("t", t)
    y = np.asarray(signal, dtype=float)
    if y.shape != t.shape:
        raise ValueError(f"amplitude_spectrum: t and signal must have one shape, got {t.shape}, {y.shape}")
    if y.size < 4:
        raise ValueError(f"amplitude_spectrum: signal has {y.size} samples, at least 4 are needed")
    if not np.all(np.isfinite(y)):
        raise ValueError(f"amplitude_spectrum: signal has {int(np.count_nonzero(~np.isfinite(y)))} "
                         "non-finite value(s)")
    dt = np.diff(t)
    step = float(np.mean(dt))
    if np.max(np.abs(dt - step)) > UNIFORM_RTOL * step:
        raise ValueError(f"amplitude_spectrum: t is not uniformly sampled (steps {dt.min():.6g} to "
                         f"{dt.max():.6g} s); the FFT needs one time step")
    n = y.size
    w = 0.5 - 0.5 * np.cos(2.0 * np.pi * np.arange(n) / n)
    trend = np.polyval(np.polyfit(t - t[0], y, 1), t - t[0])
    amp = np.abs(np.fft.rfft((y - trend) * w)) / np.sum(w)
    amp[1:] *= 2.0
    if n % 2 == 0:
        amp[-1] *= 0.5
    return np.fft.rfftfreq(n, step), amp


def dominant_frequency(t, signal) -> float:
    """Dominant frequency of a uniformly sampled signal [Hz]: the frequency of the
    largest bin of its `amplitude_spectrum` (line removed, Hann window), the zero bin
    ignored; exact to within one bin, 1 / (N dt). Used for the free-surface frequency
    F_fs of a jump, St_fs = F_fs d1 / v1 (Chachereau & Chanson 2011, Exp. Therm. Fluid
    Sci. 35(6); `benchmarks.analytic.chachereau_strouhal`). ValueError as
    `amplitude_spectrum` (non-uniform t, non-finite or too short signal), and for a
    constant signal (no frequency dominates)."""
    f, amp = amplitude_spectrum(t, signal)
    if not np.max(amp[1:]) > 1e-12 * float(np.max(np.abs(np.asarray(signal, dtype=float)))):
        raise ValueError("dominant_frequency: signal is constant over the window (no spectrum)")
    return float(f[1 + int(np.argmax(amp[1:]))])
