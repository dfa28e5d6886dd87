"""The 2D hydraulic jump of Chachereau & Chanson (2010, 2011) in a horizontal flume.

Any of the ten experimental cases (preset ``case-N``: Q, d1 and the measured d2 of
benchmarks.analytic.CHACHEREAU_CHANSON_CASES), or any Fr1 in 2-10 (``case=0`` with
``fr1`` and ``d1``). Geometry: geometry.hydraulic_jump; layout ``inflow`` or ``tank``
(a tank behind the 0.036 m gate); the tailwater is held by an outlet at a prescribed
level or by a broad-crested weir, or (``tailwater=toe``) by an outlet whose level a
controller moves until the toe sits at toe_distance, as the flume's operator set the
tailwater gate (`benchmarks.toe_control`; both solvers run it, `geometry.control`): the
d2 the model needs for the flume's toe is then its result.

What is prescribed, and what is predicted (nothing is calibrated). The flume's gate has
a rounded lip (Chachereau & Chanson 2011), so its jet leaves at about the opening a =
0.036 m and thickens by bed friction to the measured d1 (0.038-0.045 m) at the toe. The
inflow layout therefore prescribes what the gate delivers -- q = Q / B at depth a (v =
q / a) at x = 0 -- and the outlet holds the measured tailwater d2; the model must then
*predict* where the toe settles (1.5 m in the flume) and d1 there. The tank layout
models the gate itself: a semicircular lip 0.3 m across (``gate_lip=round``; ``flat``: a
0.025 m plate) with the opening a under its lowest point, and a tank held at the
ideal head that passes q through it (`geometry.hydraulic_jump.gate_head`: 0.437 m for
case 5 with the round lip, whose jet contracts to Cc = 0.92 by the streamlines'
curvature under it, `geometry.hydraulic_jump.round_lip_contraction`; until 2026-12-24
the uncontracted head 0.377 m, which both solvers' gates passed 6-9 % short of q), so
its flow deficit is what the walls and the gap's resolution take (4 particles across a
at ci). With ``case = 0``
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
* ``Q_up_count``, ``Q_down_count``: the same flows from the volume that went through the
  sections, integrated every step (where the series has ``<section>:volume``: SPH
  counts the particles, interFoam sums the phase flux alphaPhi over the section's
  faces), reported;
* ``storage_rate``: dV/dt / q, the change of the water stored between the two flow
  sections over the window (`storage_rate`; a jump still moving stores or releases
  water, so Q_down differs from Q_up by it), reported; ``mass_balance``: (Q_up - Q_down -
  dV/dt) / q, continuity between the sections, within 2 %, with the time-integrated
  flows (``*_count``) where the solver provides them for both sections, else the
  sampled ones (`benchmarks.metrics.balance_flows`; the depth profile is sampled every
  0.05 s); ``balance_integrated`` says which (1: integrated, 0: sampled), and with the
  integrated flows ``mass_balance_sampled`` is the same balance from the sampled flows,
  reported;
* ``beta_d2``: the momentum coefficient d int u^2 dz / q^2 at the d2 gauge (a flow
  section ``Q_d2`` there; `benchmarks.metrics.momentum_coefficient`), reported: 1 for a
  uniform profile, about 1.05 in a recovered turbulent tailwater; ``d2_recovered``: the
  depth the gauge's specific force int u^2 dz / g + d^2 / 2 gives q once the profile is
  uniform (`benchmarks.analytic.subcritical_depth_of_momentum`), against the measured
  d2, reported -- a d2 that is low only because the jet under the tailwater has not
  spread yet shows as beta_d2 > 1 with d2_recovered near the experiment;
  ``momentum_balance``: that section's specific force against the jet's at the toe,
  (S_2 - S_1) / S_1 (`momentum_balance`), reported;
* ``toe_mean`` within 10 % of the toe distance (1.5 m), ``toe_std``, ``toe_drift``;
  with ``tailwater=toe`` also ``tailwater_level``, the window's mean of the level the
  controller held, against the experiment's d2 (Bélanger's for case = 0), reported;
* ``roller_length`` against Hager's correlation, reported; ``quasi_steady_time``: when
  the toe settled within 5 % of the toe distance of its final mean, reported;
* ``eta_max``: the largest free-surface fluctuation eta'/d1 (standard deviation of the
  toe profile's depth) over the roller's stations, against Murzyn & Chanson (2009) at
  the run's own Fr1, reported; ``st_fs``: the Strouhal number F d1 / v1 of the depth at
  that station (v1 = q / d1), against Chachereau & Chanson (2011), reported (NaN when
  the window is shorter than 8 samples or no station qualifies; see `fluctuations`);
* tank layout: ``tank_level``, the mean depth mid-tank against the held head, and
  ``gate_cd``, Q_up over the lossless flow at that measured head (`gate_metrics`), reported;
* ``vmax_decay``: the decay constant k of the wall jet's maximum velocity,
  Vmax / v1 = exp(-k (x - x1) / d1), fitted to the velocity stations within 20 d1 past
  the run's mean toe x1 (v1 = Q_up / d1, d1 at the toe), against Chanson's (2010) 0.028,
  and ``vmax_10d1``, Vmax / v1 ten d1 past the toe (between stations), against
  exp(-0.28), both reported (`velocity_decay`).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from benchmarks.toe_control import ToeController, wave_delay
from geometry.control import OUTLET_LEVEL
from benchmarks.analytic import (CHACHEREAU_CHANSON_CASES, CHANSON_VMAX_DECAY, belanger_d2,
                                 chachereau_strouhal, chanson_vmax_decay, froude,
                                 hager_roller_length, murzyn_chanson_fluctuation,
                                 subcritical_depth_of_momentum)
from benchmarks.metrics import (Metric, ap_statistics, bore_speed, continuity_balance, counted_flows,
                                dominant_frequency, flow_rate_mean, fluctuation_profile,
                                max_water_velocity, momentum_coefficient, quasi_steady_time,
                                roller_end, storage_rate, toe_position, toe_statistics,
                                velocity_decay_rate)
from benchmarks.scenes.base import G, Scene, Series
from benchmarks.scenes.params import Param, fail
from geometry.hydraulic_jump import build_hydraulic_jump, gate_flow
from geometry.probes import VelocityProfile

FLOW_TOLERANCE = 0.03
DEPTH_TOLERANCE = 0.03
TOE_TOLERANCE = 0.10
A_TOLERANCE = 0.02  # A >= 0.98
P_TOLERANCE = 0.03
STEADY_BAND = 0.05  # quasi-steady: the toe within 5 % of the toe distance of its mean
PROFILE_STATIONS = 320
ROLLER_FALLBACK = 8.0  # eta_max: stations toe .. toe + 8 d1 when the roller length is unknown
JET_BAND = 2.0  # interFoam's jet band: below JET_BAND x the inflow depth (mesh_bands)
WATER_BAND = 1.5  # interFoam's air band: above WATER_BAND x d2 (mesh_bands)
MIN_SPECTRUM_SAMPLES = 8  # st_fs: NaN with fewer samples in the window
JET_LAG = 2.0  # d1_at_toe: the front's rise is measured over 2 inflow depths (gate openings)
JET_RISE = 1.10  # ... and begins where the depth rises by 10 % over that lag
VMAX_FIT = 20.0  # vmax_decay: stations up to 20 d1 past the toe (the thesis: Vmax levels off beyond)

PARAMS = (
    Param("case", int, 5, doc="Chachereau & Chanson case 1-10; 0: the flow from fr1 and d1",
          lo=0, hi=10),
    Param("fr1", float, 3.2, doc="inflow Froude number (case = 0)", lo=2.0, hi=10.0),
    Param("d1", float, 0.0444, "m", "inflow depth (case = 0)", lo=0.005, hi=1.0),
    Param("layout", str, "inflow", doc="inflow: prescribed d1, v1 at x = 0; tank: tank behind the gate",
          choices=("inflow", "tank")),
    Param("tailwater", str, "outlet", doc="outlet at a prescribed level, a broad-crested weir, or "
          "toe: the outlet's level moved to keep the toe at toe_distance, as the flume's tailwater "
          "gate was set (`benchmarks.toe_control`; it starts at d2)", choices=("outlet", "weir", "toe")),
    Param("d2", float, 0.0, "m", "tailwater level held at the outlet; 0: the case's measured d2, "
          "or Bélanger's d2 of d1 and fr1 (case = 0)", lo=0.0, hi=10.0),
    Param("inflow_depth", float, 0.0, "m", "inflow layout: depth of the inflow at x = 0; 0: the "
          "gate opening for a case (the jet leaves the rounded gate at its opening), d1 otherwise",
          lo=0.0, hi=1.0),
    Param("gate_opening", float, 0.036, "m", "sluice-gate opening (tank layout)", lo=0.001, hi=1.0),
    Param("tank_feed", str, "level", doc="tank layout: what the tank's inlet holds, the level "
          "(the ideal head of q; the gate decides the flow) or the flow q (a pump, as in the "
          "flume; the level starts at that head and finds its own)", choices=("level", "flow")),
    Param("gate_lip", str, "round", doc="tank layout: the gate's lip, round (the flume's gate, a "
          "semicircle 0.3 m across: Cc 0.92 from the curvature under it) or flat (a 0.025 m plate, Cc 0.61)",
          choices=("round", "flat")),
    Param("channel_height", float, 0.0, "m", "channel walls' height above the bed, where the "
          "atmosphere begins; 0: the geometry's default, three times the tailwater level "
          "(geometry.hydraulic_jump.HEADROOM)", lo=0.0, hi=10.0),
    Param("channel_length", float, 0.0, "m", "x = 0 to the outlet; 0: the geometry's default, "
          "max(3.2 m (the flume), toe_distance + 8 d2)", lo=0.0, hi=100.0),
    Param("toe_distance", float, 1.5, "m", "expected toe position downstream of x = 0", lo=0.1, hi=50.0),
    Param("end_time", float, 8.0, "s", "simulated time", lo=0.0, hi=1.0e4, lo_open=True),
    Param("window", float, 3.0, "s", "the statistics are taken over the last window seconds",
          lo=0.0, hi=1.0e4, lo_open=True),
)

# Chachereau & Chanson's gate has a semicircular rounded shape 0.3 m across; a flat lip
# is a plate (3 wall layers at dp = gate_opening / 5)
GATE_THICKNESS = {"round": 0.3, "flat": 0.025}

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
        if p["channel_height"] and p["channel_height"] <= self.tailwater(p):
            fail("channel_height", p["channel_height"],
                 f"0 (three times the tailwater) or > the tailwater level d2 = {self.tailwater(p):g} m")
        shortest = p["toe_distance"] + 2.0 * self.tailwater(p)
        if p["channel_length"] and p["channel_length"] < shortest:
            fail("channel_length", p["channel_length"],
                 f"0 (the default) or >= toe_distance + 2 d2 = {shortest:g} m")

    def reference_depth(self, p):
        return self.tailwater(p)

    def reference_length(self, p):
        """Resolutions count particles / cells across the inflow: the inflow depth at the
        inlet (inflow layout) or the gate opening (tank layout)."""
        return self.inflow_depth(p) if p["layout"] == "inflow" else p["gate_opening"]

    def reference_velocity(self, p):
        """The fastest water of a jump: q over the inflow depth (or the gate opening)."""
        return self.flow(p)[2] / self.reference_length(p)

    def reference_discharge(self, p):
        """The jump's flow per unit width q."""
        return self.flow(p)[2]

    def solver_defaults(self, solver: str, p) -> dict:
        """SPH (issue 4): laminar + SPS turbulence and walls that do not throttle the flow
        (Adami's hydrostatic extrapolation: with the fluid's own acceleration, sph.walls,
        the tank layouts of cases 8-10 and case 5 at 6 across the gate went unstable,
        2026-12-24, docs/jump-and-chute.md); the density diffusion bounded by the jet's
        flow as the chute's (``diffusion_number`` 0.1, benchmarks.scenes.sph_options; on
        the gate the effect is within the window means' scatter: case 5's tank layout at
        ci -5.8 / -6.7 % of q sampled, -6.1 / -4.7 % counted, with delta 0.1 / 0.028;
        case 1 -9.9 / -9.4 %). The bed's turbulent shear from the law of the wall
        (``wall_function`` auto: smooth with Adami walls and a laminar viscosity,
        sph.wall_function; ``--set wall_function=none`` for the laminar no-slip alone):
        it brings the jet's d1, d2 and the toe toward the flume's (case 1 inflow at ci,
        8 s: d2 -5.5 -> -0.5 %, A / P 0.85 / 0.19 -> 0.95 / 0.06, toe +27 -> +16 %,
        2026-12-24). Its first trial as the default failed the case-5 energy budget
        (0.21 m of head dissipated against the 0.187 m drop), traced to the held outlet's
        bed ending at the segment (`sph.open_boundary_specs.buffer_floor`, 2026-12-25).
        interFoam: maxCo = maxAlphaCo = 1 (OpenFOAM's damBreak tutorial's). At 0.5 the
        jump's step was held by the air over the roller (6-7.5 m/s against 3.6 m/s in the
        water; the interface Courant number stayed under 0.45): case 5 at ci took 6,967
        steps for 5 s, 2,678 at 1.0, with d1 at the toe 0.0446 / 0.0467 m and d2, Q_down
        within the 5 s window's run-to-run spread (2026-12-22, docs/validation.md)."""
        if solver == "sph":
            return {"viscosity": "laminar_sps", "wall": "adami", "diffusion_number": 0.1,
                    "wall_function": "auto"}
        return {"max_co": 1.0} if solver == "openfoam" else {}

    def mesh_bands(self, p) -> tuple[float | None, float | None]:
        """The jet below twice the inflow depth (inflow layout), the water and its roller
        below WATER_BAND d2 (the tailwater's sloshing, 3-5 cm std in interFoam at ci for
        case 5, stays under it), air above. None, None for the tank layout (its mesh is
        not structured)."""
        if p["layout"] != "inflow":
            return None, None
        return JET_BAND * self.inflow_depth(p), WATER_BAND * self.tailwater(p)

    def build_geometry(self, p, out_dir: Path | None):
        d1, _, q = self.flow(p)
        c = _case(p)
        if p["layout"] == "inflow":
            d1 = self.inflow_depth(p)
        return build_hydraulic_jump(
            layout=p["layout"], d1=d1, q=q, d2=self.tailwater(p), gate_opening=p["gate_opening"],
            gate_lip=p["gate_lip"], gate_thickness=GATE_THICKNESS[p["gate_lip"]],
            tank_feed=p["tank_feed"],
            toe_distance=p["toe_distance"], tailwater="outlet" if p["tailwater"] == "toe" else p["tailwater"],
            channel_height=p["channel_height"] or None, channel_length=p["channel_length"] or None,
            width=c.width if c else None,
            profile_stations=PROFILE_STATIONS, out_dir=out_dir)

    def has_control(self, p):
        return p["tailwater"] == "toe"

    def control(self, p, geometry):
        """``tailwater=toe``: the `ToeController` that moves the outlet level to keep the
        toe (the metrics' `toe_position` on the toe profile) at toe_distance, from the
        held d2, within [max(d2 / 2, 1.5 d1), min(1.5 d2, 0.9 channel height)]."""
        if not self.has_control(p):
            return None
        derived = geometry.parameters["derived"]
        toe = next(q for q in geometry.probes if q.name == "toe")
        (d1, _, q), d2 = self.flow(p), self.tailwater(p)
        delay = wave_delay(derived["channel_length"], p["toe_distance"], d2, q)
        return ToeController(toe.stations(), [f"toe:{i}" for i in range(toe.n)],
                             0.5 * (d1 + d2), p["toe_distance"],
                             d2, d1, (max(0.5 * d2, 1.5 * d1),
                                      min(1.5 * d2, 0.9 * derived["channel_height"])),
                             wave_delay=delay)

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
        out.update(counted_flows(t, series.columns, ("Q_up", "Q_down"), q, t0))
        d1_in = self.flow(p)[0]  # the toe depth of the case (or d1)
        d2_series = series.columns["d2"][late]
        d2m = float(np.mean(d2_series))
        if c is not None:
            out["d2"] = Metric.against("d2", d2m, c.d2, "m", DEPTH_TOLERANCE, relative=True)
        x, profile, toe = self.toe_track(p, series)
        stats = toe_statistics(t, toe, t0)
        mean_profile = np.mean(profile[late], axis=0)
        d1m = jet_depth_at_toe(x, mean_profile, stats.mean, JET_LAG * self.reference_length(p))
        out["d1_at_toe"] = Metric.against("d1_at_toe", d1m, d1_in, "m", None, relative=True)
        fr1 = float(froude(out["Q_up"].value / d1m, d1m))
        d2_bel = float(belanger_d2(d1m, fr1))
        if "Q_d2:momentum" in series.columns:  # series written before 2026-12-22 lack it
            d2_col = series.columns["d2"]
            beta = momentum_coefficient(t, d2_col, series.columns["Q_d2"],
                                        series.columns["Q_d2:momentum"], t0)
            out["beta_d2"] = Metric("beta_d2", beta, 1.0, beta - 1.0, "-")
            d2_t = flow_rate_mean(t, d2_col, t0)  # the section's specific force, time means
            force = flow_rate_mean(t, series.columns["Q_d2:momentum"], t0) / G + 0.5 * d2_t * d2_t
            try:
                d2_flat = subcritical_depth_of_momentum(q, force, G)
            except ValueError:
                d2_flat = float("nan")
            if c is not None:
                out["d2_recovered"] = Metric.against("d2_recovered", d2_flat, c.d2, "m", None,
                                                     relative=True)
            out["momentum_balance"] = momentum_balance(out["Q_up"].value, d1m, force)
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
        if OUTLET_LEVEL in series.columns:  # tailwater=toe: the level the toe's place took
            level = flow_rate_mean(t, series.columns[OUTLET_LEVEL], t0)
            out["tailwater_level"] = Metric.against("tailwater_level", level, c.d2 if c else
                                                    self.belanger(p), "m", None, relative=True)
        end = roller_end(x, mean_profile, stats.mean, d2m)
        try:
            lr_ref = float(hager_roller_length(d1m, fr1))
        except ValueError:  # Fr1 outside Hager's 2-16
            lr_ref = float("nan")
        out["roller_length"] = Metric("roller_length", end - stats.mean, lr_ref,
                                      (end - stats.mean - lr_ref) / lr_ref if lr_ref > 0 else None, "m")
        geometry = self.build_geometry(p, None)
        derived = geometry.parameters["derived"]
        out.update(velocity_decay(series, geometry.probes, stats.mean, d1m, out["Q_up"].value / d1m, t0))
        if "tank_level" in series.columns and "tank_depth" in derived:
            out.update(gate_metrics(t, series.columns["tank_level"], out["Q_up"].value, derived, t0))
        storage = storage_rate(t, x, profile, derived["x_q_up"], derived["x_q_down"], t0)
        out["storage_rate"] = Metric("storage_rate", storage / q, None, None, "-")
        out["mass_balance"], basis = continuity_balance("mass_balance", t, series.columns, "Q_up",
                                                        "Q_down", storage, q, t0)
        out["balance_integrated"] = Metric("balance_integrated", float(basis == "counted"),
                                           None, None, "-")
        if basis == "counted":
            sampled = (out["Q_up"].value - out["Q_down"].value - storage) / q
            out["mass_balance_sampled"] = Metric("mass_balance_sampled", sampled, 0.0, sampled, "-")
        out["quasi_steady_time"] = Metric("quasi_steady_time",
                                          quasi_steady_time(t, toe, stats.mean, STEADY_BAND * xt),
                                          None, None, "s")
        fl = self.fluctuations(p, t, x, profile, stats.mean, end - stats.mean, d1m, fr1)
        out["eta_max"] = Metric.against("eta_max", fl.eta_max, fl.eta_max_ref, "-", None, relative=True)
        out["st_fs"] = Metric.against("st_fs", fl.st_fs, fl.st_fs_ref, "-", None, relative=True)
        return out

    def toe_track(self, p, series: Series) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(station x [m], toe depth profile (n_times, n_stations) [m], toe position per
        time [m]): the profile spans the channel, x = 0 .. channel_length; the toe is
        where it first exceeds (d1 + d2) / 2 (`toe_position`)."""
        profile = series.profile("toe")
        length = self.build_geometry(p, None).parameters["derived"]["channel_length"]
        x = np.linspace(0.0, length, profile.shape[1])
        return x, profile, toe_position(x, profile, 0.5 * (self.flow(p)[0] + self.tailwater(p)))

    def fluctuations(self, p, t, x, profile, toe_mean: float, roller_length: float, d1: float,
                     fr1: float) -> "JumpFluctuations":
        """The free-surface fluctuations of the statistics window (the last `window`
        seconds): eta' per station (`fluctuation_profile`), the station of the largest
        eta' between the mean toe and toe + `roller_length` (toe + 8 d1 when that is not
        a positive number), its depth series, and the references at `fr1`. `d1` is the
        model's depth at the toe, v1 = q / d1 with the scene's q. Never raises for a
        short window or a missing toe: the values are NaN then."""
        t = np.asarray(t, float)
        late = t >= t[-1] - p["window"]
        q = self.flow(p)[2]
        try:
            eta = fluctuation_profile(profile, late)
        except ValueError:
            eta = np.full(np.shape(profile)[1], np.nan)
        ok = math.isfinite(d1) and d1 > 0 and math.isfinite(toe_mean)
        length = roller_length if math.isfinite(roller_length) and roller_length > 0 \
            else ROLLER_FALLBACK * d1
        lo, hi = toe_mean, toe_mean + length
        inside = np.nonzero((x >= lo) & (x <= hi) & np.isfinite(eta))[0] if ok else np.array([], int)
        k = int(inside[np.argmax(eta[inside])]) if inside.size else None
        signal = None if k is None else np.asarray(profile, float)[late, k]
        v1 = q / d1 if ok else float("nan")
        f_peak = float("nan")
        if signal is not None and signal.size >= MIN_SPECTRUM_SAMPLES:
            try:
                f_peak = dominant_frequency(t[late], signal)
            except ValueError:  # non-uniform output times, NaN depths, a constant signal
                pass
        eta_ref = float(murzyn_chanson_fluctuation(fr1)) if math.isfinite(fr1) and fr1 > 1.0 else float("nan")
        try:
            st_ref = float(chachereau_strouhal(fr1))
        except ValueError:  # Fr1 outside the fitted 2.4-6.5
            st_ref = float("nan")
        return JumpFluctuations(x=np.asarray(x, float), eta=eta, d1=d1, v1=v1, roller=(lo, hi), station=k,
                                t=t[late], signal=signal, frequency=f_peak, eta_max_ref=eta_ref,
                                st_fs_ref=st_ref)


class JumpFluctuations(NamedTuple):
    """`HydraulicJump.fluctuations`: what ``eta_max`` and ``st_fs`` are computed from
    (and the report plots)."""

    x: np.ndarray  # profile stations [m]
    eta: np.ndarray  # eta' per station over the window [m]
    d1: float  # the model's depth at the toe [m]
    v1: float  # q / d1 [m/s]
    roller: tuple[float, float]  # the stations searched for the peak, x from .. to [m]
    station: int | None  # index of the largest eta' there (None: none)
    t: np.ndarray  # the window's times [s]
    signal: np.ndarray | None  # the depth at `station` over the window [m]
    frequency: float  # its dominant frequency F [Hz] (NaN: not measured)
    eta_max_ref: float  # Murzyn & Chanson (2009) (eta'/d1)max at Fr1
    st_fs_ref: float  # Chachereau & Chanson (2011) St_fs at Fr1 (NaN outside 2.4-6.5)

    @property
    def eta_max(self) -> float:
        """max eta' / d1 over the roller's stations."""
        return float("nan") if self.station is None else float(self.eta[self.station] / self.d1)

    @property
    def st_fs(self) -> float:
        """F d1 / v1."""
        return float(self.frequency * self.d1 / self.v1)

    @property
    def frequency_ref(self) -> float:
        """Chachereau & Chanson's F = St_fs v1 / d1 [Hz]."""
        return float(self.st_fs_ref * self.v1 / self.d1) if self.d1 > 0 else float("nan")


