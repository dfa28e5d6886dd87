"""The interFoam case dictionaries of a scene, as Python data (OpenFOAM v1912 syntax).

`case_files` returns every file of the case as a `CaseFile` (path relative to the case,
entries, header class); `write_case` applies the caller's overrides (`extra`) and
writes them through foamlib (`foam_cases.foamio`). Laminar two-phase flow
(water/air, interFoam with MULES; an LES option, below), the settings of OpenFOAM's
own laminar damBreak tutorial, with:

* only the patches the mesh has, each with the boundary conditions of its kind
  (the entries: `foam_cases.boundaries`):
  walls no-slip (``noSlip``, ``fixedFluxPressure``, ``zeroGradient``), the atmosphere
  open (``pressureInletOutletVelocity``, ``totalPressure`` p0 = 0, ``inletOutlet``
  alpha = 0 inflow), front/back ``empty``;
* an inlet (INLET, `OpenBoundaries` from ``parameters["derived"]``): the prescribed
  supercritical inflow, per face from the patch's face centres: alpha.water
  ``fixedValue`` 1 below z = d1 and 0 above, U ``fixedValue`` (v1, 0, 0) below d1 and
  0 above, p_rgh ``fixedFluxPressure``;
* an inlet that holds a reservoir level instead (``{"kind": "level", "level": H}``,
  the spillway's reservoir or the jump's tank: the crest or the gate decides the flow;
  a design speed q / H it carries is not imposed, only used in the total pressure):
  p_rgh ``prghTotalPressure`` with the hydrostatic p of the level H plus the dynamic
  pressure of the design speed (`foam_cases.boundaries.level_inlet_bc`: the static
  pressure of the outlet below made the interface cells at the inlet a surface jet),
  U ``pressureInletOutletVelocity``, alpha.water ``inletOutlet`` with water below H,
  so the level H is held at the inlet section and the inflow is whatever the pressure
  drives through it (SPH holds the same level with its Flather inlet);
* a flow-fed tank's inlet (``{"kind": "flow", "level": H, "velocity": q / H}``, the
  jump's tank fed by a pump): the prescribed inflow above with d1 = H, so q enters
  over the inlet segment (which lies wholly below the initial level H) and the tank's
  level rises or falls until the gate passes q (SPH's flow inlet prescribes the same);
* an outlet (OUTLET) that holds the tailwater level d2 by its static pressure:
  p_rgh ``prghPressure``, which fixes p (not p_rgh) on each face and sets p_rgh =
  p - rho_f g (hRef - z) with the face's own density rho_f. p is the hydrostatic
  state of a level d2 under the atmosphere at the top, the same state as the initial
  field (`foam_cases.initial`): ``p = rho_w g (d2 - z) + rho_a g (hRef - d2)`` below
  d2, ``rho_a g (hRef - z)`` above. Why not a fixed p_rgh: p_rgh = p - rho g (hRef - z)
  is only constant (``(rho_a - rho_w) g (hRef - d2)`` in the water, 0 in the air) for
  the right phase on each face; water above d2 would then see p = rho_w g (hRef - z),
  an overpressure of a water column up to the top, and air below d2 a suction of
  ``rho_w g (hRef - d2)``, both driving the level away from d2. With p fixed, water
  above d2 meets the atmosphere's pressure and runs out, air below d2 meets the
  tailwater's pressure and is pushed back in: the level is held. alpha.water
  ``inletOutlet`` (water below d2, air above for backflow; zeroGradient outflow), U
  ``pressureInletOutletVelocity``;
* laminar, or the Smagorinsky LES model with SPH's SPS constants
  (`foam_cases.turbulence`; ``turbulence``), with its 0/nut;
* initial velocities per water zone from ``parameters["derived"]["initial_velocity"]``
  (setFields ``volVectorFieldValue U``), at rest elsewhere;
* the initial alpha.water from the WATER regions: setFields with one ``zoneToCell``
  per water cellZone (the mesh is conforming, so a cell is all water or all air);
* a lifting gate (`foam_cases.gate`): ``system/topoSetDict`` with its row cellSets
  and ``constant/fvOptions`` with their penalization sinks, only when the scene has one;
* an absorbing layer ahead of a held outlet (`foam_cases.sponge`, the sponge of
  `geometry.sponge` that SPH has too): ``constant/fvOptions`` sinks on slabs of cells,
  only when the scene holds a tailwater and ``outlet_sponge`` > 0;
* flow sections (`foam_cases.sections`): their faceSets / faceZones in
  ``system/topoSetDict`` and a ``surfaceFieldValue`` of the phase flux per section in the
  controlDict, only when the scene has flow sections;
* ``constant/hRef`` at the top of the domain, so that p = p_rgh + rho g (hRef - z)
  is the pressure relative to the atmosphere at the top: the hydrostatic pressure in
  the water is then rho_w g (depth below the surface) plus rho_air g (air column
  above the surface), about 10 Pa per metre of air;
* fields written every output interval at exactly those times (``writeControl
  adjustable``); the probes' function objects live in ``system/sampling`` and run
  after the solver on every written time (t = 0 included).
"""
from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from foamlib import DimensionSet

