"""Cell-linked list with a counting sort, particles reordered by cell, periodic-ready.

The domain box is cut into cells of side >= support / R (R = `Grid.reach` cells per
kernel support 2h, `REACH` = 1 by default) with R empty padding cells on every side, so a
particle's neighbours lie in the 2R + 1 (2D) or (2R + 1)^2 (3D) contiguous *rows* of
cells around it: row = cells (ix-R .. ix+R) at fixed (iz[, iy]). Particles are sorted by
cell index ``c = ix + ncx (iz + ncz iy)`` every step, so each row is one contiguous range
of particle indices ``[start[c-R], start[c+R+1])`` that a gather loop walks without
indirection (DESIGN.md: contiguous loads vectorise).

Why R = 1: a gather loop evaluates every pair in the (2R + 1) cells of side 2h / R
around a particle, (2R + 1)^2 (4 h^2 / R^2) = 36 h^2 for R = 1 and 25 h^2 for R = 2 in
2D, of which the support disc pi 4 h^2 = 12.6 h^2 holds the neighbours: R = 2 evaluates
31 % fewer pairs, but in 5 rows of ~10 particles instead of 3 of ~24 (h = sqrt(2) dp).
Measured on the DualSPHysics example (dp 0.02, 6,518 particles, Verlet, one thread,
2026-12-15, best of 4 x 200 steps, both grids in one process): R = 2 took 1.08 times
as long as R = 1; the shorter rows vectorise worse than the saved pairs gain.

Particles outside the box get the sentinel cell ``ncells`` and sort to the end: the
active count is ``start[ncells]``; the caller treats the rest as escaped.

Periodic in x (thesis 3.7.2): the real cells span exactly the period, positions are
wrapped into it, and a row at the left or right end continues on the other side with the
coordinate shifted by one period (see `row_part`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numba
import numpy as np

from sph.config import LIGHT_PARALLEL
from sph.jit import njit


REACH = 1
"""Cells per kernel support (the module docstring: R = 2 measured slower in 2D)."""


@dataclass(frozen=True)
class Grid:
    """Cell grid: origin (padding cells excluded), cell size, counts including padding;
    `reach` cells per kernel support, and as many padding cells on every side."""

    dim: int
    origin: tuple[float, ...]  # (x0, z0) or (x0, y0, z0): lower corner of the real cells
    cell: float
    shape: tuple[int, ...]  # (ncx, ncz) or (ncx, ncy, ncz), each with 2 reach padding cells
    period_x: float = 0.0
    reach: int = 1

    @property
    def ncells(self) -> int:
        return int(np.prod(self.shape))


def make_grid(dim: int, lower, upper, support: float, period_x: float = 0.0,
              reach: int = REACH) -> Grid:
    """A grid over the box [lower, upper] (per axis, ordered as the position rows).

    Cells are cubes of side >= support / reach. When periodic in x the side is
    period / n with n = floor(reach period / support) >= 3 reach (the period at least 3
    kernel supports), so the real x cells span exactly one period.
    """
    if not (isinstance(reach, int) and reach >= 1):
        raise ValueError(f"reach must be an integer >= 1, got {reach!r}")
    lower = tuple(float(v) for v in lower)
    upper = tuple(float(v) for v in upper)
    cell = float(support) / reach
    if period_x > 0.0:
        n = int(math.floor(reach * period_x / support))
        if n < 3 * reach:
            raise ValueError(
                f"periodic_x={period_x!r} is not allowed: the period must be at least "
                f"3 kernel supports ({3 * support:.4g} m)"
            )
        cell = period_x / n
        upper = (lower[0] + period_x,) + upper[1:]
    counts = [max(int(math.ceil((upper[a] - lower[a]) / cell - 1e-9)), 1) for a in range(dim)]
    shape = tuple(n + 2 * reach for n in counts)
    return Grid(dim=dim, origin=lower, cell=cell, shape=shape, period_x=float(period_x),
                reach=reach)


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
    k = grid.reach
    nreal = ncx - 2 * k  # real columns k .. ncx - k - 1

    @njit(parallel=LIGHT_PARALLEL, fastmath=False)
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
            ok = (fx >= 0.0) and (fx < ncx - 2 * k) and (fz >= 0.0) and (fz < ncz - 2 * k)
            if dim == 3:
                ok = ok and (fy >= 0.0) and (fy < ncy - 2 * k)
            if ok:
                ix = int(fx) + k
                iz = int(fz) + k
                iy = int(fy) + k if dim == 3 else 0
                cell[i] = ix + ncx * (iz + ncz * iy)
            else:
                cell[i] = ncells

    @njit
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

    @njit(inline="always")
    def row_part(start, base, ix, part):
        """Index range [lo, hi) and x shift of part `part` (0 or 1) of a neighbour row.

        `base` is the cell of the row in the particle's column `ix`; the row is columns
        ix-k .. ix+k (k = reach). Non-periodic: part 0 is all of it, part 1 is empty.
        Periodic x: part 0 is the row's real columns; where the row runs past the first
        (last) real column, part 1 is the columns it continues into at the other end,
        whose particles appear shifted by one period: x_j - period (x_j + period).
        """
        if not periodic:
            if part == 0:
                return start[base - k], start[base + k + 1], 0.0
            return 0, 0, 0.0
        lo_col = ix - k
        hi_col = ix + k
        if part == 0:
            a = max(lo_col, k)
            b = min(hi_col, ncx - k - 1)
            return start[base + (a - ix)], start[base + (b - ix) + 1], 0.0
        if lo_col < k:  # the row's left end wraps to the last real columns
            a = lo_col + nreal
            return start[base + (a - ix)], start[base + (ncx - k - 1 - ix) + 1], -period
        if hi_col > ncx - k - 1:  # the right end wraps to the first real columns
            b = hi_col - nreal
            return start[base + (k - ix)], start[base + (b - ix) + 1], period
        return 0, 0, 0.0

    return assign_cells, counting_sort, row_part


@lru_cache(maxsize=None)
def make_row_walk(grid: Grid):
    """(n_rows, neighbour_row) for the gather loops: a particle in cell c (column ix)
    finds every neighbour in the index ranges

        for row in range(n_rows):
            lo, hi, sh = neighbour_row(start, c, ix, row)
            for j in range(lo, hi): ...   # neighbour x is x[j] + sh

    i.e. the 2k + 1 (2D, k = reach) rows of cells around it, each in 1 part, or 2 when
    periodic in x (the far part shifted by one period, see `row_part`). One walk for
    every loop.

    3D: the (2k + 1)^2 rows (iz - k .. iz + k) x (iy - k .. iy + k); with the cell index
    c = ix + ncx (iz + ncz iy) row (rz, ry) starts ncx rz + ncx ncz ry cells from c."""
    row_part = make_neighbour_functions(grid)[2]
    ncx = grid.shape[0]
    nparts = 2 if grid.period_x > 0.0 else 1
    k = grid.reach
    span = 2 * k + 1
    if grid.dim == 2:

        @njit(inline="always")
        def neighbour_row(start, c, ix, row):
            r = row // nparts
            return row_part(start, c + (r - k) * ncx, ix, row - r * nparts)

        return span * nparts, neighbour_row

    ncz = grid.shape[-1]
    plane = ncx * ncz

    @njit(inline="always")
    def neighbour_row3(start, c, ix, row):
        r = row // nparts
        rz = r % span
        ry = r // span
        return row_part(start, c + (rz - k) * ncx + (ry - k) * plane, ix, row - r * nparts)

    return span * span * nparts, neighbour_row3


@njit(inline="always", fastmath=True)
def pair_offset(x, y, z, i, j, sh, three):
    """(dx, dy, dz, r2): x_i - x_j with the periodic shift sh of j's row in x, and its
    squared length; dy = 0 unless `three` (2D rows are (x, z): pass z as y too)."""
    dx = x[i] - (x[j] + sh)
    dz = z[i] - z[j]
    dy = 0.0
    r2 = dx * dx + dz * dz
    if three:
        dy = y[i] - y[j]
        r2 += dy * dy
    return dx, dy, dz, r2


@njit(parallel=LIGHT_PARALLEL)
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


@njit(parallel=LIGHT_PARALLEL)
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