def gate_metrics(t, tank_level, q_up: float, derived: dict, t0: float) -> dict[str, Metric]:
    """The tank layout's gate, over the window: ``tank_level``, the time-mean depth at the
    mid-tank gauge against the held tank_depth; ``gate_cd``, the gate's discharge
    coefficient at that measured head, Q_up / q_0(H) with q_0 the lossless flow
    `geometry.hydraulic_jump.gate_flow` (Bernoulli from the tank to the vena contracta
    Cc a, Cv = 1), against 1, reported. A deficit of Q_up against q splits into what the
    level missed (tank_level) and what the gate lost at its real head (gate_cd < 1: its
    energy loss and contraction, as the walls and the resolution make them).
    ``tank_storage``: the share of q the tank still stores, tank_length dH/dt / q with
    dH/dt the least-squares slope of the gauge over the window (a flow-fed tank, whose
    level is free, is steady when it is 0: the gate then passes what the pump gives)."""
    h = flow_rate_mean(t, tank_level, t0)
    q0 = gate_flow(h, derived["gate_opening"], derived["gate_contraction"])
    cd = q_up / q0 if q0 > 0 else float("nan")
    try:  # the least-squares slope over the window, as a front's speed
        rate = bore_speed(t, tank_level, t0, math.inf)
    except ValueError:  # fewer than two samples
        rate = math.nan
    return {"tank_level": Metric.against("tank_level", h, derived["tank_depth"], "m", None, relative=True),
            "gate_cd": Metric("gate_cd", cd, 1.0, cd - 1.0, "-"),
            "tank_storage": Metric("tank_storage", derived["tank_length"] * rate / derived["q"],
                                   None, None, "-")}


