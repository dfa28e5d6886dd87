"""interFoam's Smagorinsky LES with SPH's SPS constants (`foam_cases.turbulence`)."""
from __future__ import annotations

import math

import pytest

from foam_cases.case import CaseSettings, case_files
from foam_cases.run import build_mesh
from foam_cases.turbulence import (SMAGORINSKY_CE, SMAGORINSKY_CS, smagorinsky_ck,
                                   turbulence_properties)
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
        turbulence_properties("kOmegaSST")
    with pytest.raises(ValueError, match="turbulence"):
        CaseSettings(end_time=1.0, output_interval=0.1, turbulence="kEpsilon")


@pytest.mark.openfoam
def test_les_case_has_nut_and_laminar_has_none(openfoam, tmp_path):
    dam = build_dam_break(tank_length=1.0, tank_height=0.5, column_width=0.3, column_height=0.2)
    mesh = build_mesh(dam, tmp_path, cell_size=0.02)
    for model, has_nut in (("laminar", False), ("smagorinsky", True)):
        s = CaseSettings(end_time=1.0, output_interval=0.1, turbulence=model)
        files = {f.path: f for f in case_files(dam, mesh, s)}
        assert files["constant/turbulenceProperties"].entries == turbulence_properties(model)
        assert ("0/nut" in files) == has_nut
        if has_nut:
            bcs = files["0/nut"].entries["boundaryField"]
            assert set(bcs) == set(mesh.patch_kinds)
            assert {b["type"] for b in bcs.values()} == {"zeroGradient", "empty"}
