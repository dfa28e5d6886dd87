"""Smoothing kernels with compact support 2h, in 2D and 3D.

Each builder returns two njit functions of the squared distance r2:
``w(r2)`` the kernel value W and ``fac(r2)`` the gradient factor F with
grad_i W_ij = F(r_ij) (x_i - x_j), i.e. F = (dW/dr) / r. Both are branch-free (out-of-range
pairs get exactly zero through max(., 0)) so the gather loops that call them vectorise.

* Wendland C2 (Wendland 1995; thesis eq. 3.19):
  W = aD (1 - q/2)^4 (2q + 1), 0 <= q = r/h <= 2, aD = 7/(4 pi h^2) (2D), 21/(16 pi h^3) (3D);
  F = -5 aD (1 - q/2)^3 / h^2.
* Cubic B-spline (Monaghan & Lattanzio 1985; thesis eq. 3.18):
  W = aD [ (2 - q)^3 / 4 - (1 - q)^3 ] for q < 1, aD (2 - q)^3 / 4 for 1 <= q < 2,
  written as aD [ max(2 - q, 0)^3 / 4 - max(1 - q, 0)^3 ];
  aD = 10/(7 pi h^2) (2D), 1/(pi h^3) (3D);
  F = aD [ -3/4 max(2-q,0)^2 + 3 max(1-q,0)^2 ] / (h^2 q), finite as q -> 0.
"""
from __future__ import annotations

import math
from functools import lru_cache

from sph.config import Kernel
from sph.jit import njit


def normalisation(kernel: Kernel, dim: int, h: float) -> float:
    """The constant aD of the kernel in `dim` dimensions."""
    if kernel is Kernel.WENDLAND_C2:
        return 7.0 / (4.0 * math.pi * h * h) if dim == 2 else 21.0 / (16.0 * math.pi * h**3)
    return 10.0 / (7.0 * math.pi * h * h) if dim == 2 else 1.0 / (math.pi * h**3)


@lru_cache(maxsize=None)
def make_kernel(kernel: Kernel, dim: int, h: float, fastmath: bool = True):
    """Return (w, fac): njit functions of r2 for the kernel value and gradient factor."""
    ad = normalisation(kernel, dim, h)
    inv_h = 1.0 / h
    inv_h2 = inv_h * inv_h
    jit = njit(inline="always", fastmath=fastmath)

    if kernel is Kernel.WENDLAND_C2:
        grad_c = -5.0 * ad * inv_h2

        @jit
        def w(r2):
            q = math.sqrt(r2) * inv_h
            t = max(1.0 - 0.5 * q, 0.0)
            t2 = t * t
            return ad * t2 * t2 * (2.0 * q + 1.0)

        @jit
        def fac(r2):
            q = math.sqrt(r2) * inv_h
            t = max(1.0 - 0.5 * q, 0.0)
            return grad_c * t * t * t

        return w, fac

    grad_c = ad * inv_h2

    @jit
    def w(r2):
        q = math.sqrt(r2) * inv_h
        a = max(2.0 - q, 0.0)
        b = max(1.0 - q, 0.0)
        return ad * (0.25 * a * a * a - b * b * b)

    @jit
    def fac(r2):
        q = max(math.sqrt(r2) * inv_h, 1.0e-12)
        a = max(2.0 - q, 0.0)
        b = max(1.0 - q, 0.0)
        return grad_c * (-0.75 * a * a + 3.0 * b * b) / q

    return w, fac
