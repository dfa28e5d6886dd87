"""Unit tests of sph/kernels.py: Wendland C2 and cubic B-spline in 2D and 3D.

Sign convention (sph.kernels docstring): ``fac(r2)`` is F = (dW/dr) / r, so
grad_i W_ij = F (x_i - x_j). Hence on a lattice of volume V_j = dp^dim

    sum_j (x_i - x_j) (x) grad_i W_ij V_j = sum_j F r_ij (x) r_ij V_j  ->  -I
    (equivalently sum_j (x_j - x_i) (x) grad_i W_ij V_j -> +I),

and sum_j W_ij V_j -> 1. On a lattice these sums are exact only in the limit h/dp -> oo:
at the smoothing lengths used in practice (h/dp = sqrt(2) .. sqrt(3)) the lattice error of
these compact kernels is of order 1e-3 .. 2e-2 (measured worst: 6.4e-3 for sum W, Wendland
2D h = sqrt(2) dp; 1.6e-2 for the gradient moment, cubic spline 2D h = sqrt(2) dp). The
1e-3 tolerance is therefore checked at h = 3 dp (the largest h the configuration allows),
where the measured worst errors are 1.6e-4 (sum W) and 2.2e-4 (gradient moment), and the
practical resolutions are checked against 1e-2 / 2.5e-2, which still catch any wrong
normalisation constant, power of h or sign.
"""
from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from sph.config import Kernel, SolverConfig
from sph.kernels import make_kernel, normalisation

DP = 0.01  # lattice spacing [m]; the tests are scale-free but use a physical size
KERNELS = (Kernel.WENDLAND_C2, Kernel.CUBIC_SPLINE)
DEFAULT_H_FACTOR = SolverConfig(dp=DP, c0=10.0).h_factor  # sqrt(2)
# (h/dp, partition-of-unity tolerance, gradient-moment tolerance)
PRACTICAL = [(DEFAULT_H_FACTOR, 1e-2, 2.5e-2), (math.sqrt(3.0), 1e-2, 2.5e-2), (1.5, 1e-2, 2.5e-2)]
CONVERGED = [(3.0, 1e-3, 1e-3)]
OFFSETS = {"on_lattice": (0.0, 0.0, 0.0), "off_lattice": (0.31, 0.17, 0.43)}


def _vec(kernel: Kernel, dim: int, h: float):
    w, fac = make_kernel(kernel, dim, h)
    return np.vectorize(w, otypes=[float]), np.vectorize(fac, otypes=[float])


def _lattice_sums(kernel: Kernel, dim: int, h: float, offset):
    """(sum_j W_ij V_j, sum_j (x_i - x_j) (x) grad_i W_ij V_j) at point x_i = offset * dp."""
    w, fac = _vec(kernel, dim, h)
    m = int(math.ceil(2.0 * h / DP)) + 2
    axis = np.arange(-m, m + 1) * DP
    lattice = np.array(list(itertools.product(axis, repeat=dim))).T  # (dim, N)
    xi = np.asarray(offset[:dim])[:, None] * DP
    d = xi - lattice  # x_i - x_j
    r2 = np.sum(d * d, axis=0)
    vol = DP**dim
    f = fac(r2)
    grad = f * d  # grad_i W_ij = F (x_i - x_j)
    s0 = float(np.sum(w(r2)) * vol)
    moment = np.einsum("ai,bi->ab", d, grad) * vol
    return s0, moment


CASES = [
    pytest.param(k, dim, hf, tw, tg, off, id=f"{k.value}-{dim}d-h{hf:.3f}dp-{off}")
    for k in KERNELS
    for dim in (2, 3)
    for hf, tw, tg in PRACTICAL + CONVERGED
    for off in OFFSETS
]


@pytest.mark.parametrize("kernel, dim, h_factor, tol_w, tol_grad, offset", CASES)
def test_lattice_partition_of_unity_and_gradient_moment(kernel, dim, h_factor, tol_w, tol_grad,
                                                        offset):
    s0, moment = _lattice_sums(kernel, dim, h_factor * DP, OFFSETS[offset])
    assert abs(s0 - 1.0) < tol_w, f"sum_j W V_j = {s0!r}"
    err = np.abs(moment + np.eye(dim)).max()
    assert err < tol_grad, f"sum_j x_ij (x) grad_i W V_j = \n{moment}\n (expected -I)"
    # the moment must be symmetric (F r_ij (x) r_ij), whatever the lattice error
    assert np.allclose(moment, moment.T, rtol=0.0, atol=1e-12)


