"""The hydrostatic tank: water at rest; pressure against P = rho0 g (d - z).

Checks the pressure field (sensors on the tank's centre line, all deeper than three
particle spacings at any resolution of the ladder) and the free surface at the centre.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from benchmarks.analytic import hydrostatic_pressure
from benchmarks.metrics import Metric
from benchmarks.scenes.base import Scene, Series
from benchmarks.scenes.params import Param, fail
from geometry.dam_break import build_hydrostatic

SENSOR_FRACTIONS = (0.1, 0.3, 0.5, 0.7)  # sensor heights / water depth
PRESSURE_TOLERANCE = 0.02  # issue 2: within 2 % of rho g d


class Hydrostatic(Scene):
    name = "hydrostatic"
    description = "tank of water at rest (pressure and surface settle to rho g d)"
    params = (
        Param("tank_length", float, 1.0, "m", "tank length", lo=0.0, hi=100.0, lo_open=True),
        Param("tank_height", float, 0.8, "m", "tank height", lo=0.0, hi=100.0, lo_open=True),
        Param("water_depth", float, 0.5, "m", "still-water depth", lo=0.0, hi=100.0, lo_open=True),
        Param("end_time", float, 1.0, "s", "simulated time", lo=0.0, hi=1.0e4, lo_open=True),
    )
    presets = {"tank": {}}
    default_preset = "tank"
    cells = {"ci": 25, "coarse": 40, "medium": 80, "fine": 160}

    def check(self, p):
        if p["water_depth"] >= p["tank_height"]:
            fail("water_depth", p["water_depth"], f"< tank_height = {p['tank_height']:g} m")

    def reference_depth(self, p):
        return p["water_depth"]

    def _sensors(self, p):
        x = 0.5 * p["tank_length"]
        return [(f"P{i + 1}", x, f * p["water_depth"]) for i, f in enumerate(SENSOR_FRACTIONS)]

    def build_geometry(self, p, out_dir: Path | None):
        return build_hydrostatic(tank_length=p["tank_length"], tank_height=p["tank_height"],
                                 water_depth=p["water_depth"], gauges=[("centre", 0.5 * p["tank_length"])],
                                 pressure_sensors=self._sensors(p), out_dir=out_dir)

    def end_time(self, p):
        return p["end_time"]

    def output_interval(self, p):
        return p["end_time"] / 20.0

    def metrics(self, p, series: Series, dp: float) -> dict[str, Metric]:
        """Time mean over the last half of the run of each sensor's pressure and of the
        centre depth; the pressure error is the largest relative error of the sensors."""
        late = series.t >= 0.5 * series.t[-1]
        d = p["water_depth"]
        errors = []
        for name, _x, z in self._sensors(p):
            measured = float(np.mean(series.columns[name][late]))
            exact = float(hydrostatic_pressure(d - z))
            errors.append((measured - exact) / exact)
        k = int(np.argmax(np.abs(errors)))
        depth = float(np.mean(series.columns["centre"][late]))
        return {
            "pressure_error": Metric("pressure_error", errors[k], 0.0, errors[k], "-",
                                     PRESSURE_TOLERANCE, bool(abs(errors[k]) <= PRESSURE_TOLERANCE)),
            "surface_depth": Metric.against("surface_depth", depth, d, "m", dp, relative=False),
        }