def velocity_stations(series: Series, probes, toe: float, v1: float,
                      t0: float) -> tuple[np.ndarray, np.ndarray]:
    """(x - toe, Vmax / v1) of every velocity profile the series has
    (`geometry.probes.VelocityProfile`, `benchmarks.metrics.max_water_velocity` over
    [t0, end]), in x order; empty in series written before 2026-12-22."""
    stations = sorted((pr for pr in probes if isinstance(pr, VelocityProfile)
                       and f"{pr.name}:a:0" in series.columns), key=lambda pr: pr.x)
    vmax = []
    for pr in stations:
        fraction, velocity = pr.columns()
        vmax.append(max_water_velocity(series.t, np.stack([series.columns[c] for c in fraction], axis=1),
                                       np.stack([series.columns[c] for c in velocity], axis=1), t0))
    return np.array([pr.x for pr in stations]) - toe, np.array(vmax) / v1


def velocity_decay(series: Series, probes, toe: float, d1: float, v1: float,
                   t0: float) -> dict[str, Metric]:
    """``vmax_decay`` and ``vmax_10d1`` (module docstring); none without velocity
    profiles in the series."""
    if not (d1 > 0 and v1 > 0):
        return {}
    x, ratio = velocity_stations(series, probes, toe, v1, t0)
    if not x.size:
        return {}
    k = velocity_decay_rate(x, ratio, d1, VMAX_FIT * d1)
    at10 = float(np.interp(10.0 * d1, x, ratio)) if x[0] <= 10.0 * d1 <= x[-1] else math.nan
    return {"vmax_decay": Metric.against("vmax_decay", k, CHANSON_VMAX_DECAY, "-", None, relative=True),
            "vmax_10d1": Metric.against("vmax_10d1", at10, float(chanson_vmax_decay(10.0 * d1, 0.0, d1)),
                                        "-", None, relative=True)}


