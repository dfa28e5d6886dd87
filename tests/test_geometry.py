"""Unit tests of geometry/: gmsh model, dam-break and hydrostatic builders, particle sampling."""
from __future__ import annotations

import re

import numpy as np
import pytest

from geometry.dam_break import GateSpec, build_dam_break, build_hydrostatic
from geometry.model import BoundaryKind, RegionKind
from geometry.particles import ParticleKind, points_in_polygon, sample_particles
from geometry.probes import DepthGauge, DepthProfile, PressureSensor
from gmsh_helpers import by_name, read_groups

LOBOVSKY = dict(tank_length=1.61, tank_height=0.6, column_width=0.6, column_height=0.3)
JANOSI = dict(tank_length=2.0, tank_height=0.3, column_width=0.38, column_height=0.15,
              wet_bed_depth=0.018, gate=GateSpec(x=0.38, thickness=0.012, height=0.2, speed=1.5))


@pytest.fixture(scope="module")
def lobovsky(tmp_path_factory):
    out = tmp_path_factory.mktemp("lobovsky")
    return build_dam_break(**LOBOVSKY, gauges=[0.3, ("H_far", 1.2)],
                           pressure_sensors=[(1.61, 0.003)], out_dir=out)


@pytest.fixture(scope="module")
def janosi(tmp_path_factory):
    return build_dam_break(**JANOSI, out_dir=tmp_path_factory.mktemp("janosi"))


def test_dam_break_msh_file_and_groups(lobovsky):
    path = lobovsky.msh_path
    assert path is not None and path.name == "dam_break.msh" and path.exists()
    assert path.read_text().splitlines()[1].startswith("2.2 ")
    assert not [p for p in path.parent.iterdir() if p.name.endswith(".tmp.msh")]
    assert read_groups(path) == {(2, "water_column"), (2, "air"),
                                 (1, "walls"), (1, "atmosphere")}
    import meshio

    mesh = meshio.read(path)
    assert {"water_column", "air", "walls", "atmosphere"} <= set(mesh.field_data)
    assert len(mesh.cells_dict["triangle"]) > 100


def test_dam_break_extracted_polygons(lobovsky):
    g = lobovsky
    assert g.scene == "dam_break" and g.dim == 2
    assert [r.name for r in g.regions] == ["water_column", "air"]
    col = by_name(g.regions, "water_column")
    assert col.kind == RegionKind.WATER
    np.testing.assert_allclose(col.polygon, [[0, 0], [0.6, 0], [0.6, 0.3], [0, 0.3]], atol=1e-12)
    air = by_name(g.regions, "air")
    assert air.kind == RegionKind.AIR
    np.testing.assert_allclose(air.polygon, [[0.6, 0], [1.61, 0], [1.61, 0.6], [0, 0.6],
                                             [0, 0.3], [0.6, 0.3]], atol=1e-12)
    assert air.area + col.area == pytest.approx(1.61 * 0.6)
    assert g.water_area == pytest.approx(0.18)
    walls = by_name(g.boundaries, "walls")
    assert walls.kind == BoundaryKind.WALL
    np.testing.assert_allclose(walls.points, [[0, 0.6], [0, 0], [1.61, 0], [1.61, 0.6]], atol=1e-12)
    atm = by_name(g.boundaries, "atmosphere")
    assert atm.kind == BoundaryKind.ATMOSPHERE
    np.testing.assert_allclose(atm.points, [[1.61, 0.6], [0, 0.6]], atol=1e-12)
    np.testing.assert_allclose(g.domain_polygon, [[0, 0], [1.61, 0], [1.61, 0.6], [0, 0.6]],
                               atol=1e-12)
    assert g.bbox == pytest.approx((-0.161, -0.161, 1.771, 1.2))


def test_dam_break_probes_and_parameters(lobovsky):
    g = lobovsky
    assert g.probes[:2] == (DepthGauge("H1", 0.3, 0.0, 0.6), DepthGauge("H_far", 1.2, 0.0, 0.6))
    assert g.probes[2] == PressureSensor("P1", 1.61, 0.003)
    front = g.probes[3]
    assert isinstance(front, DepthProfile) and front.name == "front"
    assert (front.x0, front.x1, front.n) == (0.0, 1.61, 200)
    assert g.parameters["column_width"] == 0.6 and g.parameters["gate"] is None
    assert g.parameters["gauges"] == [0.3, ["H_far", 1.2]]


