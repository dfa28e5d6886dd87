"""The spillway chute: reservoir, WES ogee crest, chute, stilling basin (2D section).

Geometry: geometry.spillway (defaults near the thesis's Vattenfall model: Hd = 0.0956 m,
P = 0.22 m, chute slope 0.8, q = 0.0496 / 0.77 m^2/s at the design head). The reservoir
level z_c + He is held at the inlet (a level inlet: the crest decides the flow), the
outlet holds the tailwater d_tail (Bélanger's sequent depth of the lossless toe flow).

Metrics over the last `window` seconds (issue 4):

* ``head``: the level over the crest at the head gauge (3.5 Hd upstream) against the
  level held at the inlet, within 3 %: the level inlet's job (q ~ He^1.5, so 3 % of head
  is 4.5 % of flow);
* ``Q_crest`` against the WES crest rating q = C He^1.5 at the measured energy head (that
  level plus the approach-velocity head, as a weir is rated: the flow for the head it
  has; C = 2.18 m^0.5/s at He = Hd on a high crest),
  within 5 %; ``Q_toe`` and ``Q_down`` against the same rating, reported (they equal
  Q_crest once the flow is steady); ``<section>_count``: the same flows by counting the
  particles through the sections (SPH), reported;
* ``chute_storage``: the rate of change of the water stored between the crest and toe
  sections (`storage_rate` over the ``chute`` depth profile) over q, reported;
  ``chute_balance``: continuity down the chute, (Q_crest - Q_toe - dV/dt) / q with the
  step-integrated flows where the solver has them (`continuity_balance`), within 2 %: the
  crest's flow reaches the toe, the water the chute stores or releases in the window
  (the jump's roller climbing onto it and falling back) accounted for;
* ``d_toe`` (the supercritical depth at the chute toe) against the lossless energy
  balance, reported; ``fr1`` there (> 1);
* ``d2`` at the basin gauge against d_tail, reported;
* ``jump_toe``: the jump-toe position along the chute and the basin (the ``chute`` and
  ``toe`` depth profiles end to end, x from the crest section) against the momentum
  balance, which puts it at the chute toe for Bélanger's tailwater; within 10 % of the
  basin length either way: a jump pushed a few centimetres up the chute (its roller
  over the toe) is that far from the balance's position, as one swept as far down the
  basin is. A jump deep at the crest section most of the window (drowned up the whole
  chute), or with no toe on the profile most of the window, has no position: NaN,
  failed.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from benchmarks.analytic import G, froude
from benchmarks.metrics import (Metric, continuity_balance, counted_flows, flow_rate_mean,
                                storage_rate, toe_position, toe_statistics)
from benchmarks.scenes.base import Scene, Series
from benchmarks.scenes.params import Param, SceneError, fail
from geometry.spillway import (DEFAULT_C, DEFAULT_CREST_HEIGHT, DEFAULT_HD, DEFAULT_SLOPE,
                               build_spillway_chute)

RATING_TOLERANCE = 0.05
HEAD_TOLERANCE = 0.03  # q ~ He^1.5: 3 % of head is 4.5 % of flow
JUMP_TOLERANCE = 0.10

PARAMS = (
    Param("hd", float, round(DEFAULT_HD, 6), "m", "design head Hd of the WES crest", lo=0.01, hi=10.0),
    Param("head", float, 0.0, "m", "energy head He on the crest held at the inlet; 0: Hd", lo=0.0, hi=10.0),
    Param("crest_height", float, DEFAULT_CREST_HEIGHT, "m", "crest above the reservoir floor P",
          lo=0.01, hi=100.0),
    Param("slope", float, DEFAULT_SLOPE, doc="chute slope S (V:H)", lo=0.1, hi=5.0),
    Param("discharge_coefficient", float, DEFAULT_C, "m^0.5/s", "C of the crest rating q = C He^1.5",
          lo=1.0, hi=3.0),
    Param("reservoir_length", float, 0.0, "m",
          "crest to inlet (at least 4 Hd); 0: the larger of 10 Hd and twice the reservoir depth",
          lo=0.0, hi=100.0),
    Param("end_time", float, 6.0, "s", "simulated time", lo=0.0, hi=1.0e4, lo_open=True),
    Param("window", float, 2.0, "s", "the statistics are taken over the last window seconds",
          lo=0.0, hi=1.0e4, lo_open=True),
)


def measured_head(depth: float, q: float, derived: dict) -> float:
    """Energy head on the crest from the head gauge (3.5 Hd upstream, as a weir is rated):
    He = z_floor + h - z_crest + (q / h)^2 / (2 g), h the gauge's depth over the
    reservoir floor and q the crest's flow rate (the approach-velocity head)."""
    if not depth > 0:
        return float("nan")
    return derived["reservoir_floor_z"] + depth - derived["crest_z"] + (q / depth) ** 2 / (2.0 * G)


