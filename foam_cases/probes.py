"""The scene's probes as OpenFOAM function objects, and their output as probe series.

Definitions (the OpenFOAM side of `geometry.probes`):

* Depth (DepthGauge, each station of a DepthProfile): the integrated water fraction
  on the vertical line at x, ``depth = integral_{z_bed}^{z_top} alpha.water dz`` --
  the water volume per unit bed area above the line's foot, the VOF counterpart of
  SPH's depth (its integrated density / rho0). One vertical line per distinct x
  crosses the whole domain there; the cells it crosses and their face heights f_k
  come from a ``sets`` function object (`foam_cases.depth`), so the integral is exact
  for the cell-wise constant alpha: ``sum_k alpha_k * |[f_k, f_k+1] & [z_bed, z_top]|``.
  Each probe is read on two lines, 1e-4 cell sizes left and right of its x, and
  the two integrals averaged: inside a cell column both are that column's depth; on
  a mesh face (the stations of a profile often are) it is the mean of the columns
  on either side rather than whichever one the search happens to find.
* Flow rate (FlowSection): the water volume flow per unit width through the vertical
  segment x, z0..z1, ``q = integral_{z0}^{z1} alpha.water U_x dz`` [m^2/s] -- the same
  lines and cell weights as depth, with alpha.water * U_x of the crossed cells (the
  cell-centred counterpart of the phase flux alphaPhi through the faces there; the
  phase flux itself, summed over the section's faces and integrated every step, is
  the ``<section>:volume`` column of `foam_cases.sections`).
* Pressure (PressureSensor): ``p`` (with hRef at the top of the domain: the
  pressure relative to the atmosphere there) from a ``probes`` function object at
  the sensor point, moved 1e-4 cell sizes into the fluid when it lies on a wall,
  interpolated to the point (``cellPoint``: linear within the cell from the point
  values, which take the wall's face values on a wall), so a wall sensor reads the
  wall pressure rather than that of a cell centre half a cell away. In a corner the
  point value is the mean of the two walls' face values: at rest a head error of a
  quarter cell (rho g dx / 4).

* Velocity profile (VelocityProfile): at each of its points alpha.water and
  alpha.water U_x of the cell holding the point, on the same two lines as a depth
  probe (their mean), so that <alpha U_x> / <alpha> is the time-mean velocity of the
  water there, SPH's Shepard-interpolated one (`sph.probes`).

Sample points sit on the slab's mid-plane y = thickness / 2. Everything is evaluated
after the solver on every written time (one row per output interval, t = 0
included, exactly at the written times): depth from the written alpha.water over the
cells each line crosses (`foam_cases.depth`), pressure by the ``probes`` function
object of ``system/sampling`` run as ``interFoam -postProcess -dict system/sampling``.

Columns are named as the SPH side names them (`sph.probes.ProbeSampler`): the gauge
name for a DepthGauge, ``f"{profile.name}:{i}"`` for profile stations, the sensor
name for a PressureSensor, the section name for a FlowSection, ``<profile>:a:<i>`` and
``<profile>:au:<i>`` for a VelocityProfile; depth columns first, in probe order, then
flow rates, momentum fluxes, pressures and velocity profiles.
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from geometry.model import SceneGeometry
from geometry.probes import DepthGauge, DepthProfile, FlowSection, PressureSensor, VelocityProfile
from geometry.series import probe_to_dict, write_series
from foam_cases.depth import LineCells, line_series

PRESSURE_FO = "sensorPressure"
LIBS = ["libsampling.so"]


@dataclass(frozen=True)
class SampleColumn:
    """One vertical sampling line at x, through the whole depth of the domain there;
    every depth probe at this x integrates its samples."""

    x: float  # the x the line is at (nudged inside the domain)
    z0: float  # the line runs from just below the domain's bottom at x ...
    z1: float  # ... to just above its top

    def set_name(self, index: int) -> str:
        return f"line{index}"


@dataclass(frozen=True)
class DepthLine:
    """One depth column of the series: the mean over `columns` (the sampling lines
    just left and right of x) of their integrals over [z_bed, z_top]."""

    name: str
    columns: tuple[int, ...]
    z_bed: float
    z_top: float


@dataclass(frozen=True)
class ProfileLine:
    """A VelocityProfile on the sampling lines `columns`: its points' heights z."""

    probe: VelocityProfile
    columns: tuple[int, ...]

    @property
    def z(self) -> np.ndarray:
        return np.array(self.probe.points(), float)


