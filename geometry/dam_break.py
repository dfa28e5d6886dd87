"""Dam-break and hydrostatic-tank scenes: one gmsh model each, extracted into SceneGeometry.

Coordinates (metres): back wall at x = 0, bed at z = 0, downstream wall at
x = tank_length, open top (atmosphere) at z = tank_height.

Regions (physical surfaces of the gmsh model):

* ``water_column`` (WATER): [0, column_width] x [0, column_height];
* ``wet_bed`` (WATER, only if wet_bed_depth > 0): [x_wet, tank_length] x [0, wet_bed_depth]
  with x_wet = gate.x + gate.thickness if there is a gate, else column_width;
* ``gate`` (SOLID, only with a gate): [gate.x, gate.x + thickness] x [0, gate.height],
  resting on the bed; it moves up with velocity (0, speed) and stops after travelling
  1.2 * column_height (its bottom then sits at z = 1.2 * column_height);
* ``air`` (AIR): the rest of the tank.

Boundaries (physical curves): ``walls`` (WALL: back wall, bed -- including the bed under
the gate --, downstream wall; one polyline (0, Ht) -> (0, 0) -> (L, 0) -> (L, Ht)),
``atmosphere`` (ATMOSPHERE: the top, (L, Ht) -> (0, Ht)) and, with a gate, ``gate``
(MOVING_WALL: its upstream, top and downstream faces, which are internal curves of the
mesh). Polylines run with the fluid on their left (see `geometry.gmsh_model`).

Probes: a DepthGauge per gauge (names H1..Hn unless given), a PressureSensor per point
(P1..Pn unless given) and, for the dam break, the DepthProfile ``front`` along the whole
bed that tracks the surge front.

`bbox` (the SPH domain) is the tank with a margin m = 0.1 * tank_length on every side and a
top at max(2 * tank_height, gate top after its travel + m). `domain_polygon` is the tank
rectangle. `parameters` holds the builder's arguments as plain (JSON-friendly) data, except
`out_dir` (the written file is `msh_path`, ``<out_dir>/<scene>.msh``).
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Sequence

from geometry.gmsh_model import BoundarySpec, RegionSpec, build_scene_model
from geometry.model import BoundaryKind, RegionKind, SceneGeometry
from geometry.probes import DepthGauge, DepthProfile, PressureSensor

GATE_TRAVEL_FACTOR = 1.2  # the gate stops once its bottom is 1.2 * column_height up


@dataclass(frozen=True)
class GateSpec:
    """A solid gate [x, x + thickness] x [0, height] on the bed, lifted at `speed` [m/s]."""

    x: float
    thickness: float
    height: float
    speed: float


def _positive(name: str, value) -> float:
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value) \
            or value <= 0:
        raise ValueError(f"{name} must be a finite number > 0, got {value!r}")
    return float(value)


def _check(cond: bool, name: str, value, allowed: str) -> None:
    if not cond:
        raise ValueError(f"{name} = {value!r} is not allowed: must be {allowed}")


def _gauges(gauges, L: float, Ht: float) -> list[DepthGauge]:
    out = []
    for i, g in enumerate(gauges, start=1):
        name, x = (g if isinstance(g, (tuple, list)) else (f"H{i}", g))
        x = float(x)
        _check(0.0 <= x <= L, f"gauges[{i - 1}].x", x, f"inside the tank, 0 <= x <= {L}")
        out.append(DepthGauge(name=str(name), x=x, z_bed=0.0, z_top=Ht))
    return out


def _sensors(sensors, L: float, Ht: float) -> list[PressureSensor]:
    out = []
    for i, s in enumerate(sensors, start=1):
        name, x, z = (s if len(s) == 3 else (f"P{i}", *s))
        x, z = float(x), float(z)
        _check(0.0 <= x <= L and 0.0 <= z <= Ht, f"pressure_sensors[{i - 1}]", (x, z),
               f"inside the tank [0, {L}] x [0, {Ht}]")
        out.append(PressureSensor(name=str(name), x=x, z=z))
    return out


def _plain(v):
    """Arguments as JSON-friendly data: tuples -> lists, dataclasses -> dicts."""
    if isinstance(v, GateSpec):
        return asdict(v)
    if hasattr(v, "tolist"):  # numpy arrays and scalars
        return v.tolist()
    if isinstance(v, (tuple, list)):
        return [_plain(x) for x in v]
    return v


def _air_polygon(rects: Sequence[tuple[float, float, float]], L: float, Ht: float):
    """Tank minus bed-resting rectangles (a, b, h): walk their upper envelope, then the top."""
    pts: list[tuple[float, float]] = []
    x = 0.0
    for a, b, h in sorted(rects):
        if a > x:
            pts += [(x, 0.0), (a, 0.0)]
        pts += [(a, h), (b, h)]
        x = b
    if x < L:
        pts += [(x, 0.0), (L, 0.0)]
    pts += [(L, Ht), (0.0, Ht)]
    clean = [p for i, p in enumerate(pts) if i == 0 or p != pts[i - 1]]
    return tuple(clean)


def _rect(x0: float, z0: float, x1: float, z1: float):
    return ((x0, z0), (x1, z0), (x1, z1), (x0, z1))


def _tank_boundaries(L: float, Ht: float) -> list[BoundarySpec]:
    return [BoundarySpec("walls", BoundaryKind.WALL,
                         (((0.0, Ht), (0.0, 0.0)), ((0.0, 0.0), (L, 0.0)), ((L, 0.0), (L, Ht)))),
            BoundarySpec("atmosphere", BoundaryKind.ATMOSPHERE, (((L, Ht), (0.0, Ht)),))]


def _assemble(scene: str, regions, boundaries, probes, L: float, Ht: float, top: float,
              mesh_size, out_dir, parameters) -> SceneGeometry:
    msh = None if out_dir is None else Path(out_dir) / f"{scene}.msh"
    model = build_scene_model(regions, boundaries, mesh_size=mesh_size, msh_path=msh,
                              model_name=scene)
    m = 0.1 * L
    return SceneGeometry(scene=scene, dim=2, regions=model.regions,
                         boundaries=model.boundaries, probes=tuple(probes),
                         domain_polygon=model.domain_polygon,
                         bbox=(-m, -m, L + m, max(2.0 * Ht, top + m)),
                         msh_path=model.msh_path, parameters=parameters)


def build_dam_break(*, tank_length: float, tank_height: float, column_width: float,
                    column_height: float, wet_bed_depth: float = 0.0,
                    gate: GateSpec | None = None, gauges: Sequence = (),
                    pressure_sensors: Sequence = (), profile_stations: int = 200,
                    out_dir: str | Path | None = None,
                    mesh_size: float | None = None) -> SceneGeometry:
    """A 2D dam break: water column at the back wall, optional wet bed and lifting gate.

    gauges: x positions (named H1..Hn) or (name, x) pairs. pressure_sensors: (x, z) pairs
    (named P1..Pn) or (name, x, z) triples. mesh_size: gmsh element size, default
    min(tank_length, tank_height) / 20. With `out_dir` the mesh is written to
    ``<out_dir>/dam_break.msh`` (MSH 2.2); without it gmsh builds the model but does not
    mesh. Raises ValueError naming the field before gmsh is called.
    """
    params = {k: _plain(v) for k, v in dict(
        tank_length=tank_length, tank_height=tank_height, column_width=column_width,
        column_height=column_height, wet_bed_depth=wet_bed_depth, gate=gate, gauges=gauges,
        pressure_sensors=pressure_sensors, profile_stations=profile_stations,
        mesh_size=mesh_size).items()}
    L = _positive("tank_length", tank_length)
    Ht = _positive("tank_height", tank_height)
    cw = _positive("column_width", column_width)
    hc = _positive("column_height", column_height)
    _check(cw < L, "column_width", cw, f"< tank_length = {L}")
    _check(hc < Ht, "column_height", hc, f"< tank_height = {Ht}")
    d = float(wet_bed_depth)
    _check(math.isfinite(d) and 0.0 <= d < hc, "wet_bed_depth", wet_bed_depth,
           f"0 <= wet_bed_depth < column_height = {hc}")
    _check(isinstance(profile_stations, int) and profile_stations >= 2, "profile_stations",
           profile_stations, "an integer >= 2")
    if mesh_size is not None:
        _positive("mesh_size", mesh_size)
    top = Ht
    x_wet = cw
    rects = [(0.0, cw, hc)]
    regions = [RegionSpec("water_column", RegionKind.WATER, _rect(0.0, 0.0, cw, hc))]
    boundaries = _tank_boundaries(L, Ht)
    if gate is not None:
        _check(isinstance(gate, GateSpec), "gate", gate, "a GateSpec or None")
        gx = float(gate.x)
        t = _positive("gate.thickness", gate.thickness)
        hg = _positive("gate.height", gate.height)
        v = _positive("gate.speed", gate.speed)
        _check(cw <= gx, "gate.x", gx, f">= column_width = {cw} (downstream of the column)")
        _check(gx + t < L, "gate.x + gate.thickness", gx + t, f"< tank_length = {L}")
        _check(hc < hg < Ht, "gate.height", hg,
               f"column_height = {hc} < gate.height < tank_height = {Ht}")
        travel = GATE_TRAVEL_FACTOR * hc
        top = hg + travel
        x_wet = gx + t
        rects.append((gx, x_wet, hg))
        regions.append(RegionSpec("gate", RegionKind.SOLID, _rect(gx, 0.0, x_wet, hg),
                                  velocity=(0.0, v), travel=travel))
        boundaries.append(BoundarySpec("gate", BoundaryKind.MOVING_WALL, (
            ((gx, 0.0), (gx, hg)), ((gx, hg), (x_wet, hg)), ((x_wet, hg), (x_wet, 0.0)))))
    if d > 0.0:
        rects.append((x_wet, L, d))
        regions.append(RegionSpec("wet_bed", RegionKind.WATER, _rect(x_wet, 0.0, L, d)))
    regions.append(RegionSpec("air", RegionKind.AIR, _air_polygon(rects, L, Ht)))
    probes = (_gauges(gauges, L, Ht) + _sensors(pressure_sensors, L, Ht)
              + [DepthProfile(name="front", x0=0.0, x1=L, n=profile_stations, z_bed=0.0,
                              z_top=Ht)])
    return _assemble("dam_break", regions, boundaries, probes, L, Ht, top, mesh_size,
                     out_dir, params)


def build_hydrostatic(*, tank_length: float, tank_height: float, water_depth: float,
                      gauges: Sequence = (), pressure_sensors: Sequence = (),
                      out_dir: str | Path | None = None,
                      mesh_size: float | None = None) -> SceneGeometry:
    """A tank at rest: region ``water`` [0, L] x [0, water_depth] under region ``air``.

    Same boundaries, probes conventions, bbox rule and mesh file rule (``hydrostatic.msh``)
    as `build_dam_break`; there is no front profile.
    """
    params = {k: _plain(v) for k, v in dict(
        tank_length=tank_length, tank_height=tank_height, water_depth=water_depth,
        gauges=gauges, pressure_sensors=pressure_sensors, mesh_size=mesh_size).items()}
    L = _positive("tank_length", tank_length)
    Ht = _positive("tank_height", tank_height)
    d = _positive("water_depth", water_depth)
    _check(d < Ht, "water_depth", d, f"< tank_height = {Ht}")
    if mesh_size is not None:
        _positive("mesh_size", mesh_size)
    regions = [RegionSpec("water", RegionKind.WATER, _rect(0.0, 0.0, L, d)),
               RegionSpec("air", RegionKind.AIR, _rect(0.0, d, L, Ht))]
    probes = _gauges(gauges, L, Ht) + _sensors(pressure_sensors, L, Ht)
    return _assemble("hydrostatic", regions, _tank_boundaries(L, Ht), probes, L, Ht, Ht,
                     mesh_size, out_dir, params)
