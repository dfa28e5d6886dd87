"""The dam-break scene: a water column released at the back wall of a tank.

Presets (each with the references that apply to it):

* ``martin-moyce``  dry bed, column height 2a (n^2 = 2), a = 2.25 in; surge front
  Z = x/a against T = t sqrt(2g/a), Martin & Moyce (1952). Dimensionless, so it applies
  to any column size with height = 2 width, dry bed and instantaneous release.
* ``lobovsky``      H = 0.3 m, column 0.6 m, tank 1.61 m; water levels at gauges
  H1..H4 against Lobovsky et al. (2014), T = t sqrt(g/H) <= 6; wall pressure peak.
* ``janosi``        wet bed: tank 0.38 m filled to 0.15 m, channel to 0.018 m, gate
  lifted at 1.5 m/s (Janosi et al. 2004); bore speed against Stoker's solution.
* ``dualsphysics``  the DualSPHysics 2D dam-break example (1 m x 2 m column, 4 m x 3 m
  tank); front at 0.5 s against DualSPHysics 5.4 (x about 2.9 m).

A preset's references are used only while the parameters that define the experiment
are unchanged (Martin & Moyce: while the column stays 1:2, dry, released at once).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.analytic import stoker
from benchmarks.metrics import Metric, bore_speed, front_position, rms_error
from benchmarks.references import LOBOVSKY_GAUGE_X, lobovsky_gauge, martin_moyce
from benchmarks.scenes.base import Scene, Series
from benchmarks.scenes.params import Param, fail
from geometry.dam_break import GateSpec, build_dam_break

G = 9.81
MM_A = 2.25 * 0.0254  # Martin & Moyce's column width a [m]
MM_T_MAX = 2.5  # compared up to T = t sqrt(2g/a) = 2.5 (issue 2)
MM_MAX_SHIFT = 0.5  # bound on the fitted time-origin shift of the experiment [T units]
LOBOVSKY_H = 0.3
LOBOVSKY_T_MAX = 6.0
JANOSI_WINDOW = (0.15, 0.4)  # s, the bore-speed fit window
JANOSI_WATER_BAND = 1.2  # interFoam's air band: above 1.2 x the column (mesh_bands)
DUALSPHYSICS_FRONT = 2.9  # m from the back wall at t = 0.5 s (DualSPHysics 5.4 example)

_GEOMETRY_KEYS = ("tank_length", "tank_height", "column_width", "column_height",
                  "wet_bed_depth", "gate_speed", "gate_x", "gate_thickness", "gate_height")

PARAMS = (
    Param("tank_length", float, 10 * MM_A, "m", "tank length", lo=0.0, hi=100.0, lo_open=True),
    Param("tank_height", float, 3 * MM_A, "m", "tank (wall) height", lo=0.0, hi=100.0, lo_open=True),
    Param("column_width", float, MM_A, "m", "water column width at the back wall", lo=0.0, hi=100.0, lo_open=True),
    Param("column_height", float, 2 * MM_A, "m", "water column height", lo=0.0, hi=100.0, lo_open=True),
    Param("wet_bed_depth", float, 0.0, "m", "still water downstream of the column; 0: dry bed", lo=0.0, hi=100.0),
    Param("gate_speed", float, 0.0, "m/s", "gate lifting speed; 0: instantaneous release (no gate)",
          lo=0.0, hi=100.0),
    Param("gate_x", float, None, "m", "gate's upstream face; default: the column's front", lo=0.0, hi=100.0),
    Param("gate_thickness", float, 0.01, "m", "gate thickness", lo=0.0, hi=1.0, lo_open=True),
    Param("gate_height", float, None, "m", "gate height; default: midway column top - tank top",
          lo=0.0, hi=100.0, lo_open=True),
    Param("gauges", str, "", doc="depth gauges 'x1,x2,...' or 'name:x,...' [m from the back wall]"),
    Param("pressure_sensors", str, "", doc="pressure sensors 'x:z,...' or 'name:x:z,...' [m]"),
    Param("end_time", float, None, "s", "simulated time; default by preset", lo=0.0, hi=1.0e4, lo_open=True),
)

PRESETS: dict[str, dict[str, Any]] = {
    "martin-moyce": {},
    "lobovsky": {
        "tank_length": 1.61, "tank_height": 0.6, "column_width": 0.6, "column_height": LOBOVSKY_H,
        "gauges": ",".join(f"{k}:{x}" for k, x in LOBOVSKY_GAUGE_X.items()),
        "pressure_sensors": "P1:1.61:0.003,P2:1.61:0.015,P3:1.61:0.03,P4:1.61:0.08",
    },
    "janosi": {
        "tank_length": 2.0, "tank_height": 0.3, "column_width": 0.38, "column_height": 0.15,
        "wet_bed_depth": 0.018, "gate_speed": 1.5, "gate_x": 0.38, "gate_thickness": 0.01,
        "gate_height": 0.2, "gauges": "G1:0.5,G2:1.0,G3:1.5",
    },
    "dualsphysics": {
        "tank_length": 4.0, "tank_height": 3.0, "column_width": 1.0, "column_height": 2.0,
    },
}


def _floats(field: str, text: str, arity: int) -> list[tuple]:
    """Parse 'a,b' or 'name:a,...' lists of probe positions (arity numbers per item)."""
    out = []
    if not text.strip():
        return out
    for i, item in enumerate(text.split(",")):
        parts = [s.strip() for s in item.split(":")]
        if len(parts) == arity + 1:
            name, nums = parts[0], parts[1:]
        elif len(parts) == arity:
            name, nums = None, parts
        else:
            fail(f"{field}[{i}]", item, f"{'x' if arity == 1 else 'x:z'} or name:{'x' if arity == 1 else 'x:z'}")
        try:
            values = tuple(float(v) for v in nums)
        except ValueError:
            fail(f"{field}[{i}]", item, "numbers [m]")
        if not all(math.isfinite(v) for v in values):
            fail(f"{field}[{i}]", item, "finite numbers [m]")
        out.append(((name or f"{'H' if arity == 1 else 'P'}{i + 1}"), *values))
    return out


class DamBreak(Scene):
    name = "dam-break"
    description = "water column released in a tank: dry bed, wet bed, instantaneous or gate release"
    params = PARAMS
    presets = PRESETS
    default_preset = "martin-moyce"
    cells = {"ci": 50, "coarse": 80, "medium": 120, "fine": 200}

    def check(self, p: dict[str, Any]) -> None:
        L, Ht = p["tank_length"], p["tank_height"]
        if p["column_width"] >= L:
            fail("column_width", p["column_width"], f"< tank_length = {L:g} m")
        if p["column_height"] >= Ht:
            fail("column_height", p["column_height"], f"< tank_height = {Ht:g} m")
        if p["wet_bed_depth"] >= p["column_height"]:
            fail("wet_bed_depth", p["wet_bed_depth"], f"< column_height = {p['column_height']:g} m")
        if p["gate_speed"] > 0:
            gx = self._gate_x(p)
            if gx < p["column_width"] or gx + p["gate_thickness"] >= L:
                fail("gate_x", gx, f"column_width = {p['column_width']:g} <= gate_x and "
                     f"gate_x + gate_thickness < tank_length = {L:g} m")
            hg = self._gate_height(p)
            if not p["column_height"] < hg < Ht:
                fail("gate_height", hg, f"between column_height = {p['column_height']:g} and "
                     f"tank_height = {Ht:g} m")
        for name, x in self._gauges(p):
            if not 0 <= x <= L:
                fail(f"gauges[{name}]", x, f"0 <= x <= tank_length = {L:g} m")
        for name, x, z in self._sensors(p):
            if not (0 <= x <= L and 0 <= z <= Ht):
                fail(f"pressure_sensors[{name}]", (x, z), f"inside [0, {L:g}] x [0, {Ht:g}] m")

    @staticmethod
    def _gate_x(p):
        return p["column_width"] if p["gate_x"] is None else p["gate_x"]

    @staticmethod
    def _gate_height(p):
        return 0.5 * (p["column_height"] + p["tank_height"]) if p["gate_height"] is None else p["gate_height"]

    @staticmethod
    def _gauges(p):
        return _floats("gauges", p["gauges"], 1)

    @staticmethod
    def _sensors(p):
        return _floats("pressure_sensors", p["pressure_sensors"], 2)

    def reference_depth(self, p):
        return p["column_height"]

    def reference_velocity(self, p):
        """Ritter's dry-bed front speed 2 sqrt(g H): the fastest water of a dam break."""
        return 2.0 * math.sqrt(G * p["column_height"])

    def build_geometry(self, p, out_dir: Path | None):
        gate = None
        if p["gate_speed"] > 0:
            gate = GateSpec(x=self._gate_x(p), thickness=p["gate_thickness"],
                            height=self._gate_height(p), speed=p["gate_speed"])
        return build_dam_break(
            tank_length=p["tank_length"], tank_height=p["tank_height"],
            column_width=p["column_width"], column_height=p["column_height"],
            wet_bed_depth=p["wet_bed_depth"], gate=gate,
            gauges=[(n, x) for n, x in self._gauges(p)],
            pressure_sensors=[(n, x, z) for n, x, z in self._sensors(p)],
            profile_stations=400, out_dir=out_dir)

    def solver_defaults(self, solver: str, p) -> dict:
        """interFoam on a dry dam break (no gate, no wet bed): maxCo = maxAlphaCo = 1, as
        OpenFOAM's damBreak tutorial. Measured at ci (2026-12-22) against 0.5: Lobovsky's
        four gauges within 0.001 H of RMS (1,145 steps instead of 1,948; 127 s CPU
        instead of 206 s), Martin & Moyce's front error the same 1.86 %. The Janosi bore
        stays at 0.5: at 1.0 its fitted speed moves by 2.3 % (1.355 -> 1.386 m/s), so
        its time step is not converged there; its air band (`mesh_bands`) gets cells 3 dp
        tall: bore 1.35498 m/s against 1.35500 on the uniform mesh, 48,691 cells instead
        of 66,700, 167 s CPU instead of 227 s (2 dp: 53,360 cells, 1.35500 m/s, 178 s)."""
        if solver != "openfoam":
            return {}
        if p["wet_bed_depth"] == 0 and p["gate_speed"] == 0:
            return {"max_co": 1.0}
        return {"air_cell_factor": 3.0} if self._matches(p, "janosi") else {}

    def mesh_bands(self, p) -> tuple[float | None, float | None]:
        """The Janosi tank: air only above JANOSI_WATER_BAND x the column height (the
        bore and its breaker stay under the still column within the run's 0.5 s and meet
        no wall); no bands for the other dam breaks, whose water runs up the far wall."""
        if self._matches(p, "janosi"):
            return None, JANOSI_WATER_BAND * p["column_height"]
        return None, None

    # ---- which references apply -------------------------------------------------------
    @staticmethod
    def _is_martin_moyce(p) -> bool:
        return (math.isclose(p["column_height"], 2 * p["column_width"], rel_tol=1e-9)
                and p["wet_bed_depth"] == 0 and p["gate_speed"] == 0
                and p["tank_length"] >= 4 * p["column_width"])

    @staticmethod
    def _matches(p, preset: str) -> bool:
        ref = PRESETS[preset]
        default = {q.name: q.default for q in PARAMS}
        return all(p[k] == ref.get(k, default[k]) for k in _GEOMETRY_KEYS)

    def end_time(self, p):
        if p["end_time"] is not None:
            return p["end_time"]
        if self._matches(p, "janosi"):
            return 0.5
        if self._matches(p, "dualsphysics"):
            return 0.5
        if self._matches(p, "lobovsky"):
            return 6.5 * math.sqrt(LOBOVSKY_H / G)
        return 3.0 * math.sqrt(p["column_width"] / (2 * G))  # T = 3 on Martin & Moyce's scale

    def output_interval(self, p):
        return self.end_time(p) / 100.0

    def front_threshold(self, p) -> float:
        """Depth that counts as wet for the front [m]: 1 % of the column height over a
        dry bed; midway between the bed depth and Stoker's middle state over a wet bed."""
        if p["wet_bed_depth"] > 0:
            hm = stoker(p["column_height"], p["wet_bed_depth"]).hm
            return 0.5 * (p["wet_bed_depth"] + hm)
        return 0.01 * p["column_height"]

    def metrics(self, p, series: Series, dp: float) -> dict[str, Metric]:
        out: dict[str, Metric] = {}
        x_st = np.linspace(0.0, p["tank_length"], series.profile("front").shape[1])
        front = front_position(x_st, series.profile("front"), self.front_threshold(p))
        t = series.t
        if self._is_martin_moyce(p):
            out.update(_martin_moyce_metrics(t, front, p["column_width"]))
        if self._matches(p, "lobovsky"):
            out.update(_lobovsky_metrics(t, series))
        if self._matches(p, "janosi"):
            ref = stoker(p["column_height"], p["wet_bed_depth"]).bore_speed
            s = bore_speed(t, front, *JANOSI_WINDOW)
            out["bore_speed"] = Metric.against("bore_speed", s, ref, "m/s", 0.05, relative=True)
        if self._matches(p, "dualsphysics") and t[-1] >= 0.5 - 1e-9:
            xf = float(np.interp(0.5, t, front))
            out["front_at_0.5s"] = Metric.against("front_at_0.5s", xf, DUALSPHYSICS_FRONT, "m", 0.02,
                                                  relative=True)
        return out


