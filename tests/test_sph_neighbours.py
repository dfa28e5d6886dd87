"""Unit tests of sph/neighbours.py: cell grid, counting sort, neighbour rows (2D).

The pairs within the support radius found by walking the cell-linked list (assign_cells,
counting_sort, row_part, as the gather loops of sph.interactions do) must be exactly the
pairs of `brute_force_pairs`, with and without periodic x, with one or two cells per
kernel support (`Grid.reach`: rows of 3 or 5 cells), for random clouds that include
particles outside the grid (those get the sentinel cell ``ncells``, sort to the end and
are not part of the search: the active count is ``start[ncells]``).
"""
from __future__ import annotations

import numpy as np
import pytest

from sph.neighbours import (brute_force_pairs, gather_1d, gather_rows, make_grid,
                            make_neighbour_functions)

SUPPORT = 0.1
LOWER = (0.2, -0.1)
UPPER = (1.2, 0.5)


def _cloud(rng, n_in, lower, upper, n_out_x, n_out_z, span_x):
    """n_in particles uniform in the box, plus particles beyond it in x (by up to span_x)
    and in z, shuffled."""
    x0, z0 = lower
    x1, z1 = upper
    inside = np.vstack([rng.uniform(x0, x1, n_in), rng.uniform(z0, z1, n_in)])
    side = rng.choice([-1.0, 1.0], n_out_x)
    dx = rng.uniform(0.01, span_x, n_out_x)
    out_x = np.vstack([np.where(side < 0, x0 - dx, x1 + dx), rng.uniform(z0, z1, n_out_x)])
    out_z = np.vstack([rng.uniform(x0, x1, n_out_z),
                       np.where(rng.random(n_out_z) < 0.5, z0 - rng.uniform(0.01, 0.3, n_out_z),
                                z1 + 0.2 + rng.uniform(0.01, 0.3, n_out_z))])
    pos = np.hstack([inside, out_x, out_z])
    return np.ascontiguousarray(pos[:, rng.permutation(pos.shape[1])])


def _expected_active(grid, pos):
    """Wrapped x and the in-grid mask, computed independently of the module."""
    x = pos[0].copy()
    x0, z0 = grid.origin
    if grid.period_x > 0.0:
        x = np.where(x < x0, x + grid.period_x, np.where(x >= x0 + grid.period_x,
                                                         x - grid.period_x, x))
    nx, nz = grid.shape[0] - 2 * grid.reach, grid.shape[1] - 2 * grid.reach
    fx = (x - x0) / grid.cell
    fz = (pos[1] - z0) / grid.cell
    ok = (fx >= 0) & (fx < nx) & (fz >= 0) & (fz < nz)
    return x, ok


def _cell_list_pairs(grid, pos):
    """Sort `pos` (in place wrap, as assign_cells does) and walk the neighbour rows.

    Returns (directed pairs as original indices, cell, order, start, n_active).
    """
    assign_cells, counting_sort, row_part = make_neighbour_functions(grid)
    n = pos.shape[1]
    cell = np.zeros(n, np.int64)
    order = np.zeros(n, np.int64)
    start = np.zeros(grid.ncells + 2, np.int64)
    assign_cells(n, pos, cell)
    counting_sort(n, cell, start, order)
    n_active = int(start[grid.ncells])
    ps = pos[:, order[:n_active]]
    cs = cell[order[:n_active]]
    ncx = grid.shape[0]
    nparts = 2 if grid.period_x > 0.0 else 1
    r2max = SUPPORT * SUPPORT
    directed = []
    k = grid.reach
    for i in range(n_active):
        c = int(cs[i])
        ix = c % ncx
        for r in range(2 * k + 1):
            base = c + (r - k) * ncx
            for part in range(nparts):
                lo, hi, sh = row_part(start, base, ix, part)
                if hi <= lo:
                    continue
                j = np.arange(lo, hi)
                dx = ps[0, i] - (ps[0, j] + sh)
                dz = ps[1, i] - ps[1, j]
                hit = j[(dx * dx + dz * dz < r2max) & (j != i)]
                directed.extend((int(order[i]), int(order[k])) for k in hit)
    return directed, cell, order, start, n_active


CASES = [
    pytest.param(0.0, 1, id="bounded"),
    pytest.param(1.0, 2, id="periodic-10-columns"),
    pytest.param(0.35, 3, id="periodic-3-columns"),  # smallest period allowed: 3 supports
]