@dataclass(frozen=True)
class ProbePlan:
    """Where OpenFOAM samples, and how samples become series columns."""

    columns: tuple[SampleColumn, ...]
    depths: tuple[DepthLine, ...]
    sensors: tuple[tuple[str, tuple[float, float, float]], ...]  # name, point (x, y, z)
    y: float
    flows: tuple[DepthLine, ...] = ()  # FlowSections: integral of alpha U_x over [z0, z1]
    profiles: tuple[ProfileLine, ...] = ()

    @property
    def names(self) -> list[str]:
        return ([d.name for d in self.depths] + [f.name for f in self.flows]
                + [f"{f.name}:momentum" for f in self.flows]
                + [name for name, _ in self.sensors] + self.profile_names)

    @property
    def profile_names(self) -> list[str]:
        """Each velocity profile's water-fraction columns, then its velocity columns."""
        out: list[str] = []
        for line in self.profiles:
            fraction, velocity = line.probe.columns()
            out += fraction + velocity
        return out


def _nudge_inside(x: float, z: float, polygon: np.ndarray, eps: float) -> tuple[float, float]:
    """Move (x, z) by eps along the inward normal of every edge of the CCW `polygon`
    it lies on (within eps), so that a point on a wall falls inside a cell."""
    p = np.array([x, z], float)
    q = p.copy()
    for a, b in zip(polygon, np.roll(polygon, -1, axis=0)):
        d = b - a
        L = math.hypot(*d)
        t = float((p - a) @ d) / (L * L)
        dist = abs(d[0] * (p[1] - a[1]) - d[1] * (p[0] - a[0])) / L
        if dist <= eps and -1e-9 <= t <= 1 + 1e-9:
            q += eps * np.array([-d[1], d[0]]) / L  # left of a CCW edge is inside
    return float(q[0]), float(q[1])


def _crossings(polygon: np.ndarray, x: float) -> list[float]:
    """z where the vertical line at x crosses the polygon's non-vertical edges."""
    out = []
    for a, b in zip(polygon, np.roll(polygon, -1, axis=0)):
        if (a[0] <= x < b[0]) or (b[0] <= x < a[0]):
            out.append(float(a[1] + (x - a[0]) * (b[1] - a[1]) / (b[0] - a[0])))
    return sorted(out)


