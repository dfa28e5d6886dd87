"""Cell-sort a particle cloud as sph.step's reorder does, for tests that call a compiled
neighbour loop directly (sph.interactions, sph.density_gradient)."""
from __future__ import annotations

import numpy as np

from sph.neighbours import make_neighbour_functions


def sort_by_cell(grid, pos: np.ndarray):
    """(sorted positions, cell, start, order): the cloud in cell order (every particle
    inside the grid, asserted), its cells and the grid's cell starts; order[k] is the
    original index of the k-th sorted particle."""
    assign_cells, counting_sort, _ = make_neighbour_functions(grid)
    n = pos.shape[1]
    cell = np.zeros(n, np.int64)
    order = np.zeros(n, np.int64)
    start = np.zeros(grid.ncells + 2, np.int64)
    p = pos.copy()
    assign_cells(n, p, cell)
    counting_sort(n, cell, start, order)
    assert int(start[grid.ncells]) == n  # the cloud lies inside the grid
    p = np.ascontiguousarray(p[:, order])
    assign_cells(n, p, cell)
    return p, cell, start, order