def martin_moyce_shift(T, Z, t_max: float = MM_T_MAX, max_shift: float = MM_MAX_SHIFT):
    """Fit the experiment's time origin: the shift dT in [0, max_shift] (steps of 0.005)
    minimising max_i |Z_model(T_i - dT) / Z_i - 1| over Martin & Moyce's points T_i <=
    t_max. Returns (dT, relative errors at dT, relative errors at dT = 0).

    Why a shift: the experiment's clock started at the release of a membrane that took
    time to clear the column, so its early front lags any instantaneous-release model by
    a constant delay (an inviscid front also leads it at T = 0.8, where there is no
    other time scale). The fit has one parameter, bounded, and is reported.
    """
    Tm, Zm = martin_moyce()
    sel = Tm <= t_max + 1e-12
    Tm, Zm = Tm[sel], Zm[sel]
    raw = np.interp(Tm, T, Z) / Zm - 1.0
    best = (math.inf, 0.0, raw)
    for shift in np.arange(0.0, max_shift + 1e-12, 0.005):
        err = np.interp(Tm - shift, T, Z) / Zm - 1.0
        worst = float(np.max(np.abs(err)))
        if worst < best[0] - 1e-12:
            best = (worst, float(shift), err)
    return best[1], best[2], raw


def _martin_moyce_metrics(t, front, a) -> dict[str, Metric]:
    T = t * math.sqrt(2 * G / a)
    Z = front / a
    shift, err, raw = martin_moyce_shift(T, Z)
    k = int(np.argmax(np.abs(raw)))
    return {
        "front_error_raw": Metric("front_error_raw", float(raw[k]), None, float(raw[k]), "-"),
        "front_time_shift": Metric("front_time_shift", shift, None, None, "T"),
        "front_error": Metric("front_error", float(np.max(np.abs(err))), 0.0,
                              float(np.max(np.abs(err))), "-", 0.05,
                              bool(np.max(np.abs(err)) <= 0.05)),
    }


def _lobovsky_metrics(t, series: Series) -> dict[str, Metric]:
    out = {}
    T = t * math.sqrt(G / LOBOVSKY_H)
    for name in LOBOVSKY_GAUGE_X:
        if name not in series.columns:
            continue
        Tr, hr = lobovsky_gauge(name)
        rms = rms_error(T, series.columns[name] / LOBOVSKY_H, Tr, hr, LOBOVSKY_T_MAX)
        out[f"gauge_{name}_rms"] = Metric(f"gauge_{name}_rms", rms, 0.0, rms, "h/H", 0.05, bool(rms <= 0.05))
    return out