def momentum_balance(q: float, d1: float, force_d2: float) -> Metric:
    """(S_2 - S_1) / S_1: the specific force per unit width and weight at the d2 section,
    S_2 = int u^2 dz / g + d2^2 / 2 (measured), against the jet's at the toe as a uniform
    stream, S_1 = q^2 / (g d1) + d1^2 / 2 (Bélanger's balance, S_1 = S_2 between the
    conjugate depths: the momentum function of `benchmarks.analytic`, Chanson 2004),
    reported. Near 0 (minus the bed's shear, a few per cent): the jump keeps its momentum,
    so a d2 under Bélanger's with beta_d2 > 1 is a wall jet not yet spread at the gauge,
    not a momentum loss; strongly negative: momentum lost between the toe and the gauge."""
    s1 = q * q / (G * d1) + 0.5 * d1 * d1
    value = force_d2 / s1 - 1.0
    return Metric("momentum_balance", value, 0.0, value, "-")


def jet_depth_at_toe(x, mean_profile, toe_mean: float, lag: float,
                     rise: float = JET_RISE) -> float:
    """The supercritical depth just upstream of the roller [m], on the time-mean depth
    profile: walking downstream from half the toe distance, the roller's front begins
    at the first station x_i whose depth exceeds `rise` times the depth `lag` upstream
    of it, m(x_i) > rise m(x_i - lag); d1 is m(x_i - lag), the jet there.

    A local rise, not one against the jet's depth at a fixed station: a jet that
    thickens under bed friction on its way (the flume's, 0.036 m at the gate to
    0.038-0.045 m at the toe) is followed to the front, and the depth returned lies
    below the front (up to 2026-12-24 the last station below 1.25 times the jet at x_mid
    was returned: a point on the front itself, 15-25 % over the jet, which the
    velocity profiles' depth int alpha dz upstream of the toe showed in both solvers).
    The toe itself is where the profile crosses (d1 + d2) / 2, inside the roller's
    front, so a fixed gauge or a fixed distance upstream of it reads the roller half of
    the time. NaN when no such rise is found (no jet upstream of the toe)."""
    x = np.asarray(x, float)
    m = np.asarray(mean_profile, float)
    k = max(1, int(round(lag / (x[1] - x[0]))))
    i0 = max(k, int(np.searchsorted(x, 0.5 * toe_mean)))
    rising = np.nonzero(m[i0:] > rise * m[i0 - k:len(m) - k])[0]
    if rising.size == 0:
        return float("nan")
    return float(m[i0 + rising[0] - k])
