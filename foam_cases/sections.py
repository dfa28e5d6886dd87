"""Flow sections from the phase flux: the water volume interFoam moved through each
FlowSection, accumulated every time step (the OpenFOAM counterpart of `sph.flow_count`).

MULES advances alpha.water with the face flux of the water phase, alphaPhi
(``alphaPhi0.water`` in interFoam v1912: ``alphaPhi10`` of interFoam's createFields,
registered as IOobject::groupName("alphaPhi0", alpha1.group()) and written to every
time folder), in the finite-volume balance of each cell (Weller's interFoam with MULES,
Deshpande, Anumolu & Trujillo 2012, eq. 6; Damian 2013):

    V_c alpha_c^{n+1} = V_c alpha_c^n - dt_n sum_f alphaPhi_f^n

so the water volume through a set of faces S over the run is, exactly as the solver
books it,

    V_S(t_N) = sum_{n=1}^{N} dt_n sum_{f in S} alphaPhi_f^n   [m^3],

per unit width V_S / b for the slab thickness b (the 2D case is one cell thick):
``<section>:volume`` [m^2], the column `sph.flow_count` writes for SPH, so the shared
metrics (`benchmarks.metrics.counted_flows`) give ``<section>_count`` for both solvers.
With nAlphaSubCycles > 1 interFoam stores the sub-cycles' time-weighted mean flux in
alphaPhi0, so the product with the full step dt is still the step's volume.

How (all written through foamlib, built only for scenes with flow sections):

* the faces: the vertical face line of the mesh nearest the section's x (`plan_sections`
  from constant/polyMesh/points; a section not on a face line is moved to the nearest
  one, at most half a cell on the structured and staircase meshes, and the shift is
  recorded); the faces on that line whose centres lie in [z0, z1]. topoSet: a faceSet
  (``boxToFace``: faces whose centre is in a thin box around the line) and a faceZone
  from it oriented along +x (``setAndNormalToFaceZone``, normal (1 0 0): v1912 has no
  planeToFaceZone), so a positive flux is downstream flow, the sign of SPH's count;
  the topoSet log is checked for the expected number of faces (`check_topo_set_log`).
  A section with no full face line (an unstructured mesh) gets no faceZone and no
  volume column; the reason is recorded.
* the sum: a ``surfaceFieldValue`` function object per section in the controlDict
  (regionType faceZone, operation sum, field alphaPhi0.water, writeControl timeStep),
  which v1912 runs after every step (Time::run) with the time of the completed step;
  for an oriented field (a flux) it multiplies each face by the faceZone's flip, so the
  sum is the flux along the zone's normal [m^3/s].
* the time integral (`integrate_flux`): dt_n = t_n - t_{n-1} from consecutive rows of
  the function object's output (one row per step, t_0 = the start time), so
  V(t_N) = sum_n (t_n - t_{n-1}) F_n: the time step interFoam took, to the 10
  significant digits of the written times (timePrecision).
"""
from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from geometry.model import SceneGeometry
from geometry.probes import FlowSection
from foam_cases.monitor import topo_set_sizes

FLUX_FIELD = "alphaPhi0.water"
FO_PREFIX = "sectionFlux_"
ZONE_PREFIX = "section_"
OUTPUT_FILE = "surfaceFieldValue.dat"
LIBS = ["libfieldFunctionObjects.so"]
VOLUME_SUFFIX = ":volume"


@dataclass(frozen=True)
class FluxSection:
    """One flow section as a faceZone: the requested x, the face line it uses (x_face),
    the z range [z_lo, z_hi] its faces cover and how many faces that is."""

    name: str
    x: float
    x_face: float
    z_lo: float
    z_hi: float
    n_faces: int

    @property
    def zone(self) -> str:
        return f"{ZONE_PREFIX}{self.name}"

    @property
    def function_object(self) -> str:
        return f"{FO_PREFIX}{self.name}"

    @property
    def column(self) -> str:
        return f"{self.name}{VOLUME_SUFFIX}"


@dataclass(frozen=True)
class SectionPlan:
    """The sections that get a faceZone, and why any other did not."""

    sections: tuple[FluxSection, ...] = ()
    skipped: dict[str, str] = field(default_factory=dict)
    thickness: float = 1.0

    def meta(self) -> dict:
        """What the probe series' header records about the counted sections."""
        return {"flux_sections": {
            s.name: {"x": s.x, "x_face": s.x_face, "shift": s.x_face - s.x, "z": [s.z_lo, s.z_hi],
                     "faces": s.n_faces, "field": FLUX_FIELD} for s in self.sections},
            **({"flux_sections_skipped": dict(self.skipped)} if self.skipped else {})}