from geometry.model import BoundaryKind, RegionKind, SceneGeometry, level_inlet_speed
from foam_cases.boundaries import ALPHA, OpenBoundaries, bc
from foam_cases.foamio import deep_merge, write_foam_file
from foam_cases.gate import FV_OPTIONS, TOPO_SET, Gate, fv_options, topo_set_dict
from foam_cases.mesh import FoamMesh, patch_face_centres
from foam_cases.sections import SectionPlan
from foam_cases.sections import function_objects as section_functions
from foam_cases.sections import topo_set_actions as section_actions
from foam_cases.sponge import SpongeSlab, sponge_slabs
from foam_cases.sponge import fv_options as sponge_fv_options
from foam_cases.sponge import topo_set_actions as sponge_actions
from foam_cases.turbulence import (TURBULENCE_MODELS, nut_entries, rans_entries,
                                   turbulence_properties, wall_conflict)

NON_ORTHOGONAL_LIMIT = 0.33
"""psi of the ``limited corrected`` snGrad and laplacian schemes: the explicit
non-orthogonal correction is limited to psi / (1 - psi) = 0.5 of the orthogonal part
(OpenFOAM User Guide, snGradSchemes), as the v1912 tutorials do on non-orthogonal meshes."""


@dataclass(frozen=True, kw_only=True)
class CaseSettings:
    """Physical and numerical settings of one interFoam case (SI units)."""

    end_time: float
    output_interval: float
    max_co: float = 0.5
    max_alpha_co: float | None = None  # default: max_co
    n_procs: int = 1
    gravity: float = 9.81
    rho_water: float = 1000.0
    nu_water: float = 1.0e-6
    rho_air: float = 1.0
    nu_air: float = 1.48e-5
    sigma: float = 0.07
    n_correctors: int = 3
    n_alpha_corr: int = 2
    n_alpha_subcycles: int = 1
    initial_dt: float | None = None  # default: a tenth of `max_delta_t`
    write_precision: int = 10
    outlet_sponge: float = 0.0  # absorbing layer ahead of a held outlet, in held depths
    turbulence: str = "laminar"  # foam_cases.turbulence.TURBULENCE_MODELS
    no_slip: bool = True  # walls: U = 0 (False: free slip, the ``slip`` condition)

    def __post_init__(self) -> None:
        for name in ("end_time", "output_interval", "max_co", "gravity", "rho_water",
                     "nu_water", "rho_air", "nu_air"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
        if self.output_interval > self.end_time:
            raise ValueError(f"output_interval = {self.output_interval!r} must be <= "
                             f"end_time = {self.end_time!r}")
        if not (isinstance(self.n_procs, int) and self.n_procs >= 1):
            raise ValueError(f"n_procs must be an integer >= 1, got {self.n_procs!r}")
        if not (isinstance(self.outlet_sponge, (int, float)) and math.isfinite(self.outlet_sponge)
                and self.outlet_sponge >= 0):
            raise ValueError(f"outlet_sponge must be a finite number >= 0, "
                             f"got {self.outlet_sponge!r}")
        if self.turbulence not in TURBULENCE_MODELS:
            raise ValueError(f"turbulence must be one of {TURBULENCE_MODELS}, "
                             f"got {self.turbulence!r}")
        if not isinstance(self.no_slip, bool):
            raise ValueError(f"no_slip must be true or false, got {self.no_slip!r}")
        conflict = wall_conflict(self.turbulence, self.no_slip)
        if conflict:
            raise ValueError(f"no_slip = {self.no_slip} with turbulence = {self.turbulence}: "
                             f"{conflict}")

    @property
    def alpha_co(self) -> float:
        return self.max_co if self.max_alpha_co is None else self.max_alpha_co


@dataclass(frozen=True)
class CaseFile:
    """One file of the case: path relative to the case folder, entries, header."""

    path: str
    entries: dict[str, Any]
    class_: str = "dictionary"
    compact: bool = False  # one line per top-level entry (big lists: much faster)

    @property
    def location(self) -> str:
        return str(Path(self.path).parent)


# ---------------------------------------------------------------- boundary conditions

def open_boundaries(geometry: SceneGeometry, mesh: FoamMesh,
                    s: CaseSettings) -> OpenBoundaries | None:
    """The inflow / outflow of the scene from ``parameters["derived"]`` (as
    `geometry.hydraulic_jump` records it): ``inlet = {"kind": "velocity", "depth": d1,
    "velocity": v1}`` or ``{"kind": "flow", "level": H, "velocity": q / H}`` (the
    prescribed inflow, over the faces below the depth / level) or ``{"kind": "level",
    "level": H}`` (the
    level H held by the inlet's total pressure, the flow whatever the downstream
    control passes: a reservoir, the jump's tank; a ``velocity`` or ``mean_speed`` it
    carries is only the design estimate q / H, as `sph.open_boundary_specs.from_geometry`
    reads it, and sets the dynamic part of that total pressure) and ``outlet_level``
    (d2; None: free outfall). None when the mesh has no INLET or OUTLET patch;
    ValueError when it has an inlet the parameters do not describe."""
    patches = [p for p, k in mesh.patch_kinds.items()
               if k in (BoundaryKind.INLET, BoundaryKind.OUTLET)]
    if not patches:
        return None
    derived = dict(geometry.parameters.get("derived") or {})
    depth = velocity = held = None
    speed = 0.0
    if any(mesh.patch_kinds[p] == BoundaryKind.INLET for p in patches):
        inlet = derived.get("inlet")
        if isinstance(inlet, Mapping) and inlet.get("kind") == "level" and "level" in inlet:
            held = float(inlet["level"])
            speed = level_inlet_speed(inlet)
            if not (math.isfinite(speed) and speed >= 0):
                raise ValueError(f"scene {geometry.scene!r}: inlet speed {speed!r} must be "
                                 "finite and >= 0")
            if not (math.isfinite(held) and held > 0):
                raise ValueError(f"scene {geometry.scene!r}: inlet level {held!r} must be "
                                 "finite and > 0")
            inlet = None  # the level is held, no prescribed inflow
        elif not isinstance(inlet, Mapping) or "velocity" not in inlet or not (
                "depth" in inlet or "level" in inlet):
            raise ValueError(f"scene {geometry.scene!r} has an inlet patch but its "
                             "parameters['derived']['inlet'] gives no depth (or level) and "
                             f"velocity: {inlet!r}")
        if inlet is not None:
            depth = float(inlet["depth"] if "depth" in inlet else inlet["level"])
            velocity = float(inlet["velocity"])
            if not (math.isfinite(depth) and depth > 0 and math.isfinite(velocity)):
                raise ValueError(f"scene {geometry.scene!r}: inlet depth {depth!r} / "
                                 f"velocity {velocity!r} must be finite, depth > 0")
    level = derived.get("outlet_level")
    return OpenBoundaries(
        inlet_depth=depth, inlet_velocity=velocity,
        outlet_level=None if level is None else float(level), h_ref=h_ref_value(geometry),
        rho_water=float(s.rho_water), rho_air=float(s.rho_air), gravity=float(s.gravity),
        face_z={p: patch_face_centres(mesh.case_dir, p)[:, 2] for p in patches},
        inlet_level=held, inlet_speed=speed)


def _field(mesh: FoamMesh, name: str, dims: DimensionSet, internal,
           open_: OpenBoundaries | None = None, no_slip: bool = True) -> CaseFile:
    cls = "volVectorField" if name == "U" else "volScalarField"
    if cls == "volScalarField" and isinstance(internal, np.ndarray):
        if np.all(internal == internal.flat[0]):
            internal = float(internal.flat[0])
        elif internal.shape in ((3,), (6,), (9,)):  # foamlib would write a uniform vector
            raise ValueError(f"0/{name}: a nonuniform scalar field of {internal.size} cells "
                             "cannot be written unambiguously; use a finer mesh")
    return CaseFile(f"0/{name}", {
        "dimensions": dims,
        "internalField": internal,
        "boundaryField": {p: bc(k, name, p, open_, no_slip) for p, k in mesh.patch_kinds.items()},
    }, cls)


def p_rgh_field(mesh: FoamMesh, internal, open_: OpenBoundaries | None = None) -> CaseFile:
    """0/p_rgh with a uniform value or one value per cell (`foam_cases.initial`)."""
    return _field(mesh, "p_rgh", DimensionSet(mass=1, length=-1, time=-2), internal, open_)


def alpha_field(mesh: FoamMesh, internal, open_: OpenBoundaries | None = None) -> CaseFile:
    """0/alpha.water with a uniform value or one value per cell."""
    return _field(mesh, ALPHA, DimensionSet(), internal, open_)


def u_field(mesh: FoamMesh, internal, open_: OpenBoundaries | None = None,
            no_slip: bool = True) -> CaseFile:
    """0/U with a uniform vector or one vector per cell ((n, 3)); walls no-slip, or free
    slip with ``no_slip=False``."""
    return _field(mesh, "U", DimensionSet(length=1, time=-1), internal, open_, no_slip)


# ---------------------------------------------------------------- system/

def max_delta_t(geometry: SceneGeometry, mesh: FoamMesh, s: CaseSettings) -> float:
    """Upper bound of the adaptive time step, for flow at (or near) rest, where the
    Courant condition on the velocity allows any step: the smallest of

    * the output interval;
    * the Courant condition on the speed of gravity waves as deep as the domain,
      ``max_co * dx / sqrt(g H)``;
    * the capillary time-step constraint (Brackbill et al. 1992),
      ``sqrt((rho_w + rho_a) dx^3 / (4 pi sigma))``.

    Without it the step of a tank at rest grows by 1.2 per step until the explicit
    interface treatment goes unstable.
    """
    poly = np.asarray(geometry.domain_polygon, float)
    depth = max(float(np.ptp(poly[:, 1])), mesh.cell_size)
    dx = mesh.cell_size
    bounds = [s.output_interval, s.max_co * dx / math.sqrt(s.gravity * depth)]
    if s.sigma > 0:
        bounds.append(math.sqrt((s.rho_water + s.rho_air) * dx**3 / (4.0 * math.pi * s.sigma)))
    return float(min(bounds))


def _initial_dt(geometry: SceneGeometry, mesh: FoamMesh, s: CaseSettings) -> float:
    if s.initial_dt is not None:
        return float(s.initial_dt)
    return 0.1 * max_delta_t(geometry, mesh, s)


def control_dict(geometry: SceneGeometry, mesh: FoamMesh, s: CaseSettings,
                 sections: SectionPlan | None = None) -> CaseFile:
    """system/controlDict; with flow sections also their per-step flux sums
    (`foam_cases.sections`), the only function objects run during the solve."""
    entries = {
        "application": "interFoam",
        "startFrom": "startTime",
        "startTime": 0,
        "stopAt": "endTime",
        "endTime": float(s.end_time),
        "deltaT": _initial_dt(geometry, mesh, s),
        "writeControl": "adjustable",
        "writeInterval": float(s.output_interval),
        "purgeWrite": 0,
        "writeFormat": "ascii",
        "writePrecision": int(s.write_precision),
        "writeCompression": False,
        "timeFormat": "general",
        "timePrecision": 10,
        "runTimeModifiable": False,
        "adjustTimeStep": True,
        "maxCo": float(s.max_co),
        "maxAlphaCo": float(s.alpha_co),
        "maxDeltaT": max_delta_t(geometry, mesh, s),
    }
    if sections is not None and sections.sections:
        entries["functions"] = section_functions(sections)
    return CaseFile("system/controlDict", entries)


def sampling_dict(functions: Mapping[str, Any]) -> CaseFile:
    """The probes' function objects, run after the solver on every written time
    (``interFoam -postProcess -dict system/sampling``), t = 0 included."""
    return CaseFile("system/sampling", {"functions": dict(functions)})


def fv_schemes(turbulence: str = "laminar") -> CaseFile:
    """system/fvSchemes; k-omega SST adds its k and omega convection and wall distance."""
    rans = turbulence == "kOmegaSST"
    return CaseFile("system/fvSchemes", {
        "ddtSchemes": {"default": "Euler"},
        "gradSchemes": {"default": ("Gauss", "linear")},
        "divSchemes": {
            "div(rhoPhi,U)": ("Gauss", "linearUpwind", "grad(U)"),
            "div(phi,alpha)": ("Gauss", "vanLeer"),
            "div(phirb,alpha)": ("Gauss", "linear"),
            "div(((rho*nuEff)*dev2(T(grad(U)))))": ("Gauss", "linear"),
            **({'"div\\(phi,(k|omega)\\)"': ("Gauss", "upwind")} if rans else {}),
        },
        **({"wallDist": {"method": "meshWave"}} if rans else {}),  # k-omega SST's wall distance
        # limited: the explicit non-orthogonal correction of the jump of p_rgh and rho at
        # the free surface blew up non-orthogonal meshes (foam_cases.mesh docstring); it
        # is zero on an orthogonal mesh
        "laplacianSchemes": {"default": ("Gauss", "linear", "limited", "corrected",
                                         NON_ORTHOGONAL_LIMIT)},
        "interpolationSchemes": {"default": "linear"},
        "snGradSchemes": {"default": ("limited", "corrected", NON_ORTHOGONAL_LIMIT)},
    })


def fv_solution(s: CaseSettings) -> CaseFile:
    return CaseFile("system/fvSolution", {
        "solvers": {
            '"alpha.water.*"': {
                "nAlphaCorr": int(s.n_alpha_corr), "nAlphaSubCycles": int(s.n_alpha_subcycles),
                "cAlpha": 1, "MULESCorr": True, "nLimiterIter": 5,
                "solver": "smoothSolver", "smoother": "symGaussSeidel",
                "tolerance": 1e-8, "relTol": 0,
            },
            '"pcorr.*"': {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-5,
                          "relTol": 0},
            "p_rgh": {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-7,
                      "relTol": 0.05},
            "p_rghFinal": {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-7,
                           "relTol": 0},
            ('"(U|k|omega).*"' if s.turbulence == "kOmegaSST" else '"U.*"'): {
                "solver": "smoothSolver", "smoother": "symGaussSeidel", "tolerance": 1e-6,
                "relTol": 0},
        },
        "PIMPLE": {"momentumPredictor": False, "nOuterCorrectors": 1,
                   "nCorrectors": int(s.n_correctors), "nNonOrthogonalCorrectors": 0},
        "relaxationFactors": {"equations": {'".*"': 1}},
    })


def set_fields_dict(mesh: FoamMesh, velocities: Mapping[str, float] | None = None) -> CaseFile:
    """alpha.water = 1 in every WATER cellZone, 0 elsewhere; U = (u, 0, 0) in the
    zones named in `velocities` (zone -> u [m/s], e.g. the jump's supercritical
    stream and tailwater), at rest elsewhere."""
    velocities = dict(velocities or {})
    unknown = set(velocities) - set(mesh.zones)
    if unknown:
        raise ValueError(f"initial velocities for {sorted(unknown)}: the mesh has the zones "
                         f"{sorted(mesh.zones)}")
    water = [z for z, kind in mesh.zones.items() if kind == RegionKind.WATER]
    regions = []
    for z in mesh.zones:
        values = ["volScalarFieldValue", ALPHA, 1] if z in water else []  # flat triples
        if z in velocities:
            values += ["volVectorFieldValue", "U", [float(velocities[z]), 0.0, 0.0]]
        if values:
            regions.append(("zoneToCell", {"zone": z, "fieldValues": values}))
    return CaseFile("system/setFieldsDict", {
        "defaultFieldValues": ["volScalarFieldValue", ALPHA, 0] +
                              (["volVectorFieldValue", "U", [0.0, 0.0, 0.0]]
                               if velocities else []),
        "regions": regions,
    })


def initial_velocities(geometry: SceneGeometry) -> dict[str, float]:
    """Zone -> initial x velocity, from ``parameters["derived"]["initial_velocity"]``
    (the hydraulic jump records the supercritical v1 and the tailwater q / d2)."""
    derived = geometry.parameters.get("derived") or {}
    return {str(k): float(v) for k, v in dict(derived.get("initial_velocity") or {}).items()}


def decompose_par_dict(n_procs: int) -> CaseFile:
    """`simple` decomposition in x (the slab is one cell thick in y)."""
    return CaseFile("system/decomposeParDict", {
        "numberOfSubdomains": int(n_procs),
        "method": "simple",
        "coeffs": {"n": [int(n_procs), 1, 1]},
    })


# ---------------------------------------------------------------- constant/

def transport_properties(s: CaseSettings) -> CaseFile:
    return CaseFile("constant/transportProperties", {
        "phases": ["water", "air"],
        "water": {"transportModel": "Newtonian", "nu": float(s.nu_water), "rho": float(s.rho_water)},
        "air": {"transportModel": "Newtonian", "nu": float(s.nu_air), "rho": float(s.rho_air)},
        "sigma": float(s.sigma),
    })


def gravity(s: CaseSettings) -> CaseFile:
    return CaseFile("constant/g", {"dimensions": DimensionSet(length=1, time=-2),
                                   "value": [0.0, 0.0, -float(s.gravity)]},
                    "uniformDimensionedVectorField")


def h_ref_value(geometry: SceneGeometry) -> float:
    """Reference height of p = p_rgh + rho g (hRef - z): the top of the domain."""
    return float(np.max(np.asarray(geometry.domain_polygon, float)[:, 1]))


def h_ref(geometry: SceneGeometry) -> CaseFile:
    return CaseFile("constant/hRef", {"dimensions": DimensionSet(length=1),
                                      "value": h_ref_value(geometry)},
                    "uniformDimensionedScalarField")


def turbulence_files(geometry: SceneGeometry, mesh: FoamMesh, s: CaseSettings,
                     open_: OpenBoundaries | None) -> list[CaseFile]:
    """constant/turbulenceProperties, and the model's fields: 0/nut for the LES model,
    0/k, 0/omega and 0/nut for k-omega SST (`foam_cases.turbulence`; its reference
    speed is the prescribed inflow's, else sqrt(g H) of the deepest water)."""
    files = [CaseFile("constant/turbulenceProperties", turbulence_properties(s.turbulence))]
    if s.turbulence == "smagorinsky":
        files.append(CaseFile("0/nut", nut_entries(mesh.patch_kinds), "volScalarField"))
    elif s.turbulence == "kOmegaSST":
        speed = open_.inlet_velocity if open_ is not None and open_.inlet_velocity else None
        if speed is None:
            depth = max((float(np.ptp(np.asarray(r.polygon)[:, 1]))
                         for r in geometry.regions_of(RegionKind.WATER)), default=1.0)
            speed = math.sqrt(s.gravity * depth)
        for name, entries in rans_entries(mesh.patch_kinds, speed, s.nu_water).items():
            files.append(CaseFile(f"0/{name}", entries, "volScalarField"))
    return files


# ---------------------------------------------------------------- the whole case

def topo_set_file(mesh: FoamMesh, gate: Gate | None = None,
                  sections: SectionPlan | None = None,
                  sponge: tuple[SpongeSlab, ...] = ()) -> CaseFile | None:
    """system/topoSetDict: the gate's row cellSets / cellZones (`foam_cases.gate`), the
    flow sections' faceSets / faceZones (`foam_cases.sections`) and the outlet sponge's
    slabs (`foam_cases.sponge`); None when the scene needs none of them."""
    actions = list(topo_set_dict(gate, mesh.thickness)["actions"]) if gate is not None else []
    if sections is not None:
        actions += section_actions(sections, mesh.cell_size)
    actions += sponge_actions(sponge, mesh.thickness)
    return CaseFile(TOPO_SET, {"actions": actions}) if actions else None


def outlet_sponge(geometry: SceneGeometry, mesh: FoamMesh,
                  s: CaseSettings) -> tuple[SpongeSlab, ...]:
    """The sponge slabs ahead of the held outlet (`foam_cases.sponge`); () when the
    scene holds no tailwater or `s.outlet_sponge` is 0."""
    open_ = open_boundaries(geometry, mesh, s)
    level = None if open_ is None else open_.outlet_level
    return sponge_slabs(geometry, level, s.outlet_sponge, s.gravity, mesh.cell_size)


def gate_files(gate: Gate, mesh: FoamMesh) -> list[CaseFile]:
    """system/topoSetDict (the gate's row cellSets) and constant/fvOptions (their
    momentum sinks), `foam_cases.gate`."""
    return [topo_set_file(mesh, gate), CaseFile(FV_OPTIONS, fv_options(gate))]


def case_files(geometry: SceneGeometry, mesh: FoamMesh, settings: CaseSettings,
               functions: Mapping[str, Any] = (), gate: Gate | None = None,
               sections: SectionPlan | None = None,
               sponge: tuple[SpongeSlab, ...] = ()) -> list[CaseFile]:
    """Every dictionary and initial field of the case (not the mesh); with a `gate` or
    a `sponge` (`outlet_sponge`) also their fvOptions, and with any of them or flow
    `sections` the topoSetDict (`topo_set_file`) and, for the sections, their function
    objects in the controlDict."""
    open_ = open_boundaries(geometry, mesh, settings)
    files = [
        control_dict(geometry, mesh, settings, sections),
        sampling_dict(functions),
        fv_schemes(settings.turbulence),
        fv_solution(settings),
        # a mesh that does not follow the regions gets alpha.water and U per cell
        # centre after setFields (foam_cases.run.initialise_pressure)
        set_fields_dict(mesh, initial_velocities(geometry) if mesh.conforming else None),
        transport_properties(settings),
        gravity(settings),
        h_ref(geometry),
        *turbulence_files(geometry, mesh, settings, open_),
        u_field(mesh, np.zeros(3), open_, settings.no_slip),
        p_rgh_field(mesh, 0.0, open_),
        alpha_field(mesh, 0.0, open_),
    ]
    topo = topo_set_file(mesh, gate, sections, sponge)
    if topo is not None:
        files.append(topo)
    sources = {**(fv_options(gate) if gate is not None else {}), **sponge_fv_options(sponge)}
    if sources:
        files.append(CaseFile(FV_OPTIONS, sources))
    if settings.n_procs > 1:
        files.append(decompose_par_dict(settings.n_procs))
    return files


def write_case(case_dir: str | Path, files: list[CaseFile],
               extra: Mapping[str, Mapping[str, Any]] | None = None) -> list[Path]:
    """Write `files` into `case_dir`; `extra` maps a file's relative path (e.g.
    ``"system/fvSchemes"``) to entries deep-merged into it (None deletes a keyword).
    ValueError names an `extra` path that is not one of the case's files."""
    case_dir = Path(case_dir)
    extra = dict(extra or {})
    known = {f.path for f in files}
    unknown = set(extra) - known
    if unknown:
        raise ValueError(f"extra: no case file {sorted(unknown)}; the case has {sorted(known)}")
    written = []
    for f in files:
        entries = deep_merge(f.entries, extra[f.path]) if f.path in extra else f.entries
        written.append(write_foam_file(case_dir / f.path, entries, class_=f.class_,
                                       location=f.location, object_=Path(f.path).name,
                                       compact=f.compact))
    return written


__all__ = ["ALPHA", "CaseFile", "CaseSettings", "OpenBoundaries", "alpha_field", "case_files",
           "gate_files", "open_boundaries", "outlet_sponge", "u_field",
           "p_rgh_field", "write_case"]