def test_janosi_model(janosi):
    g = janosi
    assert read_groups(g.msh_path) == {(2, "water_column"), (2, "gate"), (2, "wet_bed"),
                                       (2, "air"), (1, "walls"), (1, "atmosphere"), (1, "gate")}
    gate = by_name(g.regions, "gate")
    assert gate.kind == RegionKind.SOLID and gate.velocity == (0.0, 1.5)
    assert gate.travel == pytest.approx(1.2 * 0.15)
    np.testing.assert_allclose(gate.polygon, [[0.38, 0], [0.392, 0], [0.392, 0.2], [0.38, 0.2]],
                               atol=1e-12)
    wet = by_name(g.regions, "wet_bed")
    np.testing.assert_allclose(wet.polygon, [[0.392, 0], [2, 0], [2, 0.018], [0.392, 0.018]],
                               atol=1e-12)
    faces = by_name(g.boundaries, "gate")
    assert faces.kind == BoundaryKind.MOVING_WALL
    np.testing.assert_allclose(faces.points, [[0.38, 0], [0.38, 0.2], [0.392, 0.2], [0.392, 0]],
                               atol=1e-12)
    np.testing.assert_allclose(by_name(g.boundaries, "walls").points,
                               [[0, 0.3], [0, 0], [2, 0], [2, 0.3]], atol=1e-12)
    total = sum(r.area for r in g.regions)
    assert total == pytest.approx(2.0 * 0.3)
    assert g.water_area == pytest.approx(0.38 * 0.15 + (2.0 - 0.392) * 0.018)
    assert g.bbox[3] == pytest.approx(max(0.6, 0.2 + 0.18 + 0.2))


def test_no_out_dir_means_no_file():
    g = build_dam_break(**LOBOVSKY)
    assert g.msh_path is None and len(g.regions) == 2


def test_lobovsky_particles(lobovsky):
    dp = 0.01
    p = sample_particles(lobovsky, dp)
    assert p.pos.shape == (2, p.n) and p.pos.dtype == np.float64
    assert p.kind.dtype == np.int8 and p.body.dtype == np.int16
    fluid = p.pos[:, p.kind == ParticleKind.FLUID]
    assert fluid.shape[1] == 60 * 30
    assert fluid.shape[1] * dp**2 == pytest.approx(lobovsky.water_area)
    np.testing.assert_allclose(fluid.min(axis=1), [0.005, 0.005])
    np.testing.assert_allclose(fluid.max(axis=1), [0.595, 0.295])
    wall = p.pos[:, p.kind == ParticleKind.FIXED_WALL]
    np.testing.assert_allclose(wall.min(axis=1), [-0.025, -0.025])
    np.testing.assert_allclose(wall.max(axis=1), [1.635, 0.595])
    # three layers on each side, filled corners: 3 x (60 + 60 + 161 + 2 x 3)
    assert wall.shape[1] == 3 * (60 + 60 + 161 + 6)
    back = wall[:, wall[0] < 0]
    assert set(np.round(back[0], 6)) == {-0.025, -0.015, -0.005}
    assert p.count(ParticleKind.MOVING_WALL) == 0 and np.all(p.body == -1)
    assert min_distance(p.pos) >= 0.999 * dp


def min_distance(pos, chunk=512):
    best = np.inf
    for s in range(0, pos.shape[1], chunk):
        a = pos[:, s:s + chunk]
        d2 = (a[0][:, None] - pos[0][None]) ** 2 + (a[1][:, None] - pos[1][None]) ** 2
        d2[np.arange(a.shape[1]), np.arange(s, s + a.shape[1])] = np.inf
        best = min(best, float(d2.min()))
    return np.sqrt(best)


