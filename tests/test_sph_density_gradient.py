"""Antuono et al.'s delta-SPH diffusion (sph.density_gradient, sph.continuity).

A block of fluid particles on the lattice (2D and 3D; dp 0.01 m, h = sqrt(2) dp), its
top, bottom and sides free (every particle within 2h of an edge has a truncated kernel
support, corners the sparsest), at rest, with a density field that is linear in space and
not hydrostatic (a horizontal gradient beside a vertical one that is not rho0 g / c0^2).

* The renormalized gradient is exact for a linear field wherever the support is not too
  sparse (det of the renormalization matrix > DET_MIN): to 1e-9 of the gradient
  (fastmath reorders the sums), at the edges as inside; where it is too sparse it is 0.
* At rest the continuity term vanishes, so the loop's drho/dt is the diffusion alone.
  Antuono's removes the linear part: zero (to round-off) wherever both pair partners
  have a gradient; Fourtakas's (positive control) is of order delta h c0 |grad rho| / h
  at the truncated supports, and Antuono's with the same field but one particle's density
  raised (a curvature) diffuses that bump down, as a diffusion must.
"""
from __future__ import annotations

import numpy as np
import pytest

from cell_sort import sort_by_cell
from sph.config import SolverConfig
from sph.density_gradient import DET_MIN, make_density_gradient
from sph.interactions import make_interactions
from sph.neighbours import make_grid

DP = 0.01
C0 = 20.0
GRAD = {2: np.array([3.0, -5.0]), 3: np.array([3.0, 2.0, -5.0])}  # kg/m^4


def _block(dim: int):
    nx, ny, nz = 12, 6, 8
    axes = [np.arange(nx), np.arange(ny), np.arange(nz)] if dim == 3 else \
        [np.arange(nx), np.arange(nz)]
    grid = np.meshgrid(*axes, indexing="ij")
    pos = np.vstack([g.ravel() * DP + 0.05 for g in grid])
    return pos


def _run(dim: int, kind: str, bump: bool = False):
    config = SolverConfig(dim=dim, dp=DP, c0=C0, density_diffusion=kind,
                          width=0.1 if dim == 3 else 0.0)
    pos = _block(dim)
    n = pos.shape[1]
    lower = (0.0,) * dim
    upper = tuple(pos.max(axis=1) + 0.05)
    grid = make_grid(dim, lower, upper, config.support)
    p, cell, start, _ = sort_by_cell(grid, pos)
    rho = config.rho0 + (GRAD[dim][:, None] * (p - p.mean(axis=1, keepdims=True))).sum(axis=0)
    centre = int(np.argmin(((p - p.mean(axis=1, keepdims=True)) ** 2).sum(axis=0)))
    if bump:
        rho[centre] += 0.5
    press = config.tait_b * ((rho / config.rho0) ** config.gamma - 1.0)
    cs = config.c0 * (rho / config.rho0) ** 3
    mass = np.full(n, config.rho0 * DP**dim)
    inv_rho = 1.0 / rho
    fluid = np.ones(n)
    grad_rho = np.zeros((dim, n))
    if config.density_gradient:
        make_density_gradient(config, grid)(n, p, mass, rho, inv_rho, fluid, cell, start, grad_rho)
    arho = np.zeros(n)
    make_interactions(config, grid)(
        n, p, np.zeros((dim, n)), mass, rho, press / rho**2, cs, inv_rho, fluid, cell, start,
        np.zeros((dim, n)), arho, np.zeros(n), np.zeros((dim * (dim + 1) // 2, 0)),
        np.zeros((dim * dim, 0)), np.zeros((dim, 0)), np.zeros((dim, 0)), grad_rho)
    return config, p, grad_rho, arho, centre


@pytest.mark.parametrize("dim", [2, 3])
def test_renormalized_gradient_is_exact_for_a_linear_field_at_free_edges(dim):
    _, p, grad_rho, _, _ = _run(dim, "antuono")
    has = np.any(grad_rho != 0.0, axis=0)
    assert has.mean() > 0.95  # only the sparsest corners fall back
    err = np.abs(grad_rho[:, has] - GRAD[dim][:, None]).max()
    assert err <= 1e-9 * np.abs(GRAD[dim]).max(), err
    edge = np.any((p - p.min(axis=1, keepdims=True) < 2 * DP)
                  | (p.max(axis=1, keepdims=True) - p < 2 * DP), axis=0)
    assert np.sum(has & edge) > 0.5 * edge.sum()  # the truncated supports were tested too


@pytest.mark.parametrize("dim", [2, 3])
def test_antuono_diffuses_nothing_of_a_linear_field_where_fourtakas_does(dim):
    config, p, grad_rho, a_antuono, _ = _run(dim, "antuono")
    _, _, _, a_fourtakas, _ = _run(dim, "fourtakas")
    # the scale of the diffusion a linear field drives at a half support:
    # delta h c0 |grad rho| / h = delta c0 |grad rho|
    scale = config.delta * config.c0 * np.abs(GRAD[dim]).max()
    assert np.abs(a_fourtakas).max() > 0.1 * scale  # positive control
    # a pair whose partner fell back (no gradient) keeps half its linear part: the
    # particles with such a neighbour are left out
    has = np.all(grad_rho != 0.0, axis=0)
    r2 = ((p[:, :, None] - p[:, None, :]) ** 2).sum(axis=0)
    full = ~np.any((r2 < config.support**2) & ~has[None, :], axis=1)
    assert full.mean() > 0.6  # the eight 3D corners reach 29 % of this small block
    assert np.abs(a_antuono[full]).max() < 1e-6 * scale


def test_antuono_diffuses_a_density_bump_down():
    config, _, _, a_flat, centre = _run(2, "antuono")
    _, _, _, a_bump, _ = _run(2, "antuono", bump=True)
    assert a_bump[centre] < -0.1 * config.delta * config.c0 * 0.5 / DP  # the bump decays
    assert abs(a_flat[centre]) < 1e-6 * abs(a_bump[centre])


def test_det_min_is_a_fraction_of_the_full_supports():
    assert 0.0 < DET_MIN < 0.5
