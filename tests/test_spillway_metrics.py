"""Spillway-chute metrics (benchmarks.scenes.spillway) on synthetic probe series: the
crest is rated at the head the run measured, and a jump with no position on the basin
profile (drowned up the chute, or no toe most of the window) fails instead of matching;
the chute's continuity counts the water it stores."""
from __future__ import annotations

import numpy as np
import pytest

from benchmarks.scenes import get_scene, resolve
from benchmarks.scenes.base import Series
from benchmarks.scenes.spillway import measured_head

N_STATIONS = 20


@pytest.fixture(scope="module")
def scene_and_params():
    scene = get_scene("spillway-chute")
    spec = resolve(scene, solver="sph", solver_params=(), preset="vattenfall",
                   sets={"end_time": "2", "window": "1"}, resolution="ci", dp=None, end_time=None)
    return scene, spec.params, scene._derived(spec.params)


def _series(d, *, head_depth, q, toe, chute_rise=0.0, q_toe=None):
    """Steady series at flow rate q, head gauge depth head_depth and the toe at x = toe
    (per sample; NaN: no deep station, the basin all shallow); the chute's depth d1
    rising at chute_rise m/s over its whole length, q_toe the toe section's flow (q)."""
    t = np.linspace(0.0, 2.0, 41)
    x = np.linspace(d["toe_x"], d["end_x"], N_STATIONS)
    d1, d2 = d["d1_lossless"], d["tail_depth"]
    toe = np.broadcast_to(np.asarray(toe, float), t.shape)
    cols = {"Q_crest": np.full_like(t, q), "Q_toe": np.full_like(t, q if q_toe is None else q_toe),
            "Q_down": np.full_like(t, q),
            "d_toe": np.full_like(t, d1), "d2": np.full_like(t, d2), "head": np.full_like(t, head_depth)}
    def depth(xk):  # deep from the toe on (chute stations too), d1 above it or with no toe
        return np.where(np.isfinite(toe) & (xk >= np.nan_to_num(toe, nan=np.inf)), d2, d1)

    for k, xk in enumerate(x):
        cols[f"toe:{k}"] = depth(xk)
    for k, xk in enumerate(np.linspace(0.0, d["toe_x"], N_STATIONS)):
        cols[f"chute:{k}"] = depth(xk) + chute_rise * t
    return Series(t, cols)


def test_crest_rated_at_the_measured_head(scene_and_params):
    scene, p, d = scene_and_params
    depth = d["reservoir_level"] - d["reservoir_floor_z"] - 0.02  # the reservoir 2 cm low
    q = 2.18 * (depth + d["reservoir_floor_z"] - d["crest_z"]) ** 1.5  # ~ its rating
    m = scene.metrics(p, _series(d, head_depth=depth, q=q, toe=d["toe_x"] + 0.3), 0.01)
    he = measured_head(depth, q, d)
    assert m["head"].value == pytest.approx(d["head"] - 0.02)  # the static level held
    assert he == pytest.approx(d["head"] - 0.02 + (q / depth) ** 2 / 19.62)  # + velocity head
    assert not m["head"].passed  # 2 cm of a 9.6 cm head is far beyond 3 %
    assert m["Q_crest"].reference == pytest.approx(2.18 * he ** 1.5)
    assert m["Q_crest"].passed  # the approach-velocity head is < 2 % of the flow


@pytest.mark.parametrize("toe, why", [("drowned", "deep at the crest section"),
                                      ("mostly none", "no toe most of the window")])
def test_jump_without_a_position_on_the_basin_fails(scene_and_params, toe, why):
    scene, p, d = scene_and_params
    depth = d["reservoir_level"] - d["reservoir_floor_z"]
    t = np.linspace(0.0, 2.0, 41)
    if toe == "drowned":
        x_toe = np.where(np.arange(t.size) % 2 == 0, np.nan, -1.0)  # all deep, up to the crest, or none
    else:
        x_toe = np.where(np.arange(t.size) % 3 == 0, d["toe_x"] + 0.3, np.nan)
    m = scene.metrics(p, _series(d, head_depth=depth, q=d["q_rating"], toe=x_toe), 0.01)
    assert np.isnan(m["jump_toe"].value) and m["jump_toe"].passed is False, why


def test_jump_on_the_basin_is_measured(scene_and_params):
    scene, p, d = scene_and_params
    depth = d["reservoir_level"] - d["reservoir_floor_z"]
    x_toe = d["toe_x"] + 0.05 * d["basin_length"]
    m = scene.metrics(p, _series(d, head_depth=depth, q=d["q_rating"], toe=x_toe), 0.01)
    step = (d["end_x"] - d["toe_x"]) / (N_STATIONS - 1)
    assert abs(m["jump_toe"].value - x_toe) <= step
    assert m["jump_toe"].passed


@pytest.mark.parametrize("stored, lost, passed", [(0.0, 0.0, True), (0.03, 0.0, True), (0.0, 0.03, False)])
def test_chute_balance_counts_the_water_the_chute_stores(scene_and_params, stored, lost, passed):
    """Q_crest - Q_toe = dV/dt: a chute that fills at 3 % of q (its depth rising over its
    length) passes that much less at the toe and balances; 3 % of q missing at the toe
    with no storage is water lost, beyond the 2 % tolerance."""
    scene, p, d = scene_and_params
    depth = d["reservoir_level"] - d["reservoir_floor_z"]
    q = d["q_rating"]
    rise = stored * q / d["toe_x"]  # m/s over the chute's length x_toe
    m = scene.metrics(p, _series(d, head_depth=depth, q=q, toe=d["toe_x"] + 0.3, chute_rise=rise,
                                 q_toe=q * (1.0 - stored - lost)), 0.01)
    scale = q / m["Q_crest"].reference  # the metrics' q is the crest rating at the measured head
    assert m["chute_storage"].value == pytest.approx(stored * scale, abs=1e-9)
    assert m["chute_balance"].value == pytest.approx(lost * scale, abs=1e-9)
    assert m["chute_balance"].passed is passed


def test_jump_pushed_up_the_chute_is_measured_there(scene_and_params):
    """A jump whose roller sits 4 cm up the chute has a position, 4 cm upstream of the
    momentum balance's (the chute toe): within the 10 % of the basin length, not a
    failure for being upstream of the basin's first station."""
    scene, p, d = scene_and_params
    depth = d["reservoir_level"] - d["reservoir_floor_z"]
    x_toe = d["toe_x"] - 0.04
    m = scene.metrics(p, _series(d, head_depth=depth, q=d["q_rating"], toe=x_toe), 0.01)
    step = d["toe_x"] / (N_STATIONS - 1)
    assert abs(m["jump_toe"].value - x_toe) <= step
    assert m["jump_toe"].error == pytest.approx(-0.04 / d["basin_length"], abs=step / d["basin_length"])
    assert m["jump_toe"].passed
