"""OpenFOAM (interFoam) parameters a scene run accepts through ``--set`` (beside the
scene's own). The mesh cell size is the run's dp (`--resolution` / `--dp`), so SPH and
OpenFOAM at one resolution have the same spacing, unless ``cell_factor`` scales it."""
from __future__ import annotations

from benchmarks.scenes.params import Param, fail

FOAM_PARAMS: tuple[Param, ...] = (
    Param("max_co", float, 0.5, doc="interFoam maxCo and maxAlphaCo (adjustTimeStep)", lo=0.01, hi=5.0),
    Param("n_procs", int, 1, "processes", "1: serial; > 1: decomposePar + mpirun -np N", lo=1, hi=1024),
    Param("timeout_s", float, 0.0, "s", "wall-clock limit of interFoam; 0: none", lo=0.0, hi=1.0e6),
    Param("cell_factor", float, 1.0, doc="mesh cell size / dp (1: the SPH spacing; > 1: a coarser mesh)",
          lo=0.25, hi=8.0),
    Param("mesh", str, "auto", doc="mesh style: auto (structured for rectilinear scenes, staircase "
          "for a channel over a curved bed), structured, staircase (Cartesian cells, the bed as "
          "cell faces), bed (bed-following, non-orthogonal: interFoam v1912 blows up on it), "
          "unstructured", choices=("auto", "structured", "staircase", "bed", "unstructured")),
    Param("turbulence", str, "laminar", doc="laminar; smagorinsky: LES with SPH's SPS "
          "constants (Cs 0.12, filter width = cell size); kOmegaSST: RANS (foam_cases.turbulence)",
          choices=("laminar", "smagorinsky", "kOmegaSST")),
    Param("jet_cell_factor", float, 1.0, doc="structured mesh: cell height / cell size in the "
          "scene's jet band (the jump: below twice the inflow depth; Scene.mesh_bands)",
          lo=0.125, hi=1.0),
    Param("air_cell_factor", float, 2.0, doc="structured mesh: cell height / cell size in the "
          "scene's air band (the jump: above 1.5 d2; Scene.mesh_bands); 1: uniform",
          lo=1.0, hi=8.0),
    Param("no_slip", bool, True, doc="walls: no-slip, U = 0 (false: free slip, OpenFOAM's "
          "slip; not with kOmegaSST, whose wall functions need no-slip walls)"),
    Param("outlet_sponge", float, 3.0, doc="absorbing layer ahead of a held-level outlet, its "
          "length in held depths (geometry.sponge, as SPH's); 0: none", lo=0.0, hi=20.0),
)


def check_foam_options(options: dict) -> None:
    """SceneError for OpenFOAM options that cannot run together, before any meshing (the
    rule is `foam_cases.turbulence.wall_conflict`, which the case settings apply too)."""
    from foam_cases.turbulence import wall_conflict  # noqa: PLC0415

    turbulence = options.get("turbulence", "laminar")
    conflict = wall_conflict(turbulence, options.get("no_slip", True))
    if conflict:
        fail("no_slip", False, f"only true with turbulence={turbulence!r}: {conflict}")
