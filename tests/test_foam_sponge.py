"""The absorbing layer ahead of a held outlet in interFoam (`foam_cases.sponge`), the
sponge of `geometry.sponge` that the SPH outlet has too (no OpenFOAM needed: the
slabs, their rates and the case files; the ci matrix's interFoam jump run checks in
its solver log that every slab's fvOption was built on its cells, or the run is
``stable: false``)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from benchmarks.analytic import CHACHEREAU_CHANSON_CASES
from foam_cases.case import CaseSettings, case_files, outlet_sponge
from foam_cases.run import build_mesh
from foam_cases.sponge import MAX_SLABS, fv_options, sponge_slabs, topo_set_actions
from geometry.dam_break import build_dam_break
from geometry.hydraulic_jump import build_hydraulic_jump
from geometry.model import BoundaryKind
from geometry.sponge import SPONGE_RATE, sponge_rate

G = 9.81
CASE5 = CHACHEREAU_CHANSON_CASES[4]
CELL = 0.01


def _jump():
    return build_hydraulic_jump(layout="inflow", d1=CASE5.d1, q=CASE5.q, width=CASE5.width)


def test_slabs_cover_the_layer_with_the_quadratic_ramp():
    geo = _jump()
    d2 = geo.parameters["derived"]["d2"]
    (outlet,) = [b for b in geo.boundaries if b.kind == BoundaryKind.OUTLET]
    x_out = float(outlet.points[0][0])
    slabs = sponge_slabs(geo, d2, 3.0, G, CELL)
    assert 1 <= len(slabs) <= MAX_SLABS
    length = 3.0 * d2  # the outlet's foot is the bed, z = 0
    x0s = [s.box[0] for s in slabs]
    x1s = [s.box[2] for s in slabs]
    # contiguous from the outlet upstream, whole cells wide, L long in all
    assert x1s[0] == pytest.approx(x_out)
    np.testing.assert_allclose(x1s[1:], x0s[:-1])
    assert x_out - x0s[-1] == pytest.approx(length)
    widths = np.array(x1s[:-1]) - np.array(x0s[:-1])
    np.testing.assert_allclose(widths / CELL, np.round(widths / CELL), atol=1e-9)
    # rates: beta(s) at each slab's centre, strongest at the outlet, SPONGE_RATE sqrt(g/H)
    # times (1 - s/L)^2
    for s in slabs:
        centre = x_out - 0.5 * (s.box[0] + s.box[2])
        r = 1.0 - centre / length
        assert s.rate == pytest.approx(SPONGE_RATE * math.sqrt(G / d2) * r * r)
        assert s.tangent == pytest.approx((0.0, 1.0)) or s.tangent == pytest.approx((0.0, -1.0))
        top = geo.parameters["derived"]["channel_height"]
        assert s.box[1] <= 1e-12 and s.box[3] >= top - 1e-9  # bed to top
    assert all(a.rate > b.rate for a, b in zip(slabs, slabs[1:]))
    assert sponge_rate(length, length, d2, G) == 0.0 and sponge_rate(-0.01, length, d2, G) == 0.0


def test_no_layer_without_a_held_level_or_with_factor_zero():
    geo = _jump()
    assert sponge_slabs(geo, None, 3.0, G, CELL) == ()
    assert sponge_slabs(geo, geo.parameters["derived"]["d2"], 0.0, G, CELL) == ()


def test_fv_options_damp_only_along_the_segment():
    geo = _jump()
    slabs = sponge_slabs(geo, geo.parameters["derived"]["d2"], 3.0, G, CELL)
    opts = fv_options(slabs)
    assert list(opts) == [s.name for s in slabs]
    for s in slabs:
        c = opts[s.name]["explicitPorositySourceCoeffs"]
        assert c["cellZone"] == s.name and c["type"] == "fixedCoeff"
        k = c["fixedCoeffCoeffs"]
        assert k["alpha"] == [s.rate, 0.0, 0.0] and k["beta"] == [0.0, 0.0, 0.0]
        e1 = k["coordinateSystem"]["rotation"]["e1"]
        assert e1 == [s.tangent[0], 0.0, s.tangent[1]]  # the vertical: z in the mesh
    actions = topo_set_actions(slabs, CELL)
    assert [a["name"] for a in actions[::2]] == [s.name for s in slabs]
    assert {a["type"] for a in actions} == {"cellSet", "cellZoneSet"}


@pytest.mark.openfoam
def test_the_case_holds_the_sponge_only_where_a_tailwater_is_held(openfoam, tmp_path):
    jump = _jump()
    s = CaseSettings(end_time=1.0, output_interval=0.1, outlet_sponge=3.0)
    mesh = build_mesh(jump, tmp_path / "jump", cell_size=CELL)
    slabs = outlet_sponge(jump, mesh, s)
    assert slabs == sponge_slabs(jump, jump.parameters["derived"]["d2"], 3.0, G, CELL)
    files = {f.path: f for f in case_files(jump, mesh, s, sponge=slabs)}
    assert set(files["constant/fvOptions"].entries) == {sl.name for sl in slabs}
    topo = [a["name"] for a in files["system/topoSetDict"].entries["actions"]]
    assert all(sl.name in topo for sl in slabs)
    # a dam break holds no tailwater: no layer, no fvOptions, no topoSetDict
    dam = build_dam_break(tank_length=1.0, tank_height=0.5, column_width=0.3, column_height=0.2)
    mesh = build_mesh(dam, tmp_path / "dam", cell_size=0.02)
    assert outlet_sponge(dam, mesh, s) == ()
    paths = {f.path for f in case_files(dam, mesh, s)}
    assert "constant/fvOptions" not in paths and "system/topoSetDict" not in paths


def test_bad_outlet_sponge_is_refused():
    with pytest.raises(ValueError, match="outlet_sponge"):
        CaseSettings(end_time=1.0, output_interval=0.1, outlet_sponge=-1.0)
