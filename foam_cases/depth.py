"""Depth (and flow rate) along vertical lines: integral of alpha.water (alpha.water U_x),
from the cells each line crosses.

``depth(x) = integral_{z_bed}^{z_top} alpha.water dz`` on the vertical line at x (see
`foam_cases.probes`). The mesh does not move, so which cells a line crosses, and over
what length, is found once: a ``cellIndex`` field (cell k holds k) is sampled with a
``sets`` function object, one ``midPointAndFace`` line per x, cell values (every face
crossing and the index of every cell between), by ``postProcess`` on time 0. Then, at
every written time, the depth is ``sum_k alpha[cell_k] * |[f_k, f_k+1] & [z_bed,
z_top]|`` from the written alpha.water -- exact for the cell-wise constant alpha, and
one field read per time instead of a sampling run.

Decomposed runs are read from ``processor*/<time>/alpha.water``, put back in global
cell order with each processor's ``cellProcAddressing`` (written by decomposePar).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import NamedTuple

import numpy as np
from foamlib import DimensionSet

from foam_cases.case import ALPHA, CaseFile, write_case
from foam_cases.foamio import read_foam_file
from foam_cases.mesh import FoamMesh

CELL_INDEX = "cellIndex"
LINES_FO = "depthLines"
LINES_DICT = "system/depthLines"


@dataclass(frozen=True)
class LineCells:
    """The cells one sampling line crosses: cell k spans [faces[k], faces[k + 1]]."""

    faces: np.ndarray  # (n + 1,) heights of the face crossings, increasing
    cells: np.ndarray  # (n,) global cell indices

    def weights(self, z_bed: float, z_top: float) -> np.ndarray:
        """Length of each cell's segment inside [z_bed, z_top]."""
        lo, hi = self.faces[:-1], self.faces[1:]
        return np.clip(np.minimum(hi, z_top) - np.maximum(lo, z_bed), 0.0, None)


def cell_index_files(mesh: FoamMesh) -> list[CaseFile]:
    """0/cellIndex (cell k holds k; zeroGradient walls, empty front/back)."""
    if mesh.n_cells in (3, 6, 9):  # foamlib would take the list for one vector
        raise ValueError(f"a mesh of {mesh.n_cells} cells is too small for depth lines")
    bcs = {p: ({"type": "empty"} if t == "empty" else {"type": "zeroGradient"})
           for p, t in mesh.patch_types.items()}
    return [CaseFile(f"0/{CELL_INDEX}", {"dimensions": DimensionSet(),
                                         "internalField": np.arange(mesh.n_cells, dtype=float),
                                         "boundaryField": bcs}, "volScalarField", compact=True)]


def lines_dict(lines: list[tuple[str, tuple[float, float, float], tuple[float, float, float]]]
               ) -> CaseFile:
    """system/depthLines: the sets function object over (name, start, end) lines."""
    return CaseFile(LINES_DICT, {"functions": {LINES_FO: {
        "type": "sets", "libs": ["libsampling.so"],
        "interpolationScheme": "cell", "setFormat": "raw", "fields": [CELL_INDEX],
        "sets": [(name, {"type": "midPointAndFace", "axis": "xyz",
                         "start": list(start), "end": list(end)}) for name, start, end in lines],
    }}}, compact=True)


def write_line_sampling(case_dir: Path, mesh: FoamMesh, lines) -> None:
    write_case(case_dir, cell_index_files(mesh) + [lines_dict(lines)])


def _rows(path: Path) -> np.ndarray:
    text = path.read_text()
    values = np.array(text.split(), dtype=float) if text.strip() else np.zeros(0)
    return values.reshape(-1, 4)


