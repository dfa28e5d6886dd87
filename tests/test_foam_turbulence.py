"""interFoam's Smagorinsky LES with SPH's SPS constants (`foam_cases.turbulence`)."""
from __future__ import annotations

import math

import pytest

from foam_cases.case import CaseSettings, case_files
from foam_cases.run import build_mesh
from foam_cases.turbulence import (SMAGORINSKY_CE, SMAGORINSKY_CS, rans_entries, rans_inflow,
                                   smagorinsky_ck, turbulence_properties)
from geometry.model import BoundaryKind
from geometry.dam_break import build_dam_break


def test_ck_gives_the_sps_smagorinsky_constant():
    """OpenFOAM's nu_t = Ck sqrt(Ck / Ce) Delta^2 sqrt(2 D:D) against (Cs Delta)^2 |S|:
    Cs^2 = Ck^1.5 / Ce^0.5; OpenFOAM's own defaults (Ck 0.094, Ce 1.048) are Cs 0.168."""
    ck = smagorinsky_ck()
    assert math.sqrt(ck ** 1.5 / math.sqrt(SMAGORINSKY_CE)) == pytest.approx(SMAGORINSKY_CS)
    assert ck == pytest.approx(0.0601, abs=1e-4)
    assert math.sqrt(0.094 ** 1.5 / math.sqrt(1.048)) == pytest.approx(0.168, abs=1e-3)


def test_turbulence_properties():
    assert turbulence_properties("laminar") == {"simulationType": "laminar"}
    les = turbulence_properties("smagorinsky")
    assert les["simulationType"] == "LES" and les["LES"]["LESModel"] == "Smagorinsky"
    assert les["LES"]["delta"] == "cubeRootVol"
    assert les["LES"]["SmagorinskyCoeffs"]["Ck"] == pytest.approx(smagorinsky_ck())
    with pytest.raises(ValueError, match="turbulence"):
        turbulence_properties("kOmega")
    with pytest.raises(ValueError, match="turbulence"):
        CaseSettings(end_time=1.0, output_interval=0.1, turbulence="kEpsilon")


def test_rans_inflow_and_boundary_conditions():
    """k0 = 1.5 (I U)^2 with I = 1 %, omega0 = k0 / (10 nu): nu_t = 10 nu at the inflow;
    wall functions on walls, fixed values on an inlet, inletOutlet elsewhere."""
    k0, w0 = rans_inflow(2.0, 1e-6)
    assert k0 == pytest.approx(1.5 * 0.02 ** 2) and k0 / w0 == pytest.approx(1e-5)
    with pytest.raises(ValueError, match="speed"):
        rans_inflow(0.0, 1e-6)
    kinds = {"walls": BoundaryKind.WALL, "inlet": BoundaryKind.INLET, "outlet": BoundaryKind.OUTLET,
             "atmosphere": BoundaryKind.ATMOSPHERE, "front": None}
    f = rans_entries(kinds, 2.0, 1e-6)
    assert f["k"]["internalField"] == pytest.approx(k0)
    assert f["omega"]["internalField"] == pytest.approx(w0)
    assert f["k"]["boundaryField"]["walls"]["type"] == "kqRWallFunction"
    assert f["omega"]["boundaryField"]["walls"]["type"] == "omegaWallFunction"
    assert f["nut"]["boundaryField"]["walls"]["type"] == "nutkWallFunction"
    assert f["k"]["boundaryField"]["inlet"] == {"type": "fixedValue", "value": pytest.approx(k0)}
    for p in ("outlet", "atmosphere"):
        assert f["omega"]["boundaryField"][p]["type"] == "inletOutlet"
        assert f["nut"]["boundaryField"][p]["type"] == "calculated"
    assert all(f[n]["boundaryField"]["front"] == {"type": "empty"} for n in f)


@pytest.mark.openfoam
def test_each_model_writes_only_its_own_fields(openfoam, tmp_path):
    dam = build_dam_break(tank_length=1.0, tank_height=0.5, column_width=0.3, column_height=0.2)
    mesh = build_mesh(dam, tmp_path, cell_size=0.02)
    for model, fields in (("laminar", set()), ("smagorinsky", {"0/nut"}),
                          ("kOmegaSST", {"0/nut", "0/k", "0/omega"})):
        s = CaseSettings(end_time=1.0, output_interval=0.1, turbulence=model)
        files = {f.path: f for f in case_files(dam, mesh, s)}
        assert files["constant/turbulenceProperties"].entries == turbulence_properties(model)
        assert {p for p in files if p in ("0/nut", "0/k", "0/omega")} == fields
        schemes = files["system/fvSchemes"].entries
        assert ("wallDist" in schemes) == (model == "kOmegaSST")
        if model == "smagorinsky":
            bcs = files["0/nut"].entries["boundaryField"]
            assert set(bcs) == set(mesh.patch_kinds)
            assert {b["type"] for b in bcs.values()} == {"zeroGradient", "empty"}
        if model == "kOmegaSST":  # no inflow: U = sqrt(g H) of the 0.2 m column
            k0, _ = rans_inflow(math.sqrt(9.81 * 0.2), s.nu_water)
            assert files["0/k"].entries["internalField"] == pytest.approx(k0)
