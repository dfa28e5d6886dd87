"""The 2D hydraulic jump of Chachereau & Chanson (2010, 2011) in a horizontal flume.

Any of the ten experimental cases (preset ``case-N``: Q, d1 and the measured d2 of
benchmarks.analytic.CHACHEREAU_CHANSON_CASES), or any Fr1 in 2-10 (``case=0`` with
``fr1`` and ``d1``). Geometry: geometry.hydraulic_jump; layout ``inflow`` or ``tank``
(a tank behind the 0.036 m gate); the tailwater is held by an outlet at a prescribed
level or by a broad-crested weir.

What is prescribed, and what is predicted (nothing is calibrated). The flume's gate has
a rounded lip (Chachereau & Chanson 2011), so its jet leaves at about the opening a =
0.036 m and thickens by bed friction to the measured d1 (0.038-0.045 m) at the toe. The
inflow layout therefore prescribes what the gate delivers -- q = Q / B at depth a (v =
q / a) at x = 0 -- and the outlet holds the measured tailwater d2; the model must then
*predict* where the toe settles (1.5 m in the flume) and d1 there. With ``case = 0``
the inflow is d1 at fr1 and the tailwater Bélanger's d2 (a frictionless model would
leave the toe anywhere; a real one pushes it upstream).

Metrics, over the last `window` seconds of the run (the issue-4 criteria):

* ``Q_up``, ``Q_down``: time-mean flow rate through the sections upstream of the toe
  and near the outlet against q = Q / B, within 3 %;
* ``d2``: time-mean depth at the d2 gauge (about 6 d2 past the toe) against the
  experiment's d2 within 3 % (case presets); ``d2_vs_belanger`` reported;
* ``A_d2``, ``P_d2``: Crespo et al.'s agreement statistics of the d2 series against
  Bélanger's d2 (from the model's own d1 and Fr1): A >= 0.98 (|A - 1| <= 0.02), P <= 0.03;
* ``d1_at_toe``: the supercritical depth where the roller begins (`jet_depth_at_toe`)
  against the measured d1, reported; ``fr1`` (> 1) from it and Q_up, ``fr2`` (< 1) from the d2
  gauge and Q_down;
* ``toe_mean`` within 10 % of the toe distance (1.5 m), ``toe_std``, ``toe_drift``;
* ``roller_length`` against Hager's correlation, reported; ``quasi_steady_time``: when
  the toe settled within 5 % of the toe distance of its final mean, reported.
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.analytic import CHACHEREAU_CHANSON_CASES, belanger_d2, froude, hager_roller_length
from benchmarks.metrics import (Metric, ap_statistics, flow_rate_mean, quasi_steady_time,
                                roller_end, toe_position, toe_statistics)
from benchmarks.scenes.base import G, Scene, Series
from benchmarks.scenes.params import Param, fail
from geometry.hydraulic_jump import build_hydraulic_jump

FLOW_TOLERANCE = 0.03
DEPTH_TOLERANCE = 0.03
TOE_TOLERANCE = 0.10
A_TOLERANCE = 0.02  # A >= 0.98
P_TOLERANCE = 0.03
STEADY_BAND = 0.05  # quasi-steady: the toe within 5 % of the toe distance of its mean
PROFILE_STATIONS = 320

PARAMS = (
    Param("case", int, 5, doc="Chachereau & Chanson case 1-10; 0: the flow from fr1 and d1",
          lo=0, hi=10),
    Param("fr1", float, 3.2, doc="inflow Froude number (case = 0)", lo=2.0, hi=10.0),
    Param("d1", float, 0.0444, "m", "inflow depth (case = 0)", lo=0.005, hi=1.0),
    Param("layout", str, "inflow", doc="inflow: prescribed d1, v1 at x = 0; tank: tank behind the gate",
          choices=("inflow", "tank")),
    Param("tailwater", str, "outlet", doc="outlet at a prescribed level, or a broad-crested weir",
          choices=("outlet", "weir")),
    Param("d2", float, 0.0, "m", "tailwater level held at the outlet; 0: the case's measured d2, "
          "or Bélanger's d2 of d1 and fr1 (case = 0)", lo=0.0, hi=10.0),
    Param("inflow_depth", float, 0.0, "m", "inflow layout: depth of the inflow at x = 0; 0: the "
          "gate opening for a case (the jet leaves the rounded gate at its opening), d1 otherwise",
          lo=0.0, hi=1.0),
    Param("gate_opening", float, 0.036, "m", "sluice-gate opening (tank layout)", lo=0.001, hi=1.0),
    Param("toe_distance", float, 1.5, "m", "expected toe position downstream of x = 0", lo=0.1, hi=50.0),
    Param("end_time", float, 8.0, "s", "simulated time", lo=0.0, hi=1.0e4, lo_open=True),
    Param("window", float, 3.0, "s", "the statistics are taken over the last window seconds",
          lo=0.0, hi=1.0e4, lo_open=True),
)

PRESETS: dict[str, dict[str, Any]] = {f"case-{c.case}": {"case": c.case} for c in CHACHEREAU_CHANSON_CASES}
PRESETS["fr1"] = {"case": 0}


def _case(p):
    return CHACHEREAU_CHANSON_CASES[p["case"] - 1] if p["case"] else None


class HydraulicJump(Scene):
    name = "hydraulic-jump"
    description = "2D hydraulic jump in the Chachereau & Chanson flume (cases 1-10 or any Fr1 in 2-10)"
    params = PARAMS
    presets = PRESETS
    default_preset = "case-5"
    cells = {"ci": 4, "coarse": 6, "medium": 10, "fine": 15}  # particles / cells across d1

    # the flow ------------------------------------------------------------------------
    def flow(self, p) -> tuple[float, float, float]:
        """(d1, v1, q) at the toe: the case's, or d1 and fr1's."""
        c = _case(p)
        if c is not None:
            return c.d1, c.v1, c.q
        v1 = p["fr1"] * math.sqrt(G * p["d1"])
        return p["d1"], v1, p["d1"] * v1

    def belanger(self, p) -> float:
        d1, v1, _ = self.flow(p)
        return float(belanger_d2(d1, froude(v1, d1)))

    def tailwater(self, p) -> float:
        """The level the outlet holds: given, the case's measured d2, or Bélanger's."""
        c = _case(p)
        return p["d2"] or (c.d2 if c is not None else self.belanger(p))

    def inflow_depth(self, p) -> float:
        """Depth of the inflow at x = 0 (inflow layout); the gate opening for a case: the
        supercritical stream then thickens by bed friction up to the toe, as in the flume."""
        if p["inflow_depth"]:
            return p["inflow_depth"]
        return p["gate_opening"] if _case(p) is not None else p["d1"]

    def check(self, p):
        if p["window"] >= p["end_time"]:
            fail("window", p["window"], f"< end_time = {p['end_time']:g} s")
        if self.tailwater(p) <= self.flow(p)[0]:
            fail("d2", p["d2"], f"> d1 = {self.flow(p)[0]:g} m (a jump needs a deeper tailwater)")

    def reference_depth(self, p):
        return self.tailwater(p)

    def reference_length(self, p):
        """Resolutions count particles / cells across the inflow: the inflow depth at the
        inlet (inflow layout) or the gate opening (tank layout)."""
        return self.inflow_depth(p) if p["layout"] == "inflow" else p["gate_opening"]

    def reference_velocity(self, p):
        """The fastest water of a jump: q over the inflow depth (or the gate opening)."""
        return self.flow(p)[2] / self.reference_length(p)

    def solver_defaults(self, solver: str) -> dict:
        """Issue 4: laminar + SPS turbulence and walls that do not throttle the flow."""
        return {"viscosity": "laminar_sps", "wall": "adami"} if solver == "sph" else {}

    def build_geometry(self, p, out_dir: Path | None):
        d1, _, q = self.flow(p)
        c = _case(p)
        if p["layout"] == "inflow":
            d1 = self.inflow_depth(p)
        return build_hydraulic_jump(
            layout=p["layout"], d1=d1, q=q, d2=self.tailwater(p), gate_opening=p["gate_opening"],
            toe_distance=p["toe_distance"], tailwater=p["tailwater"],
            width=c.width if c else None, profile_stations=PROFILE_STATIONS, out_dir=out_dir)

    def end_time(self, p):
        return p["end_time"]

    def output_interval(self, p):
        return 0.05

    # metrics -------------------------------------------------------------------------
    def metrics(self, p, series: Series, dp: float) -> dict[str, Metric]:
        q = self.flow(p)[2]
        t = series.t
        t0 = t[-1] - p["window"]
        late = t >= t0
        c = _case(p)
        out: dict[str, Metric] = {}
        for name in ("Q_up", "Q_down"):
            qm = flow_rate_mean(t, series.columns[name], t0)
            out[name] = Metric.against(name, qm, q, "m2/s", FLOW_TOLERANCE, relative=True)
        d1_in = self.flow(p)[0]  # the toe depth of the case (or d1)
        d2_series = series.columns["d2"][late]
        d2m = float(np.mean(d2_series))
        if c is not None:
            out["d2"] = Metric.against("d2", d2m, c.d2, "m", DEPTH_TOLERANCE, relative=True)
        profile = series.profile("toe")
        length = self.build_geometry(p, None).parameters["derived"]["channel_length"]
        x = np.linspace(0.0, length, profile.shape[1])  # the toe profile spans the channel
        toe = toe_position(x, profile, 0.5 * (d1_in + self.tailwater(p)))
        stats = toe_statistics(t, toe, t0)
        mean_profile = np.mean(profile[late], axis=0)
        d1m = jet_depth_at_toe(x, mean_profile, stats.mean)
        out["d1_at_toe"] = Metric.against("d1_at_toe", d1m, d1_in, "m", None, relative=True)
        fr1 = float(froude(out["Q_up"].value / d1m, d1m))
        d2_bel = float(belanger_d2(d1m, fr1))
        out["d2_vs_belanger"] = Metric.against("d2_vs_belanger", d2m, d2_bel, "m", None, relative=True)
        a, pp = ap_statistics(d2_series, d2_bel)
        out["A_d2"] = Metric("A_d2", a, 1.0, a - 1.0, "-", A_TOLERANCE, bool(a >= 1.0 - A_TOLERANCE))
        out["P_d2"] = Metric("P_d2", pp, 0.0, pp, "-", P_TOLERANCE, bool(pp <= P_TOLERANCE))
        fr2 = float(froude(out["Q_down"].value / d2m, d2m))
        out["fr1"] = Metric("fr1", fr1, 1.0, fr1 - 1.0, "-", None, bool(fr1 > 1.0))
        out["fr2"] = Metric("fr2", fr2, 1.0, fr2 - 1.0, "-", None, bool(fr2 < 1.0))
        xt = p["toe_distance"]
        out["toe_mean"] = Metric.against("toe_mean", stats.mean, xt, "m", TOE_TOLERANCE, relative=True)
        out["toe_std"] = Metric("toe_std", stats.std, None, None, "m")
        out["toe_drift"] = Metric("toe_drift", stats.drift, None, None, "m/s")
        end = roller_end(x, mean_profile, stats.mean, d2m)
        try:
            lr_ref = float(hager_roller_length(d1m, fr1))
        except ValueError:  # Fr1 outside Hager's 2-16
            lr_ref = float("nan")
        out["roller_length"] = Metric("roller_length", end - stats.mean, lr_ref,
                                      (end - stats.mean - lr_ref) / lr_ref if lr_ref > 0 else None, "m")
        out["quasi_steady_time"] = Metric("quasi_steady_time",
                                          quasi_steady_time(t, toe, stats.mean, STEADY_BAND * xt),
                                          None, None, "s")
        return out


def jet_depth_at_toe(x, mean_profile, toe_mean: float, rise: float = 1.25) -> float:
    """The supercritical depth just upstream of the roller [m]: walking downstream from
    half the toe distance on the time-mean depth profile, the last station before the
    depth first exceeds `rise` times the jet depth there. (The toe itself is where the
    profile crosses (d1 + d2) / 2, inside the roller's front, so a fixed gauge or a
    fixed distance upstream of it reads the roller half of the time.)"""
    x = np.asarray(x, float)
    m = np.asarray(mean_profile, float)
    x_mid = 0.5 * toe_mean
    jet = float(np.interp(x_mid, x, m))
    rising = np.nonzero((x >= x_mid) & (m > rise * jet))[0]
    if rising.size == 0 or rising[0] == 0:
        return float("nan")
    return float(m[rising[0] - 1])
