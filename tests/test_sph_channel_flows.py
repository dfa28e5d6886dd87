"""Periodic channel flows against their analytic solutions (issue 4: periodic boundaries).

Both flows start from rest between plates z = 0 and z = H, periodic in x (thesis 3.7.2),
laminar viscosity (Lo & Shao 2002) and no gravity, and are compared with the transient
series solutions (Morris, Fox & Zhu 1997, eqs. 23 and 24) at the end time:

* Poiseuille, body force F along x, both plates fixed:
  u(z, t) = F/(2 nu) z (H - z)
            - sum_n 4 F H^2 / (nu pi^3 (2n+1)^3) sin((2n+1) pi z / H) exp(-(2n+1)^2 pi^2 nu t / H^2)
* Couette, top plate moving at U:
  u(z, t) = U z / H + sum_n 2 U (-1)^n / (n pi) sin(n pi z / H) exp(-n^2 pi^2 nu t / H^2)

Criterion (issue 4): the velocity profile within 2 % of the analytic solution, i.e. the
largest difference of the row-averaged particle velocity from u(z, t) at most 2 % of the
flow's velocity scale (u_max = F H^2 / (8 nu), or U). Both wall conditions run: the
generalized wall condition of Adami et al. (2012), whose extrapolated wall velocity sets
no-slip at the wall surface (half a spacing outside the last fluid row), and plain DBC.
"""
from __future__ import annotations

import math

import numpy as np
import pytest

from geometry.model import Boundary, BoundaryKind, Region, RegionKind, SceneGeometry
from sph.config import SolverConfig
from sph.run import RunOptions, simulate

H = 0.05  # channel height [m]
N_ROWS = 25  # fluid rows across the channel: dp = H / 25
DP = H / N_ROWS
LENGTH = 10 * DP  # the period (>= 3 kernel supports)
NU = 1.0e-3  # kinematic viscosity [m^2/s]: diffusion time H^2/nu = 2.5 s
U_SCALE = 0.01  # u_max (Poiseuille) or plate speed (Couette) [m/s]: Re = U H / nu = 0.5
END_TIME = 1.5  # the slowest transient mode is down to exp(-pi^2 0.6) = 0.3 %
TOLERANCE = 0.02


def poiseuille(z, t, force):
    u = force / (2 * NU) * z * (H - z)
    for n in range(50):
        k = 2 * n + 1
        u -= (4 * force * H**2 / (NU * math.pi**3 * k**3) * np.sin(k * math.pi * z / H)
              * math.exp(-(k**2) * math.pi**2 * NU * t / H**2))
    return u


def couette(z, t, speed):
    u = speed * z / H
    for n in range(1, 200):
        u += (2 * speed * (-1) ** n / (n * math.pi) * np.sin(n * math.pi * z / H)
              * math.exp(-(n**2) * math.pi**2 * NU * t / H**2))
    return u


def _rect(x0, z0, x1, z1):
    return np.array([[x0, z0], [x1, z0], [x1, z1], [x0, z1]], float)


def channel(moving_top: bool) -> SceneGeometry:
    """Periodic channel: water [0, L] x [0, H]; a fixed bed; the top a fixed wall or a
    plate (SOLID region three rows thick) moving at U_SCALE along x."""
    regions = [Region("water", RegionKind.WATER, _rect(0, 0, LENGTH, H))]
    boundaries = [Boundary("bed", BoundaryKind.WALL, np.array([[0, 0], [LENGTH, 0]], float))]
    top = H
    if moving_top:
        top = H + 3 * DP
        regions.append(Region("plate", RegionKind.SOLID, _rect(0, H, LENGTH, top),
                              velocity=(U_SCALE, 0.0)))
    else:
        boundaries.append(Boundary("top", BoundaryKind.WALL, np.array([[LENGTH, H], [0, H]], float)))
    return SceneGeometry(scene="channel", dim=2, regions=tuple(regions), boundaries=tuple(boundaries),
                         probes=(), domain_polygon=_rect(0, 0, LENGTH, top), bbox=(0, 0, LENGTH, top))


def run_channel(tmp_path, *, moving_top: bool, wall: str):
    force = 0.0 if moving_top else 8 * NU * U_SCALE / H**2
    config = SolverConfig(dp=DP, c0=10 * U_SCALE * 10, gravity=0.0, viscosity="laminar", nu=NU,
                          wall=wall, periodic_x=LENGTH, body_force_x=force,
                          density_diffusion="none")
    out = tmp_path / f"{'couette' if moving_top else 'poiseuille'}-{wall}"
    result = simulate(channel(moving_top), config,
                      RunOptions(end_time=END_TIME, out_dir=out, output_interval=END_TIME / 5,
                                 frame_every=0, progress=False))
    assert result.stable, result.cause
    import pyvista as pv

    frame = sorted((out / "vtk").glob("particles_*.vtp"))[-1]
    cloud = pv.read(frame)
    fluid = np.asarray(cloud.point_data["kind"]) == 0
    z = np.asarray(cloud.points)[fluid, 2]
    u = np.asarray(cloud.point_data["velocity"])[fluid, 0]
    rows = np.round(z / DP - 0.5).astype(int)
    zr = (np.arange(N_ROWS) + 0.5) * DP
    u_rows = np.array([u[rows == k].mean() for k in range(N_ROWS)])
    exact = couette(zr, result.t_end, U_SCALE) if moving_top else poiseuille(zr, result.t_end, force)
    return float(np.max(np.abs(u_rows - exact)) / U_SCALE), result


DBC_SLIPS = pytest.mark.xfail(strict=True, reason=(
    "plain DBC walls carry zero velocity in every layer, so the no-slip plane is not at "
    "the wall surface: measured profile errors 11.4 % (Poiseuille) and 2.1 % (Couette)"))


@pytest.mark.slow
@pytest.mark.parametrize("wall", ["adami", pytest.param("dbc", marks=DBC_SLIPS)])
@pytest.mark.parametrize("flow", ["poiseuille", "couette"])
def test_channel_profile_matches_analytic(tmp_path, flow, wall):
    err, result = run_channel(tmp_path, moving_top=flow == "couette", wall=wall)
    print(f"{flow} {wall}: max profile error {err:.4f} of U ({result.n_steps} steps, "
          f"{result.wall_time_s:.1f} s)")
    assert err <= TOLERANCE, f"{flow} with {wall} walls: profile error {err:.3%} > {TOLERANCE:.0%}"
