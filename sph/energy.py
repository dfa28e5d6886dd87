"""Energy, mass and bed-pressure monitors of an SPH run, evaluated at every output time
beside the health checks of `sph.diagnostics`.

* Mechanical energy of the fluid, per unit width in 2D [J/m]:
  E = sum_i m_i (|v_i|^2 / 2 + g z_i) over the active fluid particles. In a closed
  scene E can only fall (viscosity, impacts and density diffusion dissipate; the
  elastic energy of the weakly compressible fluid, int p^2 / (2 rho c0^2), is
  (U/c0)^2 of it and not counted). With open boundaries the energy that came in and
  went out, `OpenBoundaryBudget.energy_in / energy_out`, is added to the balance: each
  particle that crosses an inlet or outlet carries m (|v|^2 / 2 + g z + p / rho), its
  kinetic and potential energy plus the flow work of the pressure on the section (the
  energy flux int rho u.n (|u|^2 / 2 + g z + p / rho) dA of a control volume, e.g. White,
  Fluid Mechanics, eq. 3.71; counted in `sph.open_boundaries`). The monitor is the
  energy growth
      G(t) = (E(t) - E(0) - (W_in(t) - W_out(t))) / (M0 g H),
  with M0 the initial fluid mass and H the initial fluid's height (its top minus its
  bottom): positive G is energy the scheme created. A run whose G exceeds the limit
  (`EnergyMonitor.limit`) stops as unstable.
* Mass balance: (M(t) - (M0 + M_in - M_out)) / M0 with M the mass of the active fluid
  particles; fluid that escaped the domain (left the neighbour grid) counts as lost.
* Pressure noise at the bed: the particle-scale scatter of the fluid pressure next to
  the bed. Fluid particles within 2 dp of a bed segment (a wall segment sloping less
  than 45 degrees; side walls are not bed) are binned along x in bins one kernel
  support (2h) wide; the noise is the RMS, over all of them, of the piezometric pressure
  p_i + rho0 g z_i minus its bin mean, divided by rho0 g H. Piezometric pressure removes
  the hydrostatic gradient across the 2 dp band and the bin mean removes the flow's own
  variation along the bed, so what is left is the particle-to-particle noise of the
  weakly compressible pressure field (acoustic waves, a too-stiff c0, clumping); it is
  about 0 for a tank at rest on its lattice.

`OpenBoundaryBudget` holds what the inlet/outlet zones moved across: the compiled open
pass that converts inlet particles to fluid (or fluid to outlet) adds the mass and energy
of each to ``ob_budget``; for closed scenes it stays zero. In a steady hydraulic jump the
growth falls at the rate the jump dissipates, rho g q Delta H (Delta H the head loss).
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from geometry.series import SeriesWriter
from sph.diagnostics import _distance_to_segments, _segments

FLUID = 0


@dataclass
class OpenBoundaryBudget:
    """Cumulative mass [kg/m in 2D] and energy [J/m] that crossed the open boundaries
    since t = 0 (in: through inlets into the fluid; out: through outlets). Zero for a
    closed scene; the inlet/outlet code adds to it as particles cross."""

    mass_in: float = 0.0
    mass_out: float = 0.0
    energy_in: float = 0.0
    energy_out: float = 0.0


def bed_segments(wall_lines, max_slope: float = 1.0) -> np.ndarray:
    """Wall segments (S, 2, 2) sloping less than `max_slope` (|dz| < max_slope |dx|)."""
    segs = _segments(wall_lines)
    if segs.shape[0] == 0:
        return segs
    d = segs[:, 1, :] - segs[:, 0, :]
    return segs[np.abs(d[:, 1]) < max_slope * np.abs(d[:, 0])]


class EnergyMonitor:
    """Built on the initial state; `__call__` gives the monitors' values at an output."""

    COLUMNS = ("kinetic", "potential", "energy_growth", "mass_error", "bed_pressure_noise")

    def __init__(self, *, rho0: float, gravity: float, dp: float, support: float, state, n: int,
                 wall_lines, limit: float = 0.1, body_force_x: float = 0.0):
        # no gravity (channel flows) or a body force doing work: M0 g H is no energy scale
        # and the force's work is not booked, so the growth is not monitored (NaN)
        self.tracked = gravity > 0.0 and body_force_x == 0.0
        self.rho0 = rho0
        self.g = gravity
        self.dp = dp
        self.bin = support
        self.limit = limit
        self.bed = bed_segments(wall_lines)
        fluid = np.asarray(state["kind"][:n]) == FLUID
        z = np.asarray(state["pos"][-1, :n], dtype=np.float64)[fluid]
        self.mass0 = float(np.sum(state["mass"][:n][fluid], dtype=np.float64))
        self.height = float(z.max() - z.min() + dp) if z.size else dp
        self.energy_scale = max(self.mass0 * gravity * self.height, 1e-300)
        self.pressure_scale = max(rho0 * gravity * self.height, 1e-300)
        ke, pe = self._energies(state, n)
        self.energy0 = ke + pe

    def _energies(self, state, n: int) -> tuple[float, float]:
        fluid = np.asarray(state["kind"][:n]) == FLUID
        m = np.asarray(state["mass"][:n], dtype=np.float64)[fluid]
        v = np.asarray(state["vel"][:, :n], dtype=np.float64)[:, fluid]
        z = np.asarray(state["pos"][-1, :n], dtype=np.float64)[fluid]
        return float(0.5 * np.sum(m * np.sum(v * v, axis=0))), float(self.g * np.sum(m * z))

    def bed_pressure_noise(self, state, n: int) -> float:
        if self.bed.shape[0] == 0:
            return 0.0
        fluid = np.asarray(state["kind"][:n]) == FLUID
        pos = np.asarray(state["pos"][:, :n], dtype=np.float64)[:, fluid]
        near = _distance_to_segments(pos[[0, -1]].T, self.bed) < 2.0 * self.dp
        if near.sum() < 2:
            return 0.0
        x, z = pos[0, near], pos[-1, near]
        piezo = np.asarray(state["press"][:n], dtype=np.float64)[fluid][near] + self.rho0 * self.g * z
        bins = np.floor((x - x.min()) / self.bin).astype(np.int64)
        count = np.bincount(bins)
        mean = np.bincount(bins, weights=piezo) / np.maximum(count, 1)
        resid = (piezo - mean[bins])[count[bins] > 1]
        if resid.size == 0:
            return 0.0
        return float(np.sqrt(np.mean(resid * resid)) / self.pressure_scale)

    def __call__(self, state, n: int, budget: OpenBoundaryBudget | None = None) -> dict:
        b = budget or OpenBoundaryBudget()
        ke, pe = self._energies(state, n)
        fluid = np.asarray(state["kind"][:n]) == FLUID
        mass = float(np.sum(state["mass"][:n][fluid], dtype=np.float64))
        growth = (ke + pe - self.energy0 - (b.energy_in - b.energy_out)) / self.energy_scale
        if not self.tracked:
            growth = float("nan")
        return {"kinetic": ke, "potential": pe, "energy_growth": growth,
                "mass_error": (mass - (self.mass0 + b.mass_in - b.mass_out)) / self.mass0,
                "bed_pressure_noise": self.bed_pressure_noise(state, n)}

    def cause(self, values: dict, t: float) -> str:
        """'' while the energy is bounded; else a sentence saying it grew."""
        g = values["energy_growth"]
        if (np.isfinite(g) and g <= self.limit) or (not self.tracked and np.isnan(g)):
            return ""
        return (f"mechanical energy grew by {g:.3g} M0 g H (limit {self.limit:.3g}) by t = {t:.6g} s: "
                "the scheme is creating energy (time step too large, or no dissipation)")


