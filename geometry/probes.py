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
class PressureSensor:
    """Pressure at a point on a wall [Pa]."""

    name: str
    x: float
    z: float


Probe = DepthGauge | DepthProfile | FlowSection | PressureSensor
