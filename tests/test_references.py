"""Reference data loaders: shipped copies, monotone time, sensible ranges."""
import numpy as np
import pytest

from benchmarks import references as r


def _monotone(t):
    return bool(np.all(np.diff(t) > 0))


def test_martin_moyce():
    T, Z = r.martin_moyce()
    assert T.size == 15 and _monotone(T) and _monotone(Z)
    assert (T[0], Z[0]) == (0.832, 1.217)
    assert r.MARTIN_MOYCE_A == pytest.approx(0.05715)


def test_koshizuka_oka():
    T, Z = r.koshizuka_oka()
    assert (T[0], Z[0]) == (0.0, 1.0) and _monotone(T) and _monotone(Z) and Z[-1] < 4


@pytest.mark.parametrize("gauge", ["H1", "H2", "H3", "H4"])
def test_lobovsky_gauges(gauge):
    T, h = r.lobovsky_gauge(gauge)
    assert _monotone(T) and T[0] == 0.0 and T[-1] > 11
    assert h.shape == T.shape and 0.0 <= h.min() and h.max() <= 1.0
    sensors = r.lobovsky_gauge_sensors(gauge)
    assert len(sensors) == (1 if gauge == "H1" else 2)
    assert np.allclose(h, np.mean([v[1] for v in sensors.values()], axis=0))
    if gauge == "H1":
        assert h[0] == 1.0  # inside the initial column
    else:
        assert h[0] == 0.0  # dry before the front arrives


def test_lobovsky_gauge_unknown():
    with pytest.raises(KeyError):
        r.lobovsky_gauge("H5")


@pytest.mark.parametrize("sensor", [1, 2, 3, 4, "2L", "P1"])
def test_lobovsky_pressure(sensor):
    T, p = r.lobovsky_pressure(sensor)
    assert T.size == 2501 and _monotone(T) and T[-1] == pytest.approx(7.148, abs=1e-3)
    assert -0.1 < p.min() and 0.5 < p.max() < 3.1
    tp, pp = r.lobovsky_pressure_peak(sensor)
    assert pp >= p.max() and 2.0 < tp < 6.5


def test_pressure_sensor_mapping():
    heights = {k: v.z for k, v in r.LOBOVSKY_PRESSURE_SENSORS.items()}
    assert heights == {"1": 0.003, "2": 0.015, "3": 0.03, "4": 0.08, "2L": 0.015}
    for label, info in r.LOBOVSKY_PRESSURE_SENSORS.items():
        assert info.path.read_text().splitlines()[0] == f"# sensor {label}"
    # the lowest sensor sees the largest impact
    assert r.lobovsky_pressure_peak(1)[1] > r.lobovsky_pressure_peak(4)[1]


def test_reference_files_are_inside_the_package():
    assert r.REFERENCE_DIR.is_relative_to(r.Path(r.__file__).parent)
    assert (r.REFERENCE_DIR / "PROVENANCE.md").exists()
