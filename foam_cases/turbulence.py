"""interFoam's turbulence model: laminar, or the Smagorinsky LES model with SPH's
sub-particle-scale constants, so both solvers close the roller the same way.

SPH's SPS closure (thesis eq. 3.28; Dalrymple & Rogers 2006) is the Smagorinsky eddy
viscosity with the particle spacing as filter width,

    nu_t = (Cs Delta)^2 |S|,   |S| = sqrt(2 S:S),   Cs = 0.12,   Delta = dp.

OpenFOAM's ``Smagorinsky`` (v1912, incompressible form) takes k from the local
equilibrium of production and dissipation, ``Ce k^1.5 / Delta = 2 Ck Delta sqrt(k) D:D``,
and sets nu_t = Ck Delta sqrt(k), i.e.

    nu_t = Ck sqrt(Ck / Ce) Delta^2 sqrt(2 D:D)  =  (Cs Delta)^2 |S|  with  Cs^2 = Ck^1.5 / Ce^0.5,

so Ck = (Cs^2 sqrt(Ce))^(2/3) gives SPH's Cs (Ck = 0.0601 for Cs = 0.12 at the default
Ce = 1.048; OpenFOAM's default Ck = 0.094 is Cs = 0.168). The filter width is
``cubeRootVol``, which on a one-cell-thick 2D mesh is sqrt(V / thickness), the cell
size: the SPH run's dp. nut is zeroGradient on every patch (no wall function, as the
SPH walls have none).
"""
from __future__ import annotations

import math

from foamlib import DimensionSet

TURBULENCE_MODELS = ("laminar", "smagorinsky")
SMAGORINSKY_CS = 0.12
"""Cs of SPH's SPS closure (thesis eq. 3.28, Cs = 0.12)."""
SMAGORINSKY_CE = 1.048
"""OpenFOAM's default Ce of the Smagorinsky model."""


def smagorinsky_ck(cs: float = SMAGORINSKY_CS, ce: float = SMAGORINSKY_CE) -> float:
    """Ck that makes OpenFOAM's Smagorinsky the classical (Cs Delta)^2 |S| model."""
    return (cs * cs * math.sqrt(ce)) ** (2.0 / 3.0)


def turbulence_properties(model: str) -> dict:
    """constant/turbulenceProperties entries for `model` (one of TURBULENCE_MODELS)."""
    if model not in TURBULENCE_MODELS:
        raise ValueError(f"turbulence must be one of {TURBULENCE_MODELS}, got {model!r}")
    if model == "laminar":
        return {"simulationType": "laminar"}
    return {"simulationType": "LES", "LES": {
        "LESModel": "Smagorinsky", "turbulence": True, "printCoeffs": True,
        "delta": "cubeRootVol", "cubeRootVolCoeffs": {"deltaCoeff": 1.0},
        "SmagorinskyCoeffs": {"Ck": smagorinsky_ck(), "Ce": SMAGORINSKY_CE},
    }}


def nut_entries(patches) -> dict:
    """0/nut (m^2/s, 0 at t = 0; zeroGradient on every patch, empty on front/back):
    `patches` maps patch name -> kind (None: empty)."""
    return {"dimensions": DimensionSet(length=2, time=-1), "internalField": 0.0,
            "boundaryField": {p: ({"type": "empty"} if k is None else {"type": "zeroGradient"})
                              for p, k in patches.items()}}


__all__ = ["SMAGORINSKY_CE", "SMAGORINSKY_CS", "TURBULENCE_MODELS", "nut_entries",
           "smagorinsky_ck", "turbulence_properties"]
