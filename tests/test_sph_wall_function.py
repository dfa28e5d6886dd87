"""The wall function (sph.wall_function): Reichardt's law inverted for u*, and the wall's
force it spreads over the near-wall particles equal to rho u*^2 per unit wall area.

* `friction_velocity` inverts U+ = U / u* = f(y u* / nu) to round-off from the viscous
  sublayer (y+ = 0.3) to the far log region (y+ = 10^5); the step's table lookup
  (`make_wall_shear`) gives the same u* within 10^-4 from Re_y = 5e-7 to 6e5; f has its
  two limits:
  U+ = y+ (within 1 % at y+ = 0.5) and the log law ln(9.8 y+) / 0.41 of OpenFOAM's wall
  functions (within 1 % at y+ = 300-3000).
* Over a flat Adami wall (three layers, periodic in x) a fluid lattice whose rows move
  with Reichardt's profile of one u* (y = (k + 1/2) dp) gets from one force evaluation a
  total x force of -rho u*^2 per unit length of wall: each row's particles find that u*
  from their own speed and distance, and the weights 2 |G_i| sum to 1 over the rows
  (sum_i V_i |G_i| = phi(0) = 1/2, the wall's kernel share at its surface). The
  fluid-fluid viscous pairs cancel in the sum (equal and opposite). Tolerance 2 %: the
  discrete sum of the midpoint rows against the integral of |d phi / dy|.
  A fluid at rest relative to the wall feels nothing, and the force opposes the motion.
* The same in 3D (a lattice NY columns across, the columns a support from its y edges).
* A wall function needs Adami no-slip walls and the laminar viscosity: anything else
  is refused by name before compilation.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from cell_sort import sort_by_cell
from sph.config import ConfigError, SolverConfig
from sph.interactions import make_interactions
from sph.jit import njit
from sph.neighbours import make_grid
from sph.wall_function import friction_velocity, make_wall_shear, reichardt

NU = 1.0e-6
DP = 0.006  # the ci jump's spacing range
N_WALL, N_FLUID, NX, NY = 3, 10, 12, 10


@njit
def _ustar(speed, y, nu):
    return friction_velocity(speed, y, nu)


_shear = make_wall_shear()


@njit
def _table_ustar(speed, y, nu):
    """u* of the step's table lookup: with |G| = 1 and motion along x, a_x = -2 u*^2."""
    ax = _shear(0.0, 0.0, -1.0, speed, 0.0, 0.0, (y + 0.5 * DP) ** 2, 0.5 * DP, nu)[0]
    return (-0.5 * ax) ** 0.5


@njit
def _uplus(yp):
    return reichardt(yp)[0]


@pytest.mark.parametrize("yp", [0.3, 3.0, 11.0, 30.0, 300.0, 3000.0, 1.0e5])
def test_friction_velocity_inverts_reichardt(yp):
    ustar, y = 0.1, 0.003
    nu = y * ustar / yp
    speed = ustar * _uplus(yp)
    assert _ustar(speed, y, nu) == pytest.approx(ustar, rel=1e-10)


@pytest.mark.parametrize("speed", [1e-6, 1e-4, 0.01, 0.3, 3.0, 30.0])
def test_the_steps_table_gives_newtons_friction_velocity(speed):
    for y in (0.0005, 0.003, 0.02):
        exact = _ustar(speed, y, NU)
        assert _table_ustar(speed, y, NU) == pytest.approx(exact, rel=1e-4), (speed, y)


def test_reichardt_has_the_sublayer_and_the_log_law():
    assert _uplus(0.5) == pytest.approx(0.5, rel=0.01)
    for yp in (300.0, 1000.0, 3000.0):
        assert _uplus(yp) == pytest.approx(math.log(9.8 * yp) / 0.41, rel=0.01)
    assert _ustar(0.0, 0.003, NU) == 0.0