def read_line_cells(case_dir: str | Path, names: list[str], time: str = "0") -> list[LineCells]:
    """Parse postProcessing/depthLines/<time>/<name>_cellIndex.xy for each line.

    Rows alternate face, mid-point, face, ..., face along the line (one crossing of
    the domain; `foam_cases.probes` checks that). ValueError when a line missed the
    mesh or has a broken pattern."""
    root = Path(case_dir) / "postProcessing" / LINES_FO / time
    out = []
    for name in names:
        path = root / f"{name}_{CELL_INDEX}.xy"
        if not path.is_file():
            raise ValueError(f"{path}: missing: the line {name!r} found no cell of the mesh")
        rows = _rows(path)
        if rows.shape[0] < 3 or rows.shape[0] % 2 == 0:
            raise ValueError(f"{path}: {rows.shape[0]} samples; a line through one water "
                             "column alternates faces and mid-points (an odd count >= 3)")
        faces = rows[0::2, 2]
        if np.any(np.diff(faces) <= 0):
            raise ValueError(f"{path}: face crossings are not increasing in z")
        out.append(LineCells(faces=faces, cells=np.rint(rows[1::2, 3]).astype(np.int64)))
    return out


def _time_dirs(folder: Path) -> list[tuple[float, str]]:
    out = []
    for d in folder.iterdir() if folder.is_dir() else ():
        if d.is_dir():
            try:
                out.append((float(d.name), d.name))
            except ValueError:
                continue
    return sorted(out)


def field_complete(path: Path) -> bool:
    """True when the (ascii) field file exists and was written to its end: its text
    ends with the closing brace of boundaryField or OpenFOAM's footer comment. A solver
    stopped while writing a time (a blow-up the monitor ends with SIGTERM) leaves the
    last field cut mid-list, which no parser should be given (foamlib's general parser
    can spin on it for minutes)."""
    try:
        with open(path, "rb") as f:
            f.seek(0, 2)
            f.seek(max(0, f.tell() - 256))
            tail = f.read().rstrip()
    except OSError:
        return False
    return tail.endswith(b"}") or tail.endswith(b"//")


def _internal(path: Path) -> np.ndarray:
    return np.asarray(read_foam_file(path)["internalField"], float)


class AlphaReader:
    """alpha.water per written time in global cell order, serial or decomposed."""

    def __init__(self, case_dir: str | Path, n_cells: int):
        self.case = Path(case_dir)
        self.n_cells = n_cells
        self.procs = sorted((p for p in self.case.glob("processor*") if p.is_dir()),
                            key=lambda p: int(p.name[len("processor"):]))
        self.addressing = [np.asarray(read_foam_file(p / "constant" / "polyMesh" /
                                                     "cellProcAddressing")[None], np.int64)
                           for p in self.procs]

    def times(self) -> list[tuple[float, str]]:
        """The written times whose alpha.water is complete (`field_complete`), on every
        processor of a decomposed run."""
        if not self.procs:
            return [(t, n) for t, n in _time_dirs(self.case)
                    if field_complete(self.case / n / ALPHA)]
        return [(t, n) for t, n in _time_dirs(self.procs[0])
                if all(field_complete(p / n / ALPHA) for p in self.procs)]

    def alpha(self, name: str) -> np.ndarray:
        return self.field(name, ALPHA)

    def field(self, name: str, field: str, components: int = 0) -> np.ndarray:
        """`field` at the time folder `name`, (n_cells,) or (n_cells, components)."""
        shape = (self.n_cells,) if not components else (self.n_cells, components)
        if not self.procs:
            return np.array(np.broadcast_to(_internal(self.case / name / field), shape), float)
        out = np.full(shape, math.nan)
        for p, addr in zip(self.procs, self.addressing):
            out[addr] = np.broadcast_to(_internal(p / name / field), addr.shape + shape[1:])
        return out


class LineSamples(NamedTuple):
    """What `line_series` reads: one row per written time."""

    t: np.ndarray  # (n_times,)
    depth: np.ndarray  # (n_times, n_depths)
    flow: np.ndarray  # (n_times, n_flows)
    momentum: np.ndarray  # (n_times, n_flows)
    fraction: np.ndarray  # (n_times, n_points): alpha.water at each profile point
    water_velocity: np.ndarray  # (n_times, n_points): alpha.water U_x there