@pytest.mark.parametrize("reach", [1, 2])
@pytest.mark.parametrize("period, seed", CASES)
def test_cell_list_pairs_equal_brute_force(period, seed, reach):
    rng = np.random.default_rng(seed)
    upper = (LOWER[0] + period, UPPER[1]) if period else UPPER
    grid = make_grid(2, LOWER, upper, SUPPORT, period_x=period, reach=reach)
    assert grid.reach == reach and grid.cell * reach >= SUPPORT - 1e-12
    n_in = 500 if period != 0.35 else 200
    # beyond the box in x: periodic clouds wrap those within one period back in
    span_x = 0.5 * period if period else 0.3
    pos = _cloud(rng, n_in, LOWER, upper, n_out_x=60, n_out_z=40, span_x=span_x)
    x_wrapped, active = _expected_active(grid, pos)

    work = pos.copy()
    directed, cell, order, start, n_active = _cell_list_pairs(grid, work)

    # escaped particles: exactly the ones outside the grid, counted and sorted to the end
    assert n_active == int(active.sum())
    assert n_active < pos.shape[1]  # the cloud does have escapees
    assert set(order[n_active:].tolist()) == set(np.nonzero(~active)[0].tolist())
    assert np.all(cell[~active] == grid.ncells)
    assert np.all(cell[active] < grid.ncells)
    # positions wrapped into the period (only x, only when periodic)
    assert np.array_equal(work[0, active], x_wrapped[active])
    assert np.array_equal(work[1], pos[1])

    # each unordered pair is found once from each side, never twice from one side
    assert len(directed) == len(set(directed))
    found = {(min(a, b), max(a, b)) for a, b in directed}
    assert len(directed) == 2 * len(found)

    idx = np.nonzero(active)[0]
    ref_local = brute_force_pairs(pos[:, idx], SUPPORT, period_x=period)
    ref = {(int(idx[a]), int(idx[b])) for a, b in ref_local}
    assert len(ref) > 5 * n_active  # a dense cloud: many neighbours per particle
    assert found == ref
    if period:
        # the periodic images matter: some pairs are only neighbours across the seam
        seam = [(a, b) for a, b in ref if abs(x_wrapped[a] - x_wrapped[b]) > SUPPORT]
        assert seam


@pytest.mark.parametrize("reach", [1, 2])
def test_counting_sort_orders_by_cell_stably(reach):
    rng = np.random.default_rng(7)
    grid = make_grid(2, LOWER, UPPER, SUPPORT, reach=reach)
    pos = _cloud(rng, 300, LOWER, UPPER, n_out_x=20, n_out_z=10, span_x=0.3)
    assign_cells, counting_sort, _ = make_neighbour_functions(grid)
    n = pos.shape[1]
    cell = np.zeros(n, np.int64)
    order = np.zeros(n, np.int64)
    start = np.full(grid.ncells + 2, -7, np.int64)  # garbage: counting_sort must reset it
    assign_cells(n, pos, cell)
    counting_sort(n, cell, start, order)

    assert sorted(order.tolist()) == list(range(n))  # a permutation
    sorted_cells = cell[order]
    assert np.all(np.diff(sorted_cells) >= 0)
    # stable: equal cells keep the original order
    same = np.diff(sorted_cells) == 0
    assert np.all(np.diff(order)[same] > 0)
    # start[c] .. start[c+1] is exactly cell c; start[ncells + 1] = n
    assert start[0] == 0 and start[grid.ncells + 1] == n
    counts = np.bincount(cell, minlength=grid.ncells + 1)
    assert np.array_equal(np.diff(start), counts)
    # cell index = ix + ncx iz with ix, iz counted from the first padding cell
    ncx = grid.shape[0]
    ix = (np.floor((pos[0] - grid.origin[0]) / grid.cell)).astype(int) + reach
    iz = (np.floor((pos[1] - grid.origin[1]) / grid.cell)).astype(int) + reach
    inside = cell < grid.ncells
    assert np.array_equal(cell[inside], (ix + ncx * iz)[inside])
    # padding cells stay empty
    pad = np.zeros(grid.shape, bool)  # indexed [ix, iz]
    pad[:reach, :] = pad[-reach:, :] = pad[:, :reach] = pad[:, -reach:] = True
    pad_cells = np.array([i + ncx * k for i in range(grid.shape[0])
                          for k in range(grid.shape[1]) if pad[i, k]])
    assert np.all(counts[pad_cells] == 0)

    # reordering the carried arrays by `order`
    scratch_rows = np.zeros((3, n))
    scratch_f8 = np.zeros(n)
    moved = pos.copy()
    gather_rows(moved, order, n, scratch_rows)
    assert np.array_equal(moved, pos[:, order])
    rho = rng.uniform(990.0, 1010.0, n)
    moved_rho = rho.copy()
    gather_1d(moved_rho, order, n, scratch_f8)
    assert np.array_equal(moved_rho, rho[order])


def test_grid_shapes():
    g = make_grid(2, (0.0, 0.0), (1.0, 0.55), 0.1, reach=1)
    assert g.cell == 0.1 and g.shape == (12, 8)  # 10 x 6 real cells + padding
    assert g.ncells == 96
    p = make_grid(2, (0.0, 0.0), (5.0, 0.5), 0.3, period_x=1.0, reach=1)
    assert p.shape[0] == 3 + 2 and p.cell == pytest.approx(1.0 / 3.0)
    assert p.cell >= 0.3
    # two cells per support: half the side, two padding cells a side
    g2 = make_grid(2, (0.0, 0.0), (1.0, 0.55), 0.1, reach=2)
    assert g2.reach == 2 and g2.cell == 0.05 and g2.shape == (20 + 4, 11 + 4)
    p2 = make_grid(2, (0.0, 0.0), (5.0, 0.5), 0.3, period_x=1.0, reach=2)
    assert p2.shape[0] == 6 + 4 and p2.cell == pytest.approx(1.0 / 6.0)
    for reach in (1, 2):
        with pytest.raises(ValueError, match="periodic_x"):
            make_grid(2, (0.0, 0.0), (1.0, 0.5), 0.4, period_x=1.0, reach=reach)  # 2 supports
    with pytest.raises(ValueError, match="reach"):
        make_grid(2, (0.0, 0.0), (1.0, 0.5), 0.1, reach=0)
