"""Cell zones with a momentum sink, the mechanism the lifting gate (`foam_cases.gate`)
and the outlet sponge (`foam_cases.sponge`) share.

A zone is a cellSet picked by ``boxToCell`` (cell centres inside the box, through the
whole one-cell slab) and a cellZone of the same name (``setToCellZone``: the porosity
model selects cellZones only). Its sink is an ``explicitPorositySource`` with the
``fixedCoeff`` porosity model, which adds

    -rho_ref (alpha + beta |U|) U        (interFoam: rho_ref -> the rho field)

to the momentum equation, alpha a vector of rates [1/s] in a Cartesian coordinate
system (e1, e2, e1 x e2), beta = 0. v1912 puts tr(Cd) on the diagonal of every
component (implicit) and takes the difference to the anisotropic Cd out again with the
previous iteration's U (explicit).
"""
from __future__ import annotations

FV_OPTION_TYPE = "explicitPorositySource"
RHO_REF = 1000.0
"""rho_ref of the fixedCoeff porosity model [kg/m^3] (the water's density)."""


def box_zone_actions(name: str, lo, hi) -> list[dict]:
    """topoSetDict actions: the cellSet `name` of the cells whose centres lie in the box
    lo-hi (3 coordinates each, mesh axes) and the cellZone `name` from it."""
    return [{"name": name, "type": "cellSet", "action": "new", "source": "boxToCell",
             "boxes": [[float(v) for v in lo], [float(v) for v in hi]]},
            {"name": name, "type": "cellZoneSet", "action": "new",
             "source": "setToCellZone", "set": name}]


def fixed_coeff_source(zone: str, alpha, e1=(1.0, 0.0, 0.0), e2=(0.0, 1.0, 0.0),
                       rho_ref: float = RHO_REF, duration: float | None = None) -> dict:
    """One fvOptions entry: the fixedCoeff sink of the module docstring on cellZone
    `zone`, rates `alpha` [1/s] along (e1, e2, e1 x e2); active from t = 0 for
    `duration` seconds (None: always)."""
    coeffs = {"selectionMode": "cellZone", "cellZone": zone}
    if duration is not None:
        coeffs.update({"timeStart": 0.0, "duration": float(duration)})
    coeffs.update({
        "type": "fixedCoeff", "active": True,
        "fixedCoeffCoeffs": {
            # [1/s]; v1912 reads dimensioned values without units
            "alpha": [float(a) for a in alpha],
            "beta": [0.0, 0.0, 0.0],  # [1/m]
            "rhoRef": float(rho_ref),
            "coordinateSystem": {"type": "cartesian", "origin": [0.0, 0.0, 0.0],
                                 "rotation": {"type": "axes", "e1": [float(v) for v in e1],
                                              "e2": [float(v) for v in e2]}},
        }})
    return {"type": FV_OPTION_TYPE, "active": True, f"{FV_OPTION_TYPE}Coeffs": coeffs}


__all__ = ["FV_OPTION_TYPE", "RHO_REF", "box_zone_actions", "fixed_coeff_source"]
