"""Helpers shared by the geometry tests."""
from __future__ import annotations

from contextlib import contextmanager

import numpy as np

from geometry.gmsh_model import gmsh_session


def read_groups(path):
    """{(dim, name)} of the physical groups in a .msh file, read back with gmsh."""
    import gmsh

    with gmsh_session("read"):
        gmsh.open(str(path))
        return {(d, gmsh.model.getPhysicalName(d, t)) for d, t in gmsh.model.getPhysicalGroups()}


def by_name(items, name):
    """The one item of `items` called `name` (asserts there is exactly one)."""
    found = [x for x in items if x.name == name]
    assert len(found) == 1, name
    return found[0]


@contextmanager
def open_msh(path):
    """Open a .msh file in a gmsh session; yields {physical name: (dim, tag)}."""
    import gmsh

    with gmsh_session("read"):
        gmsh.open(str(path))
        yield {gmsh.model.getPhysicalName(d, t): (d, t) for d, t in gmsh.model.getPhysicalGroups()}


def group_quads(group) -> np.ndarray:
    """(k, 4) node tags of the quadrangles of a 2D physical group (dim, tag), inside
    `open_msh`."""
    import gmsh

    quads = []
    for e in gmsh.model.getEntitiesForPhysicalGroup(*group):
        _, _, elem_nodes = gmsh.model.mesh.getElements(2, int(e))
        quads.append(np.asarray(elem_nodes[0], int).reshape(-1, 4))
    return np.vstack(quads)
