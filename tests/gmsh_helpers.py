"""Helpers shared by the geometry tests."""
from __future__ import annotations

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