@pytest.mark.parametrize("kernel", KERNELS, ids=lambda k: k.value)
@pytest.mark.parametrize("dim", (2, 3))
def test_lattice_sums_converge_with_h_over_dp(kernel, dim):
    """The partition-of-unity error at h = 3 dp is well below the one at h = sqrt(2) dp."""
    coarse, _ = _lattice_sums(kernel, dim, DEFAULT_H_FACTOR * DP, OFFSETS["on_lattice"])
    fine, _ = _lattice_sums(kernel, dim, 3.0 * DP, OFFSETS["on_lattice"])
    assert abs(fine - 1.0) < 0.2 * abs(coarse - 1.0)


@pytest.mark.parametrize("kernel", KERNELS, ids=lambda k: k.value)
@pytest.mark.parametrize("dim", (2, 3))
@pytest.mark.parametrize("h_factor", (DEFAULT_H_FACTOR, 1.5))
def test_compact_support_and_sign(kernel, dim, h_factor):
    h = h_factor * DP
    w, fac = _vec(kernel, dim, h)
    ad = normalisation(kernel, dim, h)
    # beyond the support (past the rounding of sqrt(r2) at r = 2h): exactly zero
    outside = np.concatenate([[2.0 * h * (1.0 + 1e-12)], np.linspace(2.0 * h, 4.0 * h, 50)[1:]])
    r2 = outside**2
    assert np.all(w(r2) == 0.0)
    assert np.all(fac(r2) == 0.0)
    # at r = 2h itself only the rounding of sqrt((2h)^2) is left
    assert abs(w((2.0 * h) ** 2)) <= 1e-12 * ad
    assert abs(fac((2.0 * h) ** 2)) <= 1e-12 * ad / h**2
    inside = np.linspace(1e-6, 1.0 - 1e-6, 200) * 2.0 * h
    assert np.all(w(inside**2) > 0.0)
    assert np.all(fac(inside**2) < 0.0)  # W decreases with r: grad_i W points towards j
    # at q = 0 both shapes are 1 (Wendland: 1^4 (0 + 1); cubic: 2^3/4 - 1), so W(0) = aD
    assert w(0.0) == pytest.approx(ad, rel=1e-12)
    assert np.isfinite(fac(0.0))


@pytest.mark.parametrize("kernel", KERNELS, ids=lambda k: k.value)
@pytest.mark.parametrize("dim", (2, 3))
@pytest.mark.parametrize("h_factor", (DEFAULT_H_FACTOR, 1.5))
def test_normalisation_integral(kernel, dim, h_factor):
    """int W dV = 1: radial integral with 2 pi r (2D) or 4 pi r^2 (3D), trapezoid rule."""
    h = h_factor * DP
    w, _ = _vec(kernel, dim, h)
    r = np.linspace(0.0, 2.0 * h, 40001)
    shell = 2.0 * np.pi * r if dim == 2 else 4.0 * np.pi * r * r
    integral = np.trapezoid(w(r * r) * shell, r)
    assert integral == pytest.approx(1.0, abs=1e-6)


@pytest.mark.parametrize("kernel", KERNELS, ids=lambda k: k.value)
@pytest.mark.parametrize("dim", (2, 3))
@pytest.mark.parametrize("h_factor", (DEFAULT_H_FACTOR, 1.5))
def test_gradient_factor_matches_finite_difference(kernel, dim, h_factor):
    """fac(r2) = (dW/dr) / r against a central difference of W in r."""
    h = h_factor * DP
    w, fac = _vec(kernel, dim, h)
    r = np.linspace(0.02, 1.98, 199) * h  # includes q = 1 (cubic spline knot)
    e = 1e-6 * h
    dwdr = (w((r + e) ** 2) - w((r - e) ** 2)) / (2.0 * e)
    expected = dwdr / r
    got = fac(r * r)
    scale = np.abs(expected).max()
    assert np.abs(got - expected).max() < 1e-6 * scale
    # and the analytic limit at r -> 0 (both kernels): F(0) = W''(0)
    lim = -5.0 * normalisation(kernel, dim, h) / h**2 if kernel is Kernel.WENDLAND_C2 \
        else -3.0 * normalisation(kernel, dim, h) / h**2
    assert fac((1e-4 * h) ** 2) == pytest.approx(lim, rel=1e-3)