def _wall_and_fluid(ustar: float, dim: int = 2):
    """Positions, velocities and the fluid flags of a flat wall under a fluid lattice
    moving with Reichardt's profile of `ustar` along x (3D: NY columns across y)."""
    xs = (np.arange(NX) + 0.5) * DP
    zs = np.concatenate([-(np.arange(N_WALL) + 0.5) * DP, (np.arange(N_FLUID) + 0.5) * DP])
    axes = [xs, (np.arange(NY) + 0.5) * DP, zs] if dim == 3 else [xs, zs]
    pos = np.vstack([g.ravel() for g in np.meshgrid(*axes, indexing="ij")])
    fluid = (pos[-1] > 0).astype(float)
    vel = np.zeros_like(pos)
    y = pos[-1, fluid == 1.0]
    vel[0, fluid == 1.0] = [ustar * _uplus(v * ustar / NU) for v in y]
    return pos, vel, fluid


def _wall_force(pos, vel, fluid):
    """The total force per unit wall area [N/m^2] (x, z) on the fluid of one evaluation;
    in 3D over the columns more than a support from the lattice's y edges."""
    dim = pos.shape[0]
    config = SolverConfig(dim=dim, dp=DP, c0=30.0, viscosity="laminar", nu=NU, wall="adami",
                          wall_function="smooth", density_diffusion="none", gravity=0.0,
                          periodic_x=NX * DP, width=NY * DP if dim == 3 else 0.0)
    length = NX * DP
    lower = (0.0,) * (dim - 1) + (-N_WALL * DP,)
    upper = (length,) + ((NY * DP,) if dim == 3 else ()) + ((N_FLUID + 1) * DP,)
    grid = make_grid(dim, lower, upper, config.support, period_x=length)
    p, cell, start, order = sort_by_cell(grid, pos)
    v = np.ascontiguousarray(vel[:, order])
    fl = np.ascontiguousarray(fluid[order])
    n = p.shape[1]
    rho = np.full(n, config.rho0)
    mass = np.full(n, config.particle_mass)
    ace = np.zeros((dim, n))
    n_tau, n_grad = (3, 4) if dim == 2 else (6, 9)
    make_interactions(config, grid)(
        n, p, v, mass, rho, np.zeros(n), np.full(n, config.c0), 1.0 / rho, fl, cell, start,
        ace, np.zeros(n), np.zeros(n), np.zeros((n_tau, 0)), np.zeros((n_grad, 0)),
        np.zeros((dim, 0)), np.zeros((dim, n)), np.zeros((dim, 0)))
    on = fl == 1.0
    area = length
    if dim == 3:
        inner = (p[1] > config.support) & (p[1] < NY * DP - config.support)
        on &= inner
        area = length * DP * len(np.unique(np.floor(p[1, on] / DP)))
    return (mass[on] * ace[0, on]).sum() / area, (mass[on] * ace[-1, on]).sum() / area


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("ustar", [0.02, 0.12])
def test_wall_force_is_rho_ustar_squared(ustar, dim):
    fx, fz = _wall_force(*_wall_and_fluid(ustar, dim))
    expected = -1000.0 * ustar**2
    print(f"{dim}D u* {ustar}: wall force {fx:.4f} N/m^2 against {expected:.4f} "
          f"({fx / expected - 1:+.2%})")
    assert fx == pytest.approx(expected, rel=0.02)
    assert abs(fz) <= 1e-9 * abs(expected)


@pytest.mark.parametrize("dim", [2, 3])
def test_no_force_without_relative_motion(dim):
    pos, vel, fluid = _wall_and_fluid(0.05, dim)
    vel[:] = 0.0
    assert _wall_force(pos, vel, fluid) == (0.0, 0.0)


def test_the_wall_function_is_refused_where_it_has_no_meaning():
    for extra, lacking in (({"wall": "dbc"}, "Adami"), ({"viscosity": "artificial"}, "laminar"),
                           ({"no_slip": False}, "no-slip")):
        kwargs = {"dp": DP, "c0": 30.0, "viscosity": "laminar", "wall": "adami",
                  "wall_function": "smooth"} | extra
        with pytest.raises(ConfigError, match=f"wall_function='smooth'.*lacks: .*{lacking}"):
            SolverConfig(**kwargs)
    with pytest.raises(ConfigError, match="wall_function='rough'"):
        SolverConfig(dp=DP, c0=30.0, wall_function="rough")