def point_cells(line: LineCells, z: np.ndarray) -> np.ndarray:
    """The cell of `line` that holds each height z (the first / last cell below / above
    the line's ends)."""
    k = np.searchsorted(line.faces, np.asarray(z, float), side="right") - 1
    return line.cells[np.clip(k, 0, line.cells.size - 1)]


def depth_series(case_dir: str | Path, n_cells: int, lines: list[LineCells],
                 probes: list[tuple[tuple[int, ...], float, float]]
                 ) -> tuple[np.ndarray, np.ndarray]:
    """(t, depth (n_times, n_probes)); probe = (its lines, z_bed, z_top), the depth the
    mean of its lines' integrals (alpha clipped to [0, 1])."""
    s = line_series(case_dir, n_cells, lines, probes, [])
    return s.t, s.depth


def line_series(case_dir: str | Path, n_cells: int, lines: list[LineCells],
                depths: list[tuple[tuple[int, ...], float, float]],
                flows: list[tuple[tuple[int, ...], float, float]],
                points: list[tuple[tuple[int, ...], np.ndarray]] = (),
                since: float = -math.inf) -> LineSamples:
    """Depth, flow rate, momentum flux and point values on the written times that have
    alpha.water (and U, when there are flows or points). A depth or flow probe is (its
    lines, z0, z1): depth the mean over its lines of ``sum_k alpha_k |cell_k & [z0,
    z1]|``, flow rate per unit width the same with ``alpha_k U_x,k``, momentum flux with
    ``alpha_k U_x,k^2`` (alpha clipped to [0, 1]; SPH's ``<section>:momentum``,
    `sph.probes`). A velocity profile is (its lines, heights z): at each z the mean over
    its lines of alpha and alpha U_x of the cell holding z (`geometry.probes.VelocityProfile`).
    since: only the times after it (a controlled run's last chunk, `foam_cases.controlled`)."""
    reader = AlphaReader(case_dir, n_cells)
    wd = [[lines[i].weights(zb, zt) for i in cols] for cols, zb, zt in depths]
    wf = [[lines[i].weights(z0, z1) for i in cols] for cols, z0, z1 in flows]
    # the cells under every profile point, one row per line of its profile: (2, n_points)
    pc = [np.stack([point_cells(lines[i], z) for i in cols]) for cols, z in points]
    n_points = sum(len(z) for _, z in points)
    need_u = bool(flows) or n_points > 0
    times, drows, frows, mrows, prows, urows = [], [], [], [], [], []
    for t, name in reader.times():
        if t <= since:
            continue
        if need_u and not _has(reader, name, "U"):
            continue
        a = np.clip(reader.alpha(name), 0.0, 1.0)
        drows.append([float(np.mean([a[lines[i].cells] @ w for i, w in zip(cols, ws)]))
                      for (cols, _, _), ws in zip(depths, wd)])
        if need_u:
            ux = reader.field(name, "U", 3)[:, 0]
            au = a * ux
            auu = au * ux
            frows.append([float(np.mean([au[lines[i].cells] @ w for i, w in zip(cols, ws)]))
                          for (cols, _, _), ws in zip(flows, wf)])
            mrows.append([float(np.mean([auu[lines[i].cells] @ w for i, w in zip(cols, ws)]))
                          for (cols, _, _), ws in zip(flows, wf)])
            prows.append(np.concatenate([a[c].mean(axis=0) for c in pc]) if pc else [])
            urows.append(np.concatenate([au[c].mean(axis=0) for c in pc]) if pc else [])
        else:
            frows.append([])
            mrows.append([])
            prows.append([])
            urows.append([])
        times.append(t)
    n = len(times)
    return LineSamples(np.array(times), np.array(drows, float).reshape(n, len(depths)),
                       np.array(frows, float).reshape(n, len(flows)),
                       np.array(mrows, float).reshape(n, len(flows)),
                       np.array(prows, float).reshape(n, n_points),
                       np.array(urows, float).reshape(n, n_points))


def _has(reader: AlphaReader, name: str, field: str) -> bool:
    roots = reader.procs or [reader.case]
    return all(field_complete(r / name / field) for r in roots)
