"""A level inlet keeps its reservoir calm at a fine spacing (`sph.open_boundaries.level_speeds`).

Flather's speed u_ext + sqrt(g / H) (H - d), set directly from the depth d on the line one
kernel support inside the fluid, closes a loop of gain about one (a piston step dU raises
the level at the line by H dU / sqrt(g H), which returns -dU) with the band's delay; it
rang at the Vattenfall reservoir's inlet from dp 5.4 mm down (not at 6.0 mm and above),
and the reservoir sagged 6 mm under its held level. The boundary's speed now follows
Flather's through a filter of 8 band crossings of a long wave.

The run: the spillway chute with a 0.4 m reservoir (the shortest the head gauge allows is
4 Hd = 0.38 m) at the coarse spacing (5 particles across d1, dp 5.4 mm), 1 s. Judged: the
rms of the horizontal velocity of the fluid within 0.05 m of the inlet buffer at the last
output, against 0.03 m/s. Measured 2026-12-24 at 0.5 / 1.0 s: 0.019 / 0.011 m/s with the
filter, 0.093 / 0.092 m/s with Flather's speed set directly; the ci reservoir (9 mm), where
it never rang, 0.011-0.016 m/s. So 0.03 is twice the calm level's worst and a third of the
ringing's. 13,516 particles, about 100 s on one core.
"""
from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

from benchmarks.run import run, solver_params
from benchmarks.scenes import get_scene, resolve
from sph.open_boundary_specs import INLET

CALM_RMS = 0.03  # [m/s]
NEAR_INLET = 0.05  # [m] downstream of the buffer's downstream column


@pytest.mark.slow
def test_level_inlet_keeps_the_reservoir_calm_at_a_fine_spacing(tmp_path):
    spec = resolve(get_scene("spillway-chute"), solver="sph", solver_params=solver_params("sph"),
                   preset=None, sets={"reservoir_length": "0.4", "window": "0.5"},
                   resolution="coarse", dp=None, end_time=1.0)
    rec = run(spec, tmp_path, progress=False)
    assert rec["stable"], rec["cause"]
    frame = pv.read(sorted((tmp_path / "vtk").glob("particles_*.vtp"))[-1])
    kind, x, u = frame["kind"], frame.points[:, 0], frame["velocity"][:, 0]
    x_buffer = x[kind == INLET].max()
    near = (kind == 0) & (x < x_buffer + NEAR_INLET)
    assert np.count_nonzero(near) > 100  # a reservoir's worth of columns, not a stray few
    assert u[near].std() < CALM_RMS, u[near].std()
    # and the reservoir holds its level: the head over the crest within 3 % of the held one
    assert abs(rec["metrics"]["head"]["error"]) <= 0.03, rec["metrics"]["head"]