def _unique(values: np.ndarray, tol: float) -> np.ndarray:
    """Sorted values with those closer than tol merged (the first of each run kept)."""
    v = np.sort(np.asarray(values, float))
    if v.size == 0:
        return v
    keep = np.concatenate(([True], np.diff(v) > tol))
    return v[keep]


def plan_sections(geometry: SceneGeometry, points: np.ndarray, *, cell_size: float,
                  thickness: float, max_cell_height: float | None = None) -> SectionPlan:
    """The faceZone of every FlowSection of `geometry` on the mesh of `points` ((n, 3)
    mesh points, constant/polyMesh/points): the vertical line of points nearest the
    section's x, its faces (consecutive points on the line) whose centres lie in
    [z0, z1]. A section whose nearest line is more than a cell away, or whose line of
    points has a gap (no face edge of about a cell or less between consecutive points,
    as on an unstructured mesh), is skipped with the reason. max_cell_height: the
    tallest cell of a vertically graded mesh (default cell_size)."""
    for name, v in (("cell_size", cell_size), ("thickness", thickness)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"{name} must be a finite number > 0, got {v!r}")
    pts = np.asarray(points, float).reshape(-1, 3)
    tol = 1e-6 * cell_size
    front = pts[np.abs(pts[:, 1] - pts[:, 1].min()) <= tol]  # one plane of the slab
    lines = _unique(front[:, 0], tol)
    out: list[FluxSection] = []
    skipped: dict[str, str] = {}
    for probe in geometry.probes:
        if not isinstance(probe, FlowSection):
            continue
        if lines.size == 0:
            skipped[probe.name] = "the mesh has no points"
            continue
        x_face = float(lines[np.argmin(np.abs(lines - probe.x))])
        if abs(x_face - probe.x) > cell_size:
            skipped[probe.name] = (f"no face line within a cell ({cell_size:g} m) of x = {probe.x:g} "
                                   f"(nearest x = {x_face:g})")
            continue
        z = _unique(front[np.abs(front[:, 0] - x_face) <= tol, 2], tol)
        mid = 0.5 * (z[1:] + z[:-1])
        inside = (mid >= probe.z0 - tol) & (mid <= probe.z1 + tol)
        gaps = np.diff(z)[inside]
        if not inside.any():
            skipped[probe.name] = f"no faces on x = {x_face:g} between z = {probe.z0:g} and {probe.z1:g}"
            continue
        if gaps.max() > 1.5 * (max_cell_height or cell_size):
            skipped[probe.name] = (f"the points on x = {x_face:g} are {gaps.max():g} m apart: not a "
                                   "line of faces (unstructured mesh)")
            continue
        k = np.nonzero(inside)[0]
        out.append(FluxSection(probe.name, float(probe.x), x_face, float(z[k[0]]),
                               float(z[k[-1] + 1]), int(k.size)))
    return SectionPlan(tuple(out), skipped, float(thickness))


def topo_set_actions(plan: SectionPlan, cell_size: float) -> list[dict]:
    """topoSet actions: per section a faceSet (``boxToFace``: face centres within 1e-4
    cells of the face line, over the slab and the section's face range) and a faceZone
    from it with every face oriented along +x (``setAndNormalToFaceZone``)."""
    eps = 1e-4 * cell_size
    b = plan.thickness
    actions = []
    for s in plan.sections:
        actions.append({"name": s.zone, "type": "faceSet", "action": "new", "source": "boxToFace",
                        "boxes": [[s.x_face - eps, -b, s.z_lo + eps],
                                  [s.x_face + eps, 2.0 * b, s.z_hi - eps]]})
        actions.append({"name": s.zone, "type": "faceZoneSet", "action": "new",
                        "source": "setAndNormalToFaceZone", "faceSet": s.zone,
                        "normal": [1.0, 0.0, 0.0]})
    return actions


def check_topo_set_log(log: str | Path, plan: SectionPlan) -> None:
    """Every section's faceSet and faceZone holds the faces its line has (topoSet's
    ``faceSet NAME now size N`` / ``faceZoneSet NAME now size N`` lines); ValueError
    names the first that does not."""
    text = Path(log).read_text(errors="replace")
    for kind in ("faceSet", "faceZoneSet"):
        sizes = topo_set_sizes(text, kind)
        for s in plan.sections:
            if sizes.get(s.zone) != s.n_faces:
                raise ValueError(f"topoSet: {kind} {s.zone} (x = {s.x_face:g} m, z {s.z_lo:g}.."
                                 f"{s.z_hi:g} m) has {sizes.get(s.zone)} faces, the line has "
                                 f"{s.n_faces} (see {log})")


