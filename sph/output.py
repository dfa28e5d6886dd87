"""ParaView output: one ``.vtp`` (VTK XML PolyData) per frame plus a ``.pvd`` series.

Point arrays (stable names, documented in the README): ``kind`` (int8,
`sph.particles.ParticleKind`: fluid 0, fixed wall 1, moving wall 2, inlet 3, outlet 4),
``velocity`` (3 components, m/s; 2D runs have y = 0), ``density`` (kg/m^3),
``pressure`` (Pa), ``mass`` (kg). Points are (x, y, z) with 2D runs in the x-z plane.

Every file is written atomically: to a temporary name in the same folder, then renamed,
so an interrupted run never leaves a file that looks complete.
"""
from __future__ import annotations

import os
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np


def _to_xyz(rows: np.ndarray) -> np.ndarray:
    """(dim, n) positions or vectors on the x-z plane -> (n, 3)."""
    if rows.shape[0] == 3:
        return np.ascontiguousarray(rows.T)
    out = np.zeros((rows.shape[1], 3))
    out[:, 0] = rows[0]
    out[:, 2] = rows[1]
    return out


def _vtk_array(name: str, values: np.ndarray):
    from vtkmodules.util.numpy_support import numpy_to_vtk

    arr = numpy_to_vtk(np.ascontiguousarray(values), deep=True)
    arr.SetName(name)
    return arr


def write_vtp(path: Path, state, n: int) -> Path:
    """Write the first n particles of `state` to `path` (atomic): a VTK XML PolyData
    with one vertex cell per particle (so ParaView and pyvista draw them as points)
    and the point arrays above, binary, through VTK's own writer. VTK's modules are
    imported directly: pyvista (which wraps the same writer) costs about a second of
    imports per run, more than the whole stepping of a small run's frames."""
    from vtkmodules.util.numpy_support import numpy_to_vtk, numpy_to_vtkIdTypeArray
    from vtkmodules.vtkCommonCore import vtkPoints
    from vtkmodules.vtkCommonDataModel import vtkCellArray, vtkPolyData
    from vtkmodules.vtkIOXML import vtkXMLPolyDataWriter

    path = Path(path)
    points = vtkPoints()
    points.SetData(numpy_to_vtk(_to_xyz(state["pos"][:, :n]), deep=True))
    verts = vtkCellArray()
    ids = np.arange(n + 1, dtype=np.int64)
    verts.SetData(numpy_to_vtkIdTypeArray(ids, deep=True), numpy_to_vtkIdTypeArray(ids[:n], deep=True))
    cloud = vtkPolyData()
    cloud.SetPoints(points)
    cloud.SetVerts(verts)
    data = cloud.GetPointData()
    data.AddArray(_vtk_array("kind", state["kind"][:n]))
    data.AddArray(_vtk_array("velocity", _to_xyz(state["vel"][:, :n])))
    for name, key in (("density", "rho"), ("pressure", "press"), ("mass", "mass")):
        data.AddArray(_vtk_array(name, state[key][:n]))
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=".vtp")
    os.close(fd)
    try:
        writer = vtkXMLPolyDataWriter()
        writer.SetFileName(tmp)
        writer.SetInputData(cloud)
        writer.SetDataModeToBinary()
        if writer.Write() != 1:
            raise OSError(f"VTK could not write {path}")
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def write_pvd(path: Path, frames: list[tuple[float, str]]) -> Path:
    """A ParaView collection listing (time, relative file name) frames (atomic)."""
    path = Path(path)
    root = ET.Element("VTKFile", type="Collection", version="0.1", byte_order="LittleEndian")
    coll = ET.SubElement(root, "Collection")
    for t, name in frames:
        ET.SubElement(coll, "DataSet", timestep=repr(float(t)), group="", part="0", file=name)
    data = ET.tostring(root, encoding="unicode")
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=".pvd")
    with os.fdopen(fd, "w") as fh:
        fh.write('<?xml version="1.0"?>\n' + data + "\n")
    os.replace(tmp, path)
    return path


class FrameWriter:
    """Writes frames into `folder` and keeps the `.pvd` up to date after each one."""

    def __init__(self, folder: Path, stem: str = "particles"):
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.stem = stem
        self.frames: list[tuple[float, str]] = []

    def write(self, t: float, state, n: int) -> Path:
        name = f"{self.stem}_{len(self.frames):05d}.vtp"
        write_vtp(self.folder / name, state, n)
        self.frames.append((t, name))
        write_pvd(self.folder / f"{self.stem}.pvd", self.frames)
        return self.folder / name
