"""`sph.output.write_vtp` writes through VTK's own modules (not pyvista); this reads its
files back with pyvista, as ParaView users and `tests/test_validation.py` do, and checks
every point, vertex cell and array survives, in 2D (x-z plane) and 3D."""
from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

from sph.output import write_vtp


def _state(dim, n_alloc, rng):
    return {"pos": rng.random((dim, n_alloc)), "vel": rng.random((dim, n_alloc)),
            "kind": (np.arange(n_alloc) % 3).astype(np.int8),
            "rho": 1000 + rng.random(n_alloc), "press": rng.random(n_alloc) * 1e4,
            "mass": np.full(n_alloc, 0.4)}


@pytest.mark.parametrize("dim", [2, 3])
def test_vtp_round_trip(tmp_path, dim):
    rng = np.random.default_rng(dim)
    state, n = _state(dim, 50, rng), 37  # only the first n particles are live
    path = write_vtp(tmp_path / "particles_00000.vtp", state, n)
    cloud = pv.read(path)
    assert cloud.n_points == n and cloud.n_verts == n  # one vertex cell per particle
    xyz = np.asarray(cloud.points)
    if dim == 2:
        np.testing.assert_array_equal(xyz[:, [0, 2]], state["pos"][:, :n].T)
        assert not xyz[:, 1].any()
        np.testing.assert_array_equal(np.asarray(cloud["velocity"])[:, [0, 2]], state["vel"][:, :n].T)
    else:
        np.testing.assert_array_equal(xyz, state["pos"][:, :n].T)
        np.testing.assert_array_equal(np.asarray(cloud["velocity"]), state["vel"][:, :n].T)
    for name, key in (("kind", "kind"), ("density", "rho"), ("pressure", "press"), ("mass", "mass")):
        np.testing.assert_array_equal(np.asarray(cloud[name]), state[key][:n])
    assert np.asarray(cloud["kind"]).dtype == np.int8
    assert [p.name for p in tmp_path.iterdir()] == ["particles_00000.vtp"]  # no temp file left
