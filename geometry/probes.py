"""Probe definitions: places in a scene where both solvers report the same series.

A probe is geometry, not physics: each solver evaluates it its own way (SPH by kernel
interpolation, OpenFOAM by sampling alpha.water) and writes the same series format
(`geometry.series`). The metrics that turn series into numbers live in
`benchmarks.metrics`, one implementation for both solvers.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class DepthGauge:
    """Water depth on the vertical line x between z_bed and z_top [m].

    The clear-water depth: the water volume per unit length of the line, OpenFOAM
    int alpha.water dz, SPH int rho_I dz / rho0 with the kernel-interpolated fluid
    density rho_I (sph/probes.py). Spray and entrained air do not count.
    """

    name: str
    x: float
    z_bed: float
    z_top: float


@dataclass(frozen=True)
class DepthProfile:
    """Clear-water depth at n equally spaced stations x0..x1 (a toe line / front tracker):
    the water volume per unit length of each vertical line, OpenFOAM int alpha.water dz,
    SPH int rho_I dz / rho0. Air entrained in a roller or under a jet does not count."""

    name: str
    x0: float
    x1: float
    n: int
    z_bed: float
    z_top: float

    def stations(self) -> list[float]:
        if self.n == 1:
            return [self.x0]
        step = (self.x1 - self.x0) / (self.n - 1)
        return [self.x0 + i * step for i in range(self.n)]


@dataclass(frozen=True)
class FlowSection:
    """Volume flow rate per unit width through the vertical segment x, z0..z1 [m^2/s]."""

    name: str
    x: float
    z0: float
    z1: float


@dataclass(frozen=True)
class VelocityProfile:
    """The horizontal velocity of the water at the n mid-points z0 + (i + 1/2)(z1 - z0)/n
    of the vertical line x (a jump's wall-jet profile, for the decay of its maximum velocity).

    Each solver writes two columns per point i: ``<name>:a:<i>``, the water fraction
    there (OpenFOAM alpha.water of the cell holding the point; SPH the Shepard sum
    sum_j V_j W_ij over the fluid particles, 1 inside the water and about 1/2 at its
    surface), and ``<name>:au:<i>``, the water-weighted velocity (OpenFOAM alpha.water
    U_x; SPH sum_j V_j u_j W_ij). The time-mean velocity of the water at the point is
    then <a u> / <a> in both (`benchmarks.metrics.mean_velocity_profile`), and air
    moving above the water, which VOF carries and SPH has not, does not enter it.
    """

    name: str
    x: float
    z0: float
    z1: float
    n: int

    def points(self) -> list[float]:
        step = (self.z1 - self.z0) / self.n
        return [self.z0 + (i + 0.5) * step for i in range(self.n)]

    def columns(self) -> tuple[list[str], list[str]]:
        """(water fraction columns, water-weighted velocity columns), point by point."""
        return ([f"{self.name}:a:{i}" for i in range(self.n)],
                [f"{self.name}:au:{i}" for i in range(self.n)])


@dataclass(frozen=True)
class PressureSensor:
    """Pressure at a point on a wall [Pa]."""

    name: str
    x: float
    z: float


Probe = DepthGauge | DepthProfile | FlowSection | PressureSensor | VelocityProfile
