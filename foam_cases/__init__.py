"""OpenFOAM (interFoam v1912) cases of spillbench's scenes.

A scene's `geometry.model.SceneGeometry` becomes a one-cell-thick 2D case (gmsh ->
gmshToFoam), its dictionaries are written from Python data through foamlib, interFoam
runs serially or with decomposePar + mpirun, and the scene's probes come back as the
common probe series (`geometry.series`), the same columns the SPH solver writes.

Public entry::

    from foam_cases import run_case
    result = run_case(geometry, cell_size=0.003, end_time=0.14, output_interval=0.003,
                      out_dir="results/mm-foam")   # -> FoamResult; out_dir/probes.csv

Modules, one concern each: `env` (where OpenFOAM is), `foamio` (foamlib writing),
`mesh` (extruded mesh, patch types), `case` (dictionaries), `initial` (hydrostatic
p_rgh), `probes` and `depth` (probe sampling -> series), `sections` (flow sections
from the per-step phase flux through faceZones), `monitor` (log reading),
`runner` (processes), `run` (`run_case`).
"""
from foam_cases.case import CaseSettings
from foam_cases.env import OpenFOAMMissing
from foam_cases.mesh import FoamMesh, MeshStyle
from foam_cases.run import FoamResult, build_mesh, run_case
from foam_cases.runner import FoamRunError

__all__ = ["CaseSettings", "FoamMesh", "FoamResult", "FoamRunError", "MeshStyle",
           "OpenFOAMMissing", "build_mesh", "run_case"]