def plan_probes(geometry: SceneGeometry, *, cell_size: float, thickness: float) -> ProbePlan:
    """Sample lines for the geometry's depth gauges and profiles, points for its
    pressure sensors. NotImplementedError when a depth line would cross the domain
    more than once (an overhang: the depth along it is not one water column)."""
    poly = np.asarray(geometry.domain_polygon, float)
    eps = 1e-4 * cell_size
    wanted: list[tuple[str, float, float, float]] = []  # name, x, z_bed, z_top
    flows: list[tuple[str, float, float, float]] = []  # name, x, z0, z1
    sensors = []
    profiles: list[VelocityProfile] = []
    for probe in geometry.probes:
        if isinstance(probe, VelocityProfile):
            profiles.append(probe)
        elif isinstance(probe, FlowSection):
            flows.append((probe.name, probe.x, probe.z0, probe.z1))
        elif isinstance(probe, DepthGauge):
            wanted.append((probe.name, probe.x, probe.z_bed, probe.z_top))
        elif isinstance(probe, DepthProfile):
            wanted += [(f"{probe.name}:{i}", x, probe.z_bed, probe.z_top)
                       for i, x in enumerate(probe.stations())]
        elif isinstance(probe, PressureSensor):
            x, z = _nudge_inside(probe.x, probe.z, poly, eps)
            sensors.append((probe.name, (x, 0.5 * thickness, z)))
    columns: list[SampleColumn] = []
    index: dict[float, int] = {}  # line x -> column
    sides: dict[float, tuple[int, ...]] = {}  # probe x -> its columns
    x_lo, x_hi = float(poly[:, 0].min()) + eps, float(poly[:, 0].max()) - eps
    for name, x, _, _ in wanted + flows + [(v.name, v.x, v.z0, v.z1) for v in profiles]:
        x = float(x)
        if x in sides:
            continue
        picked = []
        for xs in (x - eps, x + eps):  # both sides: a station on a mesh face gets the mean
            xi = min(max(xs, x_lo), x_hi)
            if xi not in index:
                cross = _crossings(poly, xi)
                if len(cross) != 2:
                    raise NotImplementedError(
                        f"depth probe {name!r} at x = {x:g}: the vertical line crosses the "
                        f"domain boundary {len(cross)} times (at z = {cross}); OpenFOAM depth "
                        "lines need one water column (bed below, open top above)")
                index[xi] = len(columns)
                columns.append(SampleColumn(x=xi, z0=cross[0] - eps, z1=cross[1] + eps))
            if index[xi] not in picked:
                picked.append(index[xi])
        sides[x] = tuple(picked)
    depths = tuple(DepthLine(name, sides[float(x)], float(zb), float(zt))
                   for name, x, zb, zt in wanted)
    sections = tuple(DepthLine(name, sides[float(x)], float(z0), float(z1))
                     for name, x, z0, z1 in flows)
    return ProbePlan(columns=tuple(columns), depths=depths, sensors=tuple(sensors),
                     y=0.5 * thickness, flows=sections,
                     profiles=tuple(ProfileLine(v, sides[float(v.x)]) for v in profiles))


def line_specs(plan: ProbePlan) -> list[tuple[str, tuple, tuple]]:
    """(set name, start, end) of every depth sampling line (`foam_cases.depth`)."""
    return [(c.set_name(i), (c.x, plan.y, c.z0), (c.x, plan.y, c.z1))
            for i, c in enumerate(plan.columns)]


def function_objects(plan: ProbePlan) -> dict:
    """The pressure sensors' ``probes`` function object (empty without sensors), for
    ``system/sampling``; depth is integrated from the fields (`foam_cases.depth`)."""
    if not plan.sensors:
        return {}
    return {PRESSURE_FO: {
        "type": "probes", "libs": LIBS,
        "interpolationScheme": "cellPoint",
        "fields": ["p"],
        "probeLocations": np.array([p for _, p in plan.sensors], float),
    }}


# ---------------------------------------------------------------- reading the output

def _time_dirs(folder: Path) -> list[tuple[float, Path]]:
    out = []
    if folder.is_dir():
        for d in folder.iterdir():
            try:
                out.append((float(d.name), d))
            except ValueError:
                continue
    return sorted(out)


_PROBE_HEAD = re.compile(r"^#\s*Probe\s+(\d+)\s*\(([^)]*)\)")


def read_pressures(case_dir: str | Path, plan: ProbePlan) -> tuple[np.ndarray, np.ndarray]:
    """(t, p (n_times, n_sensors)) from postProcessing/<PRESSURE_FO>/<start>/p; a
    sensor OpenFOAM did not find in the mesh is NaN."""
    root = Path(case_dir) / "postProcessing" / PRESSURE_FO
    pts = np.array([p for _, p in plan.sensors], float).reshape(-1, 3)
    t_all: list[float] = []
    v_all: list[np.ndarray] = []
    for _, d in _time_dirs(root):
        path = d / "p"
        if not path.is_file():
            continue
        located: dict[int, int] = {}  # column in the file -> sensor index
        body = []
        for line in path.read_text().splitlines():
            m = _PROBE_HEAD.match(line)
            if m:
                xyz = np.array([float(v) for v in m.group(2).split()])
                near = int(np.argmin(np.linalg.norm(pts - xyz, axis=1)))
                located[len(located)] = near
            elif line.strip() and not line.startswith("#"):
                body.append(line)
        for line in body:
            vals = line.split()
            t = float(vals[0])
            if t_all and t <= t_all[-1]:
                continue
            row = np.full(len(plan.sensors), np.nan)
            for col, sensor in located.items():
                if col + 1 < len(vals):
                    row[sensor] = float(vals[col + 1])
            t_all.append(t)
            v_all.append(row)
    return np.array(t_all), np.array(v_all).reshape(len(t_all), len(plan.sensors))