def test_janosi_particles(janosi):
    dp = 0.004
    p = sample_particles(janosi, dp)
    gate_idx = [r.name for r in janosi.regions].index("gate")
    moving = p.kind == ParticleKind.MOVING_WALL
    assert moving.sum() > 0
    m = p.pos[:, moving]
    assert np.all((m[0] > 0.38) & (m[0] < 0.392) & (m[1] > 0) & (m[1] < 0.2))
    assert np.all(p.body[moving] == gate_idx) and np.all(p.body[~moving] == -1)
    fluid = p.pos[:, p.kind == ParticleKind.FLUID]
    assert np.all((fluid[0] < 0.38) | (fluid[0] > 0.392))
    up, down = fluid[:, fluid[0] < 0.38], fluid[:, fluid[0] > 0.392]
    assert up.shape[1] > 0 and down.shape[1] > 0
    assert down[1].max() < 0.018 and up[1].max() < 0.15
    # lattice rounding: the error is at most about half a spacing along the water edges
    perimeter = 2 * (0.38 + 0.15) + 2 * (1.608 + 0.018)
    assert abs(fluid.shape[1] * dp**2 - janosi.water_area) <= 0.5 * dp * perimeter
    assert min_distance(p.pos[:, p.pos[0] < 0.6]) >= 0.999 * dp


def test_sampling_is_fast():
    import time

    g = build_dam_break(**LOBOVSKY)
    t0 = time.perf_counter()
    p = sample_particles(g, 0.0012)
    assert p.n > 120_000
    assert time.perf_counter() - t0 < 2.0


def test_shared_edge_point_in_exactly_one_polygon():
    a = np.array([[0, 0], [1, 0], [1, 1], [0, 1]], float)
    b = a + [1, 0]
    x = np.array([1.0, 1.0, 0.5, 1.5])
    z = np.array([0.5, 0.25, 0.5, 0.5])
    ia, ib = points_in_polygon(a, x, z), points_in_polygon(b, x, z)
    assert np.all(ia ^ ib)


def test_hydrostatic(tmp_path):
    g = build_hydrostatic(tank_length=1.0, tank_height=0.5, water_depth=0.2,
                          gauges=[0.5], pressure_sensors=[(0.0, 0.1)], out_dir=tmp_path)
    assert g.scene == "hydrostatic" and g.msh_path == tmp_path / "hydrostatic.msh"
    assert read_groups(g.msh_path) == {(2, "water"), (2, "air"), (1, "walls"), (1, "atmosphere")}
    np.testing.assert_allclose(by_name(g.regions, "water").polygon,
                               [[0, 0], [1, 0], [1, 0.2], [0, 0.2]], atol=1e-12)
    assert g.water_area == pytest.approx(0.2)
    assert [type(q) for q in g.probes] == [DepthGauge, PressureSensor]
    p = sample_particles(g, 0.02)
    assert p.count(ParticleKind.FLUID) == 50 * 10


@pytest.mark.parametrize("override, field", [
    (dict(tank_length=-1.0), "tank_length"),
    (dict(tank_height=0.0), "tank_height"),
    (dict(column_width=2.0), "column_width"),
    (dict(column_height=0.7), "column_height"),
    (dict(wet_bed_depth=0.3), "wet_bed_depth"),
    (dict(profile_stations=1), "profile_stations"),
    (dict(gate=GateSpec(x=0.5, thickness=0.01, height=0.4, speed=1.0)), "gate.x"),
    (dict(gate=GateSpec(x=0.6, thickness=0.01, height=0.2, speed=1.0)), "gate.height"),
    (dict(gate=GateSpec(x=0.6, thickness=0.01, height=0.7, speed=1.0)), "gate.height"),
    (dict(gate=GateSpec(x=0.6, thickness=0.0, height=0.4, speed=1.0)), "gate.thickness"),
    (dict(gate=GateSpec(x=0.6, thickness=0.01, height=0.4, speed=-1.0)), "gate.speed"),
    (dict(gate=GateSpec(x=1.6, thickness=0.05, height=0.4, speed=1.0)), "gate.x + gate.thickness"),
    (dict(gauges=[2.0]), "gauges[0]"),
    (dict(pressure_sensors=[(0.5, 0.9)]), "pressure_sensors[0]"),
])
def test_invalid_arguments_name_the_field(override, field):
    with pytest.raises(ValueError, match=rf"^{re.escape(field)}(?!\w)"):
        build_dam_break(**{**LOBOVSKY, **override})


def test_invalid_hydrostatic_and_sampling():
    with pytest.raises(ValueError, match="water_depth"):
        build_hydrostatic(tank_length=1.0, tank_height=0.5, water_depth=0.6)
    g = build_hydrostatic(tank_length=1.0, tank_height=0.5, water_depth=0.2)
    with pytest.raises(ValueError, match="dp"):
        sample_particles(g, 0.0)
    with pytest.raises(ValueError, match="n_layers"):
        sample_particles(g, 0.01, n_layers=-1)
