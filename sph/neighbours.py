"""Cell-linked list with a counting sort, particles reordered by cell, periodic-ready.

The domain box is cut into cells of side >= 2h (the kernel support) with one empty
padding cell on every side, so a particle's neighbours lie in the 3 (2D) or 9 (3D)
contiguous *rows* of cells around it: row = cells (ix-1 .. ix+1) at fixed (iz[, iy]).
Particles are sorted by cell index ``c = ix + ncx (iz + ncz iy)`` every step, so each row
is one contiguous range of particle indices ``[start[c-1], start[c+2])`` that a gather
loop walks without indirection (DESIGN.md: contiguous loads vectorise).

Particles outside the box get the sentinel cell ``ncells`` and sort to the end: the
active count is ``start[ncells]``; the caller treats the rest as escaped.

Periodic in x (thesis 3.7.2): the real cells span exactly the period, positions are
wrapped into it, and a row at the left or right end continues on the other side with the
coordinate shifted by one period (see `row_ranges`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numba

from sph.config import LIGHT_PARALLEL
import numpy as np


@dataclass(frozen=True)
class Grid:
    """Cell grid: origin (padding cell excluded), cell size, counts including padding."""

    dim: int
    origin: tuple[float, ...]  # (x0, z0) or (x0, y0, z0): lower corner of the real cells
    cell: float
    shape: tuple[int, ...]  # (ncx, ncz) or (ncx, ncy, ncz), each with 2 padding cells
    period_x: float = 0.0

    @property
    def ncells(self) -> int:
        return int(np.prod(self.shape))


def make_grid(dim: int, lower, upper, support: float, period_x: float = 0.0) -> Grid:
    """A grid over the box [lower, upper] (per axis, ordered as the position rows).

    Cells are cubes of side >= support. When periodic in x the side is period / n with
    n = floor(period / support) >= 3, so the real x cells span exactly one period.
    """
    lower = tuple(float(v) for v in lower)
    upper = tuple(float(v) for v in upper)
    cell = float(support)
    if period_x > 0.0:
        n = int(math.floor(period_x / support))
        if n < 3:
            raise ValueError(
                f"periodic_x={period_x!r} is not allowed: the period must be at least "
                f"3 kernel supports ({3 * support:.4g} m)"
            )
        cell = period_x / n
        upper = (lower[0] + period_x,) + upper[1:]
    counts = [max(int(math.ceil((upper[a] - lower[a]) / cell - 1e-9)), 1) for a in range(dim)]
    shape = tuple(n + 2 for n in counts)
    return Grid(dim=dim, origin=lower, cell=cell, shape=shape, period_x=float(period_x))


@lru_cache(maxsize=None)
def make_neighbour_functions(grid: Grid):
    """njit functions bound to `grid` as compile-time constants.

    Returns (assign_cells, counting_sort, row_part):
    * assign_cells(n, pos, cell): cell index per particle (wraps x when periodic);
    * counting_sort(n, cell, start, order): stable sort by cell, start has ncells + 2;
    * row_part(start, base, ix, part) -> (lo, hi, x shift) of one part of a row.
    """
    dim = grid.dim
    inv_cell = 1.0 / grid.cell
    ncx, ncz = grid.shape[0], grid.shape[-1]  # z is the last axis in 2D and 3D
    ncy = grid.shape[1] if dim == 3 else 1
    ncells = grid.ncells
    x0, z0 = grid.origin[0], grid.origin[-1]
    y0 = grid.origin[1] if dim == 3 else 0.0
    period = grid.period_x
    periodic = period > 0.0

    @numba.njit(parallel=LIGHT_PARALLEL, fastmath=False)
    def assign_cells(n, pos, cell):
        zrow = dim - 1
        for i in numba.prange(n):
            x = pos[0, i]
            if periodic:
                if x < x0:
                    x += period
                    if x >= x0 + period:  # x0 - tiny + period rounds to x0 + period
                        x = x0
                elif x >= x0 + period:
                    x -= period
                pos[0, i] = x
            fx = (x - x0) * inv_cell
            fz = (pos[zrow, i] - z0) * inv_cell
            fy = 0.0
            if dim == 3:
                fy = (pos[1, i] - y0) * inv_cell
            ok = (fx >= 0.0) and (fx < ncx - 2) and (fz >= 0.0) and (fz < ncz - 2)
            if dim == 3:
                ok = ok and (fy >= 0.0) and (fy < ncy - 2)
            if ok:
                ix = int(fx) + 1
                iz = int(fz) + 1
                iy = int(fy) + 1 if dim == 3 else 0
                cell[i] = ix + ncx * (iz + ncz * iy)
            else:
                cell[i] = ncells

    @numba.njit
    def counting_sort(n, cell, start, order):
        """Stable counting sort: start[c] = first index of cell c; start[ncells+1] = n."""
        start[:] = 0
        for i in range(n):
            start[cell[i] + 1] += 1
        for c in range(ncells + 1):
            start[c + 1] += start[c]
        # scatter with a running offset per cell (reuses start as cursor via a copy)
        cursor = start[: ncells + 1].copy()
        for i in range(n):
            c = cell[i]
            order[cursor[c]] = i
            cursor[c] += 1

    @numba.njit(inline="always")
    def row_part(start, base, ix, part):
        """Index range [lo, hi) and x shift of part `part` (0 or 1) of a neighbour row.

        `base` is the cell of the row in the particle's column `ix`. Non-periodic: part 0
        is cells base-1 .. base+1, part 1 is empty. Periodic x: in the first (last) real
        column the row's far cell is the last (first) real column, whose particles
        appear shifted by one period: x_j - period (x_j + period).
        """
        if not periodic:
            if part == 0:
                return start[base - 1], start[base + 2], 0.0
            return 0, 0, 0.0
        if ix == 1:
            if part == 0:
                return start[base], start[base + 2], 0.0
            far = base + (ncx - 3)
            return start[far], start[far + 1], -period
        if ix == ncx - 2:
            if part == 0:
                return start[base - 1], start[base + 1], 0.0
            far = base - (ncx - 3)
            return start[far], start[far + 1], period
        if part == 0:
            return start[base - 1], start[base + 2], 0.0
        return 0, 0, 0.0

    return assign_cells, counting_sort, row_part


@lru_cache(maxsize=None)
def make_row_walk(grid: Grid):
    """(n_rows, neighbour_row) for the gather loops: a particle in cell c (column ix)
    finds every neighbour in the index ranges

        for row in range(n_rows):
            lo, hi, sh = neighbour_row(start, c, ix, row)
            for j in range(lo, hi): ...   # neighbour x is x[j] + sh

    i.e. the 3 (2D) rows of cells around it, each in 1 part, or 2 when periodic in x
    (the far part shifted by one period, see `row_part`). One walk for every loop.

    3D: the 9 rows (iz - 1 .. iz + 1) x (iy - 1 .. iy + 1); with the cell index
    c = ix + ncx (iz + ncz iy) row (rz, ry) starts ncx rz + ncx ncz ry cells from c."""
    row_part = make_neighbour_functions(grid)[2]
    ncx = grid.shape[0]
    nparts = 2 if grid.period_x > 0.0 else 1
    if grid.dim == 2:

        @numba.njit(inline="always")
        def neighbour_row(start, c, ix, row):
            r = row // nparts
            return row_part(start, c + (r - 1) * ncx, ix, row - r * nparts)

        return 3 * nparts, neighbour_row

    ncz = grid.shape[-1]
    plane = ncx * ncz

    @numba.njit(inline="always")
    def neighbour_row3(start, c, ix, row):
        r = row // nparts
        rz = r % 3
        ry = r // 3
        return row_part(start, c + (rz - 1) * ncx + (ry - 1) * plane, ix, row - r * nparts)

    return 9 * nparts, neighbour_row3


@numba.njit(parallel=LIGHT_PARALLEL)
def gather_rows(src, order, n, scratch):
    """scratch[:, i] = src[:, order[i]], then copied back into src (in-place reorder)."""
    m = src.shape[0]
    for i in numba.prange(n):
        j = order[i]
        for d in range(m):
            scratch[d, i] = src[d, j]
    for i in numba.prange(n):
        for d in range(m):
            src[d, i] = scratch[d, i]


@numba.njit(parallel=LIGHT_PARALLEL)
def gather_1d(src, order, n, scratch):
    """scratch[i] = src[order[i]], then copied back (in-place reorder of a 1D array)."""
    for i in numba.prange(n):
        scratch[i] = src[order[i]]
    for i in numba.prange(n):
        src[i] = scratch[i]


def brute_force_pairs(pos: np.ndarray, radius: float, period_x: float = 0.0) -> set:
    """Reference neighbour pairs (i < j) with |x_i - x_j| < radius, O(N^2) numpy."""
    n = pos.shape[1]
    pairs = set()
    for i in range(n):
        d = pos[:, i : i + 1] - pos
        if period_x > 0.0:
            d[0] -= period_x * np.round(d[0] / period_x)
        r2 = np.sum(d * d, axis=0)
        for j in np.nonzero(r2 < radius * radius)[0]:
            if j > i:
                pairs.add((i, int(j)))
    return pairs