def _on(t_target: np.ndarray, t: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Rows of v at the times t_target (matched to 1e-9 relative), NaN where absent."""
    out = np.full((t_target.size, v.shape[1]), np.nan)
    if t.size:
        k = np.clip(np.searchsorted(t, t_target), 0, t.size - 1)
        for i, (tt, kk) in enumerate(zip(t_target, k)):
            for j in (kk - 1, kk):
                if 0 <= j < t.size and abs(t[j] - tt) <= 1e-9 * max(1.0, abs(tt)):
                    out[i] = v[j]
    return out


def collect_series(case_dir: str | Path, plan: ProbePlan, n_cells: int,
                   lines: list[LineCells] | None) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """(t, columns) of every probe, on the union of the sampled times (NaN where a
    quantity has no sample at a time); `lines` from `foam_cases.depth.read_line_cells`."""
    if plan.depths or plan.flows or plan.profiles:
        td, dv, fv, mv, av, uv = line_series(
            case_dir, n_cells, lines, [(d.columns, d.z_bed, d.z_top) for d in plan.depths],
            [(f.columns, f.z_bed, f.z_top) for f in plan.flows],
            [(p.columns, p.z) for p in plan.profiles])
    else:
        td, dv, fv, mv, av, uv = (np.zeros(0),) + (np.zeros((0, 0)),) * 5
    tp, pv = read_pressures(case_dir, plan) if plan.sensors else (np.zeros(0), np.zeros((0, 0)))
    t = np.union1d(td, tp)
    cols: dict[str, np.ndarray] = {}
    dd = _on(t, td, dv)
    for i, d in enumerate(plan.depths):
        cols[d.name] = dd[:, i]
    ff = _on(t, td, fv)
    for i, f in enumerate(plan.flows):
        cols[f.name] = ff[:, i]
    mm = _on(t, td, mv)
    for i, f in enumerate(plan.flows):
        cols[f"{f.name}:momentum"] = mm[:, i]
    pp = _on(t, tp, pv)
    for i, (name, _) in enumerate(plan.sensors):
        cols[name] = pp[:, i]
    fraction, velocity = _on(t, td, av), _on(t, td, uv)
    k = 0
    for line in plan.profiles:
        for a_name, au_name in zip(*line.probe.columns()):
            cols[a_name], cols[au_name] = fraction[:, k], velocity[:, k]
            k += 1
    return t, cols


def column_unit(name: str, probe_units: dict[str, str]) -> str:
    """The unit of a series column from its name (`probe_units`: probe name -> unit)."""
    for suffix, unit in ((":volume", "m^2"), (":momentum", "m^3/s^2")):
        if name.endswith(suffix):
            return unit
    parts = name.split(":")
    if len(parts) == 3 and parts[1] in ("a", "au"):
        return "-" if parts[1] == "a" else "m/s"
    return probe_units.get(name, "m")


def write_probe_series(path: str | Path, geometry: SceneGeometry, t: np.ndarray,
                       columns: dict[str, np.ndarray], meta: dict) -> Path:
    """probes.csv in the common format (`geometry.series.write_series`)."""
    unit = {PressureSensor: "Pa", FlowSection: "m^2/s"}
    kinds = {p.name: unit.get(type(p), "m") for p in geometry.probes}
    units = {name: column_unit(name, kinds) for name in columns}
    header = {"solver": "openfoam", "scene": geometry.scene, **meta,
              "units": units, "probes": [probe_to_dict(p) for p in geometry.probes]}
    return write_series(path, t, columns, header)