class SpillwayChute(Scene):
    name = "spillway-chute"
    description = "2D ogee spillway: reservoir, WES crest, chute and stilling basin with a tailwater"
    params = PARAMS
    presets = {"vattenfall": {}}
    default_preset = "vattenfall"
    cells = {"ci": 3, "coarse": 5, "medium": 8, "fine": 12}  # particles / cells across d1

    def check(self, p):
        if p["window"] >= p["end_time"]:
            fail("window", p["window"], f"< end_time = {p['end_time']:g} s")
        try:  # the geometry's own checks (crest height, reservoir length, ...) name the field
            self._derived(p)
        except ValueError as err:
            raise SceneError(str(err)) from None

    def _derived(self, p) -> dict:
        return self.build_geometry(p, None).parameters["derived"]

    def reference_depth(self, p):
        return self._derived(p)["tail_depth"]

    def reference_length(self, p):
        """Resolutions count particles / cells across the lossless toe depth d1."""
        return self._derived(p)["d1_lossless"]

    def reference_velocity(self, p):
        """The fastest water: the lossless velocity at the chute toe, q / d1."""
        d = self._derived(p)
        return d["q_rating"] / d["d1_lossless"]

    def reference_discharge(self, p):
        """The crest's rated flow per unit width, q = C He^1.5."""
        return self._derived(p)["q_rating"]

    def solver_defaults(self, solver: str, p) -> dict:
        """SPH: laminar + SPS, Adami walls that carry each fluid neighbour's own
        acceleration to the wall (sph.walls): the flow turns over the crest at 2-3 g of
        centripetal acceleration, where the hydrostatic extrapolation pushes the first
        fluid row off the crest; the density diffusion bounded by the crest's flow
        (``diffusion_number`` 0.1, benchmarks.scenes.sph_options: with delta = 0.1 at ci
        it evened out the pressure across the crest's nappe and the crest passed 6.7 %
        under the rating, at delta = 0.02 3.6 %)."""
        if solver != "sph":
            return {}
        return {"viscosity": "laminar_sps", "wall": "adami", "wall_pressure": "fluid_acceleration",
                "diffusion_number": 0.1}

    def build_geometry(self, p, out_dir: Path | None):
        return build_spillway_chute(hd=p["hd"], head=p["head"] or None, crest_height=p["crest_height"],
                                    slope=p["slope"], discharge_coefficient=p["discharge_coefficient"],
                                    reservoir_length=p["reservoir_length"] or None, out_dir=out_dir)

    def end_time(self, p):
        return p["end_time"]

    def output_interval(self, p):
        return 0.05

    @staticmethod
    def chute_profile(series: Series, d: dict) -> tuple[np.ndarray, np.ndarray]:
        """Stations (crest section x = 0 to the toe) and depths of the ``chute`` profile."""
        chute = series.profile("chute")
        return np.linspace(0.0, d["toe_x"], chute.shape[1]), chute

    @classmethod
    def toe_line(cls, series: Series, d: dict) -> tuple[np.ndarray, np.ndarray]:
        """Stations and depths of the ``chute`` profile (crest section to toe) followed by
        the ``toe`` profile (toe to outlet), the toe's station once."""
        xc, chute = cls.chute_profile(series, d)
        basin = series.profile("toe")
        x = np.concatenate((xc[:-1], np.linspace(d["toe_x"], d["end_x"], basin.shape[1])))
        return x, np.hstack((chute[:, :-1], basin))

    @classmethod
    def chute_balance(cls, series: Series, d: dict, q: float, t0: float) -> dict[str, Metric]:
        """``chute_storage`` and ``chute_balance`` of the module docstring: continuity
        between the crest (x = 0) and the toe sections over [t0, end],
            Q_crest - Q_toe = dV/dt,   V(t) = integral_0^{x_toe} d(x, t) dx,
        d the ``chute`` depth profile (the water above each vertical line's foot)."""
        x, profile = cls.chute_profile(series, d)
        storage = storage_rate(series.t, x, profile, 0.0, d["toe_x"], t0)
        balance, _ = continuity_balance("chute_balance", series.t, series.columns, "Q_crest", "Q_toe",
                                        storage, q, t0)
        return {"chute_storage": Metric("chute_storage", storage / q, None, None, "-"),
                "chute_balance": balance}

    def metrics(self, p, series: Series, dp: float) -> dict[str, Metric]:
        d = self._derived(p)
        t = series.t
        t0 = t[-1] - p["window"]
        late = t >= t0
        out: dict[str, Metric] = {}
        q_crest = flow_rate_mean(t, series.columns["Q_crest"], t0)
        depth = float(np.mean(series.columns["head"][late]))
        level = d["reservoir_floor_z"] + depth - d["crest_z"]  # the static head the inlet holds
        out["head"] = Metric.against("head", level, d["head"], "m", HEAD_TOLERANCE, relative=True)
        he = measured_head(depth, q_crest, d)
        q_rating = p["discharge_coefficient"] * he ** 1.5 if he > 0 else float("nan")
        for name, tol in (("Q_crest", RATING_TOLERANCE), ("Q_toe", None), ("Q_down", None)):
            qm = q_crest if name == "Q_crest" else flow_rate_mean(t, series.columns[name], t0)
            out[name] = Metric.against(name, qm, q_rating, "m2/s", tol, relative=True)
        out.update(counted_flows(t, series.columns, ("Q_crest", "Q_toe", "Q_down"), q_rating, t0))
        out.update(self.chute_balance(series, d, q_rating, t0))
        d_toe = float(np.mean(series.columns["d_toe"][late]))
        out["d_toe"] = Metric.against("d_toe", d_toe, d["d1_lossless"], "m", None, relative=True)
        fr1 = float(froude(out["Q_toe"].value / d_toe, d_toe)) if d_toe > 0 else float("nan")
        out["fr1"] = Metric("fr1", fr1, 1.0, fr1 - 1.0, "-", None, bool(fr1 > 1.0))
        d2 = float(np.mean(series.columns["d2"][late]))
        out["d2"] = Metric.against("d2", d2, d["tail_depth"], "m", None, relative=True)
        x, profile = self.toe_line(series, d)
        toe = toe_position(x, profile, 0.5 * (d["d1_lossless"] + d["tail_depth"]))
        # deep at the crest section (the jump drowned up the whole chute) in most samples
        # that have a toe, or no toe on the profile in most samples: no position to compare
        found = np.isfinite(toe[late])
        drowned = not found.any() or np.mean(toe[late][found] <= x[0]) > 0.5
        try:
            stats = toe_statistics(t, toe, t0)
        except ValueError:
            stats = None
        if stats is None or drowned or found.mean() < 0.5:
            # the toe is not on the basin profile (no jump, or a drowned jump up the chute):
            # its position is unknown, which is a failure, not a match with the chute toe
            out["jump_toe"] = Metric("jump_toe", float("nan"), d["toe_x"], None, "m", JUMP_TOLERANCE, False)
        else:
            err = (stats.mean - d["toe_x"]) / d["basin_length"]
            out["jump_toe"] = Metric("jump_toe", stats.mean, d["toe_x"], err, "m", JUMP_TOLERANCE,
                                     bool(abs(err) <= JUMP_TOLERANCE))
        return out