def function_objects(plan: SectionPlan) -> dict:
    """controlDict functions: the summed phase flux through each section's faceZone,
    every time step (empty without sections)."""
    return {s.function_object: {
        "type": "surfaceFieldValue", "libs": LIBS,
        "writeControl": "timeStep", "writeInterval": 1,
        "log": False, "writeFields": False, "writePrecision": 12,
        "regionType": "faceZone", "name": s.zone,
        "operation": "sum", "fields": [FLUX_FIELD],
    } for s in plan.sections}


# ---------------------------------------------------------------- reading the output

def integrate_flux(t, flux, t_start: float = 0.0) -> np.ndarray:
    """Cumulative volume after each step, V_n = sum_{k<=n} (t_k - t_{k-1}) F_k, t_0 =
    t_start: F_k is the flux of the step that ended at t_k. ValueError unless t rises
    strictly from above t_start and flux has t's shape."""
    t = np.asarray(t, float)
    f = np.asarray(flux, float)
    if t.ndim != 1 or f.shape != t.shape:
        raise ValueError(f"integrate_flux: t {t.shape} and flux {f.shape} must be 1-D of one shape")
    dt = np.diff(np.concatenate(([float(t_start)], t)))
    if t.size and not (dt > 0).all():
        k = int(np.argmin(dt))
        raise ValueError(f"integrate_flux: times must rise from t_start = {t_start:g}; step {k} "
                         f"has dt = {dt[k]:g}")
    return np.cumsum(dt * f)


_AREA = re.compile(r"^#\s*Area\s*:\s*(\S+)")


def read_flux(path: str | Path) -> tuple[np.ndarray, np.ndarray, float | None]:
    """(t, summed flux, area or None) from one surfaceFieldValue.dat: ``# Area : A``
    in its header, then rows ``t value``. A time at or before the previous row's (a
    restart writing the same step again) replaces the rows from it on."""
    t_all: list[float] = []
    v_all: list[float] = []
    area = None
    for line in Path(path).read_text().splitlines():
        if line.startswith("#"):
            m = _AREA.match(line)
            if m:
                area = float(m.group(1))
            continue
        vals = line.split()
        if len(vals) < 2:
            continue
        t = float(vals[0])
        while t_all and t <= t_all[-1]:
            t_all.pop()
            v_all.pop()
        t_all.append(t)
        v_all.append(float(vals[1]))
    return np.array(t_all), np.array(v_all), area


def read_volumes(case_dir: str | Path, plan: SectionPlan, t_out, t_start: float = 0.0
                 ) -> dict[str, np.ndarray]:
    """``<section>:volume`` per unit width [m^2] at the times t_out (the written times,
    which the adjustable time step lands on): the integrated flux (`integrate_flux`)
    divided by the slab thickness, 0 at t_start, NaN past the last step. ValueError
    when a section's output is missing or its faceZone's area is not the area of its
    faces ((z_hi - z_lo) * thickness, to 1e-6)."""
    root = Path(case_dir) / "postProcessing"
    t_out = np.asarray(t_out, float)
    out = {}
    for s in plan.sections:
        files = sorted((root / s.function_object).glob(f"*/{OUTPUT_FILE}"),
                       key=lambda p: float(p.parent.name))
        if not files:
            raise ValueError(f"no {OUTPUT_FILE} of {s.function_object} in {root}")
        t, f, area = read_flux(files[0])
        for more in files[1:]:  # restarts write into a folder of their start time
            t2, f2, _ = read_flux(more)
            keep = t < (t2[0] if t2.size else math.inf)
            t, f = np.concatenate((t[keep], t2)), np.concatenate((f[keep], f2))
        expected = (s.z_hi - s.z_lo) * plan.thickness
        if area is None or not math.isclose(area, expected, rel_tol=1e-6):
            raise ValueError(f"{files[0]}: faceZone {s.zone} has area {area}, expected "
                             f"{expected:g} m^2 ({s.n_faces} faces over z {s.z_lo:g}..{s.z_hi:g})")
        v = integrate_flux(t, f, t_start) / plan.thickness
        tt = np.concatenate(([t_start], t))
        vv = np.concatenate(([0.0], v))
        col = np.interp(t_out, tt, vv)
        col[(t_out > tt[-1] * (1 + 1e-12)) | (t_out < t_start)] = np.nan
        out[s.column] = col
    return out
