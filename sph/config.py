"""Solver configuration: frozen, keyword-only, hashable, validated on construction.

The configuration decides which physics terms exist. `sph.step.make_step` reads it and
builds a step in which every term that is off is neither allocated, compiled nor run.
Because the dataclass is frozen and hashable, builders are cached on it.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass, fields
from enum import Enum

#: numba ``parallel`` of the light O(n) passes: equation of state, integrators, cell
#: assignment and reorder, time-step bound, SPS stress, outlet state, absorbing layer.
#: The neighbour loops (interactions, Adami walls, Shepard filter, probes) always run on
#: threads; the light passes only when the OpenMP workers spin (OMP_WAIT_POLICY=ACTIVE).
#: By default threads wait passively (sph/__init__.py), and on this 2-core VM waking a
#: sleeping worker costs 70-80 us per parallel region -- more than a light pass's whole
#: work at ci size (the equation of state of the ci spillway's 7,626 particles: 6 us on
#: one thread, 81 us on two) -- so about 20 light regions per step cost more than the
#: second thread gave: the ci spillway and jump ran no faster on two threads than on one
#: (2026-12-15: 44.3 vs 46.4 s and 44.9 vs 39.7 s for 0.8 s). Serial, each light pass is
#: a few per cent of a step even at 160k particles. A spinning worker costs no wake-up,
#: and then the threaded light passes pay: the DualSPHysics example at dp 0.02 (6.5k
#: particles, 2 threads, active waiting, step from the JIT cache, alternating runs,
#: 2026-12-15) took 5.71 / 5.26 s threaded against 6.84 / 6.49 s serial.
LIGHT_PARALLEL = os.environ.get("OMP_WAIT_POLICY", "").strip().upper() == "ACTIVE"


class Kernel(Enum):
    """Smoothing kernel (thesis eqs. 3.18-3.19)."""

    WENDLAND_C2 = "wendland_c2"
    CUBIC_SPLINE = "cubic_spline"


class Viscosity(Enum):
    """Viscous term of the momentum equation (thesis 3.3)."""

    ARTIFICIAL = "artificial"  # Monaghan (1992), eqs. 3.24-3.25
    LAMINAR = "laminar"  # Lo & Shao (2002), eq. 3.27, no turbulence model
    LAMINAR_SPS = "laminar_sps"  # Lo & Shao (2002) + Dalrymple & Rogers (2006), 3.27-3.30


class DensityDiffusion(Enum):
    """Diffusive term added to the continuity equation."""

    NONE = "none"
    MOLTENI = "molteni"  # Molteni & Colagrossi (2009)
    FOURTAKAS = "fourtakas"  # Fourtakas et al. (2019): hydrostatic part removed
    ANTUONO = "antuono"  # Antuono et al. (2010): linear part removed (renormalized gradient)


class Integrator(Enum):
    """Time integration (thesis 3.6; DualSPHysics's two schemes)."""

    SYMPLECTIC = "symplectic"  # predictor-corrector, two force evaluations per step
    VERLET = "verlet"  # leapfrog with an Euler step every `verlet_euler_every` steps


class Wall(Enum):
    """Solid wall condition."""

    DBC = "dbc"  # dynamic boundary particles, Crespo et al. (2007)
    ADAMI = "adami"  # generalized wall boundary condition, Adami, Hu & Adams (2012)


class WallPressure(Enum):
    """How Adami walls extrapolate the fluid's pressure to a wall particle (sph.walls)."""

    HYDROSTATIC = "hydrostatic"  # Adami et al. (2012) eq. 27, a fixed wall: (g - a_w) = g
    FLUID_ACCELERATION = "fluid_acceleration"  # each fluid neighbour's own (g - a_f)


class WallFunction(Enum):
    """Shear stress of the walls on the fluid (sph.wall_function)."""

    NONE = "none"  # the laminar term's no-slip (Adami) or DBC's
    SMOOTH = "smooth"  # Reichardt's (1951) law of a smooth wall, Adami walls only


class ConfigError(ValueError):
    """Invalid configuration value: the message names the field, the value, what is allowed."""


#: what a wall function needs (sph.wall_function): the wall's laminar term it replaces
WALL_FUNCTION_NEEDS = ("Adami walls with no-slip", "the laminar viscosity (laminar or laminar_sps)",
                       "nu > 0")


def wall_function_lacks(wall, no_slip: bool, viscosity, nu: float) -> list[str]:
    """The entries of WALL_FUNCTION_NEEDS a run with these settings lacks (enums or their
    values); empty where a wall function applies."""
    ok = (Wall(wall) is Wall.ADAMI and bool(no_slip),
          Viscosity(viscosity) in (Viscosity.LAMINAR, Viscosity.LAMINAR_SPS), nu > 0.0)
    return [what for fits, what in zip(ok, WALL_FUNCTION_NEEDS) if not fits]


def _fail(field: str, value, allowed: str) -> None:
    raise ConfigError(f"{field}={value!r} is not allowed: {allowed}")


@dataclass(frozen=True, kw_only=True)
class SolverConfig:
    """Everything that fixes the compiled step.

    Fields
    ------
    dim: 2 or 3 (2D scenes live in the x-z plane).
    dp: initial particle spacing [m].
    h_factor: smoothing length h = h_factor * dp (DualSPHysics's coefh * sqrt(dim)).
    c0: speed of sound at rest [m/s] (resolved by the scene: given, or
        `c0_coefficient * sqrt(g H)`).
    width: 3D only, the width [m] of the fluid slice between the side walls (y from 0
        to width): depths and flow rates per unit width divide by it; 0 in 2D.
    3D positions are rows (x, y, z); 2D scenes have rows (x, z).
    """

    dim: int = 2
    dp: float
    h_factor: float = math.sqrt(2.0)
    kernel: Kernel = Kernel.WENDLAND_C2
    rho0: float = 1000.0
    c0: float
    gamma: float = 7.0
    gravity: float = 9.81
    viscosity: Viscosity = Viscosity.ARTIFICIAL
    alpha: float = 0.01
    nu: float = 1.0e-6
    sps_cs: float = 0.12
    sps_cl: float = 0.0066
    density_diffusion: DensityDiffusion = DensityDiffusion.FOURTAKAS
    delta: float = 0.1
    shepard_every: int = 0  # 0: off; the thesis used 30-40
    xsph_eps: float = 0.0  # 0: off; the thesis used 0.5
    integrator: Integrator = Integrator.SYMPLECTIC
    verlet_euler_every: int = 40
    cfl: float = 0.2  # Ct of eq. 3.42
    wall: Wall = Wall.DBC
    periodic_x: float = 0.0  # period length in x [m]; 0: not periodic
    body_force_x: float = 0.0  # uniform body force per unit mass along x [m/s^2] (channel flows)
    no_slip: bool = True  # Adami walls: extrapolated wall velocity for no-slip (False: free slip)
    wall_pressure: WallPressure = WallPressure.HYDROSTATIC  # Adami walls (sph.walls)
    wall_function: WallFunction = WallFunction.NONE  # the walls' turbulent shear (sph.wall_function)
    width: float = 0.0  # 3D: the width of the fluid slice [m] (per-unit-width probes)
    open_boundaries: bool = False  # inlet/outlet buffer zones (sph.open_boundaries) are built
    # absorbing layer ahead of every held-level outlet, its length in held depths H (0: none;
    # sph.open_boundaries `absorb`); built only with open_boundaries
    outlet_sponge: float = 0.0
    # vertical flow sections whose particle crossings the step counts (sph.flow_count; 0: none)
    count_sections: int = 0
    float32: bool = False

    def __post_init__(self) -> None:
        enums = {
            "kernel": Kernel,
            "viscosity": Viscosity,
            "density_diffusion": DensityDiffusion,
            "integrator": Integrator,
            "wall": Wall,
            "wall_pressure": WallPressure,
            "wall_function": WallFunction,
        }
        for name, enum in enums.items():
            value = getattr(self, name)
            if not isinstance(value, enum):
                try:
                    object.__setattr__(self, name, enum(value))
                except ValueError:
                    _fail(name, value, "one of " + ", ".join(e.value for e in enum))
        if self.dim not in (2, 3):
            _fail("dim", self.dim, "2 or 3")
        positive = ("dp", "h_factor", "rho0", "c0", "gamma", "cfl")
        for name in positive:
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                _fail(name, value, "a finite number > 0")
        non_negative = ("alpha", "nu", "delta", "xsph_eps", "gravity", "periodic_x", "outlet_sponge")
        if not isinstance(self.body_force_x, (int, float)) or not math.isfinite(self.body_force_x):
            _fail("body_force_x", self.body_force_x, "a finite number")
        for name in non_negative:
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                _fail(name, value, "a finite number >= 0")
        if self.dim == 3 and not (isinstance(self.width, (int, float)) and math.isfinite(self.width)
                                  and self.width > 0.0):
            _fail("width", self.width, "a finite number > 0 in 3D (the slice between the side walls)")
        if self.dim == 2 and self.width != 0.0:
            _fail("width", self.width, "0 in 2D (a 2D run is per unit width)")
        if not 1.0 <= self.h_factor <= 3.0:
            _fail("h_factor", self.h_factor, "1 <= h/dp <= 3")
        if self.cfl > 1.0:
            _fail("cfl", self.cfl, "0 < Ct <= 1")
        if self.xsph_eps > 1.0:
            _fail("xsph_eps", self.xsph_eps, "0 <= eps <= 1")
        if self.delta > 1.0:
            _fail("delta", self.delta, "0 <= delta <= 1")
        if not isinstance(self.shepard_every, int) or self.shepard_every < 0:
            _fail("shepard_every", self.shepard_every, "an integer >= 0 (0 switches it off)")
        if not isinstance(self.count_sections, int) or self.count_sections < 0:
            _fail("count_sections", self.count_sections, "an integer >= 0")
        if self.count_sections and self.integrator is not Integrator.SYMPLECTIC:
            _fail("count_sections", self.count_sections,
                  "0 with the Verlet integrator (counting needs the symplectic start-of-step positions)")
        if not isinstance(self.verlet_euler_every, int) or self.verlet_euler_every < 1:
            _fail("verlet_euler_every", self.verlet_euler_every, "an integer >= 1")
        if self.wall_function is not WallFunction.NONE:
            missing = wall_function_lacks(self.wall, self.no_slip, self.viscosity, self.nu)
            if missing:
                _fail("wall_function", self.wall_function.value, "'none' unless the run has "
                      + ", ".join(WALL_FUNCTION_NEEDS) + f" (this one lacks: {', '.join(missing)})")

    @property
    def h(self) -> float:
        """Smoothing length [m]."""
        return self.h_factor * self.dp

    @property
    def support(self) -> float:
        """Kernel support radius 2h [m] (both kernels have compact support 2h)."""
        return 2.0 * self.h

    @property
    def density_gradient(self) -> bool:
        """The diffusion needs the renormalized density gradient (sph.density_gradient)."""
        return self.density_diffusion is DensityDiffusion.ANTUONO and self.delta > 0.0

    @property
    def tait_b(self) -> float:
        """Tait stiffness B = c0^2 rho0 / gamma [Pa] (thesis eq. 3.31)."""
        return self.c0 * self.c0 * self.rho0 / self.gamma

    @property
    def particle_mass(self) -> float:
        return self.rho0 * self.dp**self.dim

    @property
    def carries_acceleration(self) -> bool:
        """The reorder carries the accelerations (Adami walls that read the fluid's own)."""
        return self.wall is Wall.ADAMI and self.wall_pressure is WallPressure.FLUID_ACCELERATION

    @property
    def wall_shear(self) -> bool:
        """A wall function gives the walls' shear stress (sph.wall_function)."""
        return self.wall_function is not WallFunction.NONE

    @property
    def sps(self) -> bool:
        return self.viscosity is Viscosity.LAMINAR_SPS

    @property
    def laminar(self) -> bool:
        """Physical (laminar) viscosity nu is in the momentum equation."""
        return self.viscosity in (Viscosity.LAMINAR, Viscosity.LAMINAR_SPS)

    def to_dict(self) -> dict:
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            out[f.name] = value.value if isinstance(value, Enum) else value
        return out