def budget_of(state) -> OpenBoundaryBudget:
    """The open-boundary budget the compiled step keeps in ``ob_budget`` (mass in, mass
    out, energy in, energy out: `sph.open_boundaries`; absent for closed scenes)."""
    b = state["ob_budget"] if "ob_budget" in getattr(state, "arrays", {}) else np.zeros(0)
    if b.size >= 4:
        return OpenBoundaryBudget(mass_in=float(b[0]), mass_out=float(b[1]),
                                  energy_in=float(b[2]), energy_out=float(b[3]))
    return OpenBoundaryBudget()


class MonitorLog:
    """``monitors.csv`` (the probe-series format): per output time the energy monitors
    and the health values; keeps their maxima in the run's ``monitors`` dict and names the
    cause when the energy is not bounded.

    Columns: kinetic, potential [J/m], energy_growth, mass_error, bed_pressure_noise
    (see the module docstring), density_deviation (max |rho/rho0 - 1|), escaped,
    through_wall [particles], dt_min [s] (the smallest step since the last output)."""

    COLUMNS = EnergyMonitor.COLUMNS + ("density_deviation", "escaped", "through_wall", "dt_min")

    def __init__(self, path: Path, energy: EnergyMonitor, meta: dict, record=None):
        self.energy = energy
        self.record = record  # record(series, t, row): the checkpoint's copy of each row
        meta = {k: v for k, v in meta.items() if k != "probes"}
        # energy_scale: M0 g H [J/m in 2D], the unit of energy_growth
        self.writer = SeriesWriter(path, self.COLUMNS, {**meta, "quantity": "monitors",
                                                        "energy_scale": energy.energy_scale})

    def replay(self, rows) -> None:
        """Rewrite rows restored from a checkpoint."""
        for row in rows:
            self.writer.append(row[0], row[1:])

    def update(self, t: float, state, n: int, health, dt: float, monitors: dict) -> tuple[str, dict]:
        """Evaluate, log and fold into `monitors`; returns (cause, where), cause '' if fine."""
        v = self.energy(state, n, budget_of(state))
        row = [v[c] for c in EnergyMonitor.COLUMNS] + [
            health.density_deviation, health.n_escaped, health.n_through_wall,
            dt if dt < 1e299 else float("nan")]
        self.writer.append(t, row)
        if self.record is not None:
            self.record("monitors", t, row)
        g = v["energy_growth"]
        monitors["max_energy_growth"] = (None if np.isnan(g) else
                                         max(monitors.get("max_energy_growth") or -np.inf, g))
        monitors["max_mass_error"] = max(monitors.get("max_mass_error", 0.0), abs(v["mass_error"]))
        monitors["max_bed_pressure_noise"] = max(monitors.get("max_bed_pressure_noise", 0.0),
                                                 v["bed_pressure_noise"])
        cause = self.energy.cause(v, t)
        if not cause:
            return "", {}
        fluid = np.nonzero(np.asarray(state["kind"][:n]) == FLUID)[0]
        speed = np.sum(np.asarray(state["vel"][:, :n], dtype=np.float64)[:, fluid] ** 2, axis=0)
        i = int(fluid[int(np.argmax(speed))]) if fluid.size else 0
        return cause + f"; fastest particle {i}", {"particle": i, "position": state["pos"][:, i].tolist()}

    def close(self) -> None:
        self.writer.close()

    def __enter__(self) -> "MonitorLog":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.writer.__exit__(exc_type, exc, tb)
