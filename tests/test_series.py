"""Probe-series file format: round trip, atomic writes, incremental writer."""
import os

import numpy as np
import pytest

from geometry import series as s
from geometry.probes import DepthGauge, DepthProfile

PROBES = [DepthGauge("H1", 0.3, 0.0, 0.6), DepthProfile("front", 0.0, 1.6, 3, 0.0, 0.6)]
META = {"scene": "dam_break", "solver": "sph", "quantity": "depth", "unit": "m",
        "probes": PROBES, "dp": 0.005, "note": "1.5", "empty": ""}


def _data():
    rng = np.random.default_rng(1)
    t = np.cumsum(rng.random(20)) * 1e-3
    cols = {"H1": rng.random(20) * np.pi, **s.profile_columns("front", rng.random((20, 3)))}
    cols["H1"][3] = np.nan
    return t, cols


def test_round_trip_exact(tmp_path):
    t, cols = _data()
    p = s.write_series(tmp_path / "depth.csv", t, cols, META)
    meta, t2, cols2 = s.read_series(p)
    assert np.array_equal(t, t2)
    assert list(cols2) == ["H1", "front:0", "front:1", "front:2"]
    for k in cols:
        assert np.array_equal(cols[k], cols2[k], equal_nan=True)  # bit-exact: shortest repr round-trips
    assert meta["scene"] == "dam_break" and meta["dp"] == 0.005
    assert meta["note"] == "1.5" and meta["empty"] == ""  # strings stay strings
    assert s.probes_from_meta(meta) == tuple(PROBES)
    assert s.profile_from_columns(cols2, "front").shape == (20, 3)
    text = p.read_text()
    assert text.startswith("# format: spillbench-series 1\n# scene: dam_break\n")
    assert "\nt,H1,front:0,front:1,front:2\n" in text


def test_empty_series_and_bad_input(tmp_path):
    p = s.write_series(tmp_path / "e.csv", [], {"a": []}, {})
    meta, t, cols = s.read_series(p)
    assert meta == {} and t.size == 0 and cols["a"].size == 0
    with pytest.raises(ValueError):
        s.write_series(tmp_path / "x.csv", [0.0, 0.0], {"a": [1, 2]}, {})
    with pytest.raises(ValueError):
        s.write_series(tmp_path / "x.csv", [0.0], {"a,b": [1]}, {})
    with pytest.raises(ValueError):
        s.write_series(tmp_path / "x.csv", [0.0], {"a": [1, 2]}, {})
    assert not (tmp_path / "x.csv").exists()


def test_atomic_no_final_file_until_complete(tmp_path, monkeypatch):
    t, cols = _data()
    final = tmp_path / "depth.csv"
    seen = {}
    real_replace = os.replace

    def spy(src, dst):
        seen["final_existed"] = os.path.exists(dst)
        seen["complete"] = s.read_series(src)[1].size == t.size
        real_replace(src, dst)

    monkeypatch.setattr(s.os, "replace", spy)
    s.write_series(final, t, cols, META)
    assert seen == {"final_existed": False, "complete": True}
    assert sorted(os.listdir(tmp_path)) == ["depth.csv"]


def test_atomic_failure_leaves_old_file(tmp_path, monkeypatch):
    t, cols = _data()
    final = tmp_path / "depth.csv"
    s.write_series(final, t, cols, META)
    before = final.read_bytes()
    calls = {"n": 0}
    real = s._format_row

    def failing(values):
        calls["n"] += 1
        if calls["n"] > 5:
            raise RuntimeError("killed mid-write")
        return real(values)

    monkeypatch.setattr(s, "_format_row", failing)
    with pytest.raises(RuntimeError):
        s.write_series(final, t, cols, META)
    assert final.read_bytes() == before
    assert sorted(os.listdir(tmp_path)) == ["depth.csv"]  # temp file removed


def test_series_writer_complete_and_interrupted(tmp_path):
    t, cols = _data()
    final = tmp_path / "run" / "depth.csv"
    with s.SeriesWriter(final, list(cols), META) as w:
        for i, ti in enumerate(t):
            w.append(ti, {k: v[i] for k, v in cols.items()})
            if i == 4:
                assert not final.exists()
                _, tp, _ = s.read_series(w.partial_path)  # flushed every row
                assert tp.size == 5
    assert final.exists() and not w.partial_path.exists()
    meta, t2, cols2 = s.read_series(final)
    assert np.array_equal(t2, t) and np.array_equal(cols2["front:1"], cols["front:1"])

    other = tmp_path / "run" / "broken.csv"
    with pytest.raises(RuntimeError):
        with s.SeriesWriter(other, ["a"], {"solver": "foam"}) as w2:
            w2.append(0.0, [1.0])
            w2.append(0.1, [2.0])
            raise RuntimeError("solver blew up")
    assert not other.exists()
    meta, tp, cp = s.read_series(w2.partial_path)
    assert meta == {"solver": "foam"} and np.array_equal(cp["a"], [1.0, 2.0])
    # a torn last row (no newline) is dropped with a warning
    with open(w2.partial_path, "a") as f:
        f.write("0.2,3.")
    with pytest.warns(UserWarning):
        _, tp, _ = s.read_series(w2.partial_path)
    assert tp.size == 2


def test_series_writer_rejects_bad_rows(tmp_path):
    w = s.SeriesWriter(tmp_path / "d.csv", ["a", "b"], {})
    w.append(0.0, [1, 2])
    with pytest.raises(ValueError):
        w.append(0.0, [1, 2])
    with pytest.raises(KeyError):
        w.append(1.0, {"a": 1})
    with pytest.raises(ValueError):
        w.append(1.0, [1])
    w.close()
    assert s.read_series(tmp_path / "d.csv")[1].tolist() == [0.0]
