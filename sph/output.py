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


def write_vtp(path: Path, state, n: int) -> Path:
    """Write the first n particles of `state` to `path` (atomic)."""
    import pyvista as pv

    path = Path(path)
    cloud = pv.PolyData(_to_xyz(state["pos"][:, :n]))
    cloud.point_data["kind"] = np.ascontiguousarray(state["kind"][:n])
    cloud.point_data["velocity"] = _to_xyz(state["vel"][:, :n])
    cloud.point_data["density"] = np.ascontiguousarray(state["rho"][:n])
    cloud.point_data["pressure"] = np.ascontiguousarray(state["press"][:n])
    cloud.point_data["mass"] = np.ascontiguousarray(state["mass"][:n])
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=".vtp")
    os.close(fd)
    try:
        cloud.save(tmp, binary=True)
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
