"""interFoam's turbulence model: laminar, the Smagorinsky LES model with SPH's
sub-particle-scale constants (both solvers close the roller the same way), or the
k-omega SST RANS model (Menter 2003), the usual closure of VOF hydraulic-jump studies.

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

k-omega SST (``kOmegaSST``, OpenFOAM's defaults): k, omega and nut with wall functions
on the walls (kqRWallFunction, omegaWallFunction, nutkWallFunction), fixed values on a
prescribed inflow and ``inletOutlet`` elsewhere. The inflow and initial state is a weak
turbulence, I = 1 % of the reference speed U (the prescribed inflow speed, else
sqrt(g H) of the deepest water) with an eddy viscosity of 10 nu_water:

    k0 = 1.5 (I U)^2,   omega0 = k0 / (10 nu_water).
"""
from __future__ import annotations

import math

from foamlib import DimensionSet

from geometry.model import BoundaryKind

TURBULENCE_MODELS = ("laminar", "smagorinsky", "kOmegaSST")
INFLOW_INTENSITY = 0.01
"""I of the inflow and initial k (the module docstring)."""
INFLOW_EDDY_RATIO = 10.0
"""nu_t / nu_water of the inflow and initial omega."""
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
    if model == "kOmegaSST":
        return {"simulationType": "RAS", "RAS": {"RASModel": "kOmegaSST", "turbulence": True,
                                                 "printCoeffs": True}}
    return {"simulationType": "LES", "LES": {
        "LESModel": "Smagorinsky", "turbulence": True, "printCoeffs": True,
        "delta": "cubeRootVol", "cubeRootVolCoeffs": {"deltaCoeff": 1.0},
        "SmagorinskyCoeffs": {"Ck": smagorinsky_ck(), "Ce": SMAGORINSKY_CE},
    }}


def nut_entries(patches) -> dict:
    """0/nut of the LES model (m^2/s, 0 at t = 0; zeroGradient on every patch, empty on
    front/back): `patches` maps patch name -> kind (None: empty)."""
    return {"dimensions": DimensionSet(length=2, time=-1), "internalField": 0.0,
            "boundaryField": {p: ({"type": "empty"} if k is None else {"type": "zeroGradient"})
                              for p, k in patches.items()}}


def rans_inflow(speed: float, nu_water: float) -> tuple[float, float]:
    """(k0 [m^2/s^2], omega0 [1/s]) of the module docstring for reference speed U."""
    if not (math.isfinite(speed) and speed > 0 and nu_water > 0):
        raise ValueError(f"reference speed must be a finite number > 0 [m/s], got {speed!r}")
    k0 = 1.5 * (INFLOW_INTENSITY * speed) ** 2
    return k0, k0 / (INFLOW_EDDY_RATIO * nu_water)


def wall_conflict(turbulence: str, no_slip: bool) -> str | None:
    """Why walls with this slip condition cannot run under this closure (None: they
    can): k-omega SST's wall functions (kqRWallFunction, omegaWallFunction,
    nutkWallFunction; the log law of a wall at rest) assume a no-slip wall."""
    if turbulence == "kOmegaSST" and not no_slip:
        return ("the k-omega SST wall functions need no-slip walls; free slip runs laminar "
                "or smagorinsky")
    return None


def rans_entries(patches, speed: float, nu_water: float) -> dict[str, dict]:
    """{"k": ..., "omega": ..., "nut": ...} field entries of k-omega SST: `patches` maps
    patch name -> kind (a `geometry.model.BoundaryKind`, None: empty)."""
    k0, w0 = rans_inflow(speed, nu_water)
    walls = {"k": "kqRWallFunction", "omega": "omegaWallFunction", "nut": "nutkWallFunction"}
    out = {}
    for name, value, dims in (("k", k0, DimensionSet(length=2, time=-2)),
                              ("omega", w0, DimensionSet(time=-1)),
                              ("nut", 0.0, DimensionSet(length=2, time=-1))):
        bcs = {}
        for p, kind in patches.items():
            if kind is None:
                bcs[p] = {"type": "empty"}
            elif kind == BoundaryKind.WALL:
                bcs[p] = {"type": walls[name], "value": value}
            elif name == "nut":
                bcs[p] = {"type": "calculated", "value": 0.0}
            elif kind == BoundaryKind.INLET:
                bcs[p] = {"type": "fixedValue", "value": value}
            else:
                bcs[p] = {"type": "inletOutlet", "inletValue": value, "value": value}
        out[name] = {"dimensions": dims, "internalField": value, "boundaryField": bcs}
    return out


__all__ = ["INFLOW_EDDY_RATIO", "INFLOW_INTENSITY", "SMAGORINSKY_CE", "SMAGORINSKY_CS",
           "TURBULENCE_MODELS", "nut_entries", "rans_entries", "rans_inflow", "smagorinsky_ck",
           "turbulence_properties", "wall_conflict"]
