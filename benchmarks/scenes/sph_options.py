"""SPH solver parameters a scene run accepts through ``--set`` (beside the scene's own),
and their translation into `sph.config.SolverConfig`.

The speed of sound is c0 = c0_coefficient * U with the scene's reference velocity U
(the largest velocity the flow is expected to reach: sqrt(g H) for water at rest,
2 sqrt(g H) for a dam break, Ritter's front speed), unless ``c0`` is given. The default
coefficient 10 keeps the Mach number near 0.1, so density varies by about 1 %
(Monaghan 1994; thesis eq. 3.31).

``diffusion_number`` N > 0 bounds the density diffusion's diffusivity kappa = delta h c0
(sph.continuity) by the scene's through-flow per unit width q (`Scene.reference_discharge`):
delta = min(delta, N q / (h c0)). kappa / q is the ratio of a jet's transit time over its
own depth d (d / U, q = U d) to the time the diffusion takes to even out the jet's
pressure across that depth (d^2 / kappa). A conservative diffusion (Molteni's, Fourtakas's
and Antuono's alike) has no flux through a free surface, so where the pressure across a
thin jet is not linear in depth (zero at both of its faces over a spillway crest or
under a gate, positive inside) it raises the faces' pressure toward the inside's: at
kappa / q ~ 0.5 (delta = 0.1 at 3 particles across the Vattenfall toe depth) the crest
passed 6.7 % under the WES rating, at N = 0.14 / 0.09 / 0.05 (delta 0.03 / 0.02 / 0.01)
5.7 / 3.6 / 2.8-3.4 % under it, with the first fluid row as far off the crest at each
(2026-12-24, docs/jump-and-chute.md). The jump and the chute take N = 0.1 by default;
0 leaves delta as given (the dam breaks, which have no through-flow).

``width3d`` > 0 runs the scene in 3D: its x-z section extruded over that width (a whole
number of dp) between two side walls of the scene's wall layers (sph.run).
"""
from __future__ import annotations

import math

from benchmarks.scenes.params import Param, SceneError
from sph.config import (ConfigError, DensityDiffusion, Integrator, Kernel, SolverConfig,
                        Viscosity, Wall, WallFunction, WallPressure, wall_function_lacks)


def _values(enum) -> tuple[str, ...]:
    return tuple(e.value for e in enum)


SPH_PARAMS: tuple[Param, ...] = (
    Param("kernel", str, Kernel.WENDLAND_C2.value, doc="smoothing kernel", choices=_values(Kernel)),
    Param("h_factor", float, math.sqrt(2.0), doc="h / dp", lo=1.0, hi=3.0),
    Param("c0_coefficient", float, 10.0, doc="c0 = coefficient * the scene's reference velocity",
          lo=1.0, hi=1000.0),
    Param("c0", float, 0.0, "m/s", "speed of sound; 0: from c0_coefficient", lo=0.0, hi=1.0e4),
    Param("viscosity", str, Viscosity.ARTIFICIAL.value, doc="viscous term", choices=_values(Viscosity)),
    Param("alpha", float, 0.01, doc="artificial viscosity coefficient (thesis 3.24)", lo=0.0, hi=1.0),
    Param("nu", float, 1.0e-6, "m2/s", "kinematic viscosity (laminar_sps)", lo=0.0, hi=1.0),
    Param("density_diffusion", str, DensityDiffusion.FOURTAKAS.value, doc="density diffusion term",
          choices=_values(DensityDiffusion)),
    Param("delta", float, 0.1, doc="density diffusion coefficient", lo=0.0, hi=1.0),
    Param("diffusion_number", float, 0.0, doc="> 0: delta at most this times q / (h c0), q the "
          "scene's through-flow per unit width (the diffusion's diffusivity against the jet's "
          "transport); 0: delta as given", lo=0.0, hi=10.0),
    Param("shepard_every", int, 0, "steps", "Shepard density filter period; 0: off", lo=0, hi=10000),
    Param("xsph_eps", float, 0.0, doc="XSPH coefficient (thesis 3.34); 0: off", lo=0.0, hi=1.0),
    Param("integrator", str, Integrator.SYMPLECTIC.value, doc="time integration", choices=_values(Integrator)),
    Param("verlet_euler_every", int, 40, "steps", "Verlet: an Euler step every N steps", lo=1, hi=10000),
    Param("cfl", float, 0.2, doc="Courant coefficient Ct (thesis 3.42)", lo=0.0, hi=1.0, lo_open=True),
    Param("wall", str, Wall.DBC.value, doc="wall condition", choices=_values(Wall)),
    Param("no_slip", bool, True, doc="Adami walls: no-slip (the wall's extrapolated velocity in the "
          "viscous terms) or free slip (false)"),
    Param("wall_pressure", str, WallPressure.HYDROSTATIC.value, doc="Adami walls: the pressure "
          "gradient that carries the fluid's pressure to a wall particle: gravity alone (Adami "
          "et al. 2012 eq. 27 for a fixed wall) or each fluid neighbour's own acceleration (the "
          "curvature term of flow along a curved wall; sph.walls)", choices=_values(WallPressure)),
    Param("wall_function", str, WallFunction.NONE.value, doc="the walls' shear stress: none (the "
          "laminar term's no-slip), smooth (Reichardt's law of a smooth wall at the first "
          "particles: the turbulent boundary layer the resolution cannot hold; Adami no-slip "
          "walls and a laminar viscosity only; sph.wall_function) or auto (smooth where those "
          "hold, none otherwise)", choices=("auto",) + _values(WallFunction)),
    Param("float32", bool, False, doc="single-precision particle arrays"),
    Param("outlet_sponge", float, 3.0, doc="absorbing layer ahead of a held-level outlet, its "
          "length in held depths (sph.open_boundaries); 0: none", lo=0.0, hi=20.0),
    Param("width3d", float, 0.0, "m", "3D: the scene's section extruded over this width between "
          "two side walls (rounded to a whole number of dp, at least 2); 0: 2D", lo=0.0, hi=100.0),
    Param("side_wall_reach", float, 0.0, "m", "3D: side walls only within this distance of the "
          "section's initial water and walls; 0: under the whole domain", lo=0.0, hi=100.0),
    # run-time stop limits (sph.run.RunOptions), not part of the compiled step
    Param("stop_density_deviation", float, 0.1, doc="stop as unstable when max |rho/rho0 - 1| "
          "of the fluid exceeds this at an output", lo=0.0, hi=1.0, lo_open=True),
    Param("stop_energy_growth", float, 0.1, doc="stop as unstable when the mechanical energy "
          "grew by this times M0 g H", lo=0.0, hi=100.0, lo_open=True),
    Param("remove_through_wall", float, 1.0, doc="fluid found deeper than this many dp behind a "
          "wall at an output leaves the flow, counted (monitors.removed_through_wall) and its "
          "mass booked as lost; 0: kept", lo=0.0, hi=100.0),
)


def resolved_delta(options: dict, *, dp: float, c0: float,
                   reference_discharge: float | None) -> float:
    """delta, bounded by ``diffusion_number`` q / (h c0) when that is > 0 (module docstring);
    SceneError when it is asked for in a scene without a through-flow."""
    number = options.get("diffusion_number", 0.0)
    if not number:
        return options["delta"]
    if not reference_discharge or not math.isfinite(reference_discharge) or reference_discharge <= 0:
        raise SceneError(f"diffusion_number={number!r} is not allowed for this scene: 0 (it has no "
                         "through-flow q to bound the density diffusion by)")
    return min(options["delta"], number * reference_discharge / (options["h_factor"] * dp * c0))


def resolved_wall_function(options: dict) -> str:
    """``wall_function``, with auto resolved: smooth with Adami no-slip walls and a laminar
    viscosity (what the law of the wall replaces), none otherwise (DBC, free slip, the
    artificial viscosity)."""
    value = options.get("wall_function", WallFunction.NONE.value)
    if value != "auto":
        return value
    lacks = wall_function_lacks(options["wall"], options["no_slip"], options["viscosity"], options["nu"])
    return WallFunction.NONE.value if lacks else WallFunction.SMOOTH.value


def diffusion_number(config: SolverConfig, reference_discharge: float | None) -> float | None:
    """kappa / q = delta h c0 / q of a resolved configuration (None without a through-flow)."""
    if not reference_discharge:
        return None
    return config.delta * config.h * config.c0 / reference_discharge


def spec_config(spec, dp: float | None = None) -> SolverConfig:
    """`sph_config` of a resolved run (a `RunSpec`), at its dp unless `dp` is given."""
    p = spec.params
    return sph_config(spec.solver_options, dp=spec.dp if dp is None else dp,
                      reference_velocity=spec.scene.reference_velocity(p),
                      reference_discharge=spec.scene.reference_discharge(p))


def sph_config(options: dict, *, dp: float, reference_velocity: float, gravity: float = 9.81,
               periodic_x: float = 0.0, reference_discharge: float | None = None) -> SolverConfig:
    """SolverConfig from resolved SPH options; SceneError if the combination is invalid.
    reference_discharge: the scene's through-flow per unit width [m2/s] (None: none)."""
    c0 = options["c0"] or options["c0_coefficient"] * reference_velocity
    kwargs = {k: options[k] for k in (
        "kernel", "h_factor", "viscosity", "alpha", "nu", "density_diffusion",
        "shepard_every", "xsph_eps", "integrator", "verlet_euler_every", "cfl", "wall", "no_slip",
        "wall_pressure", "wall_function", "float32", "outlet_sponge")}
    kwargs["wall_function"] = resolved_wall_function(options)
    kwargs["delta"] = resolved_delta(options, dp=dp, c0=c0, reference_discharge=reference_discharge)
    dim, width = 2, 0.0
    if options.get("width3d", 0.0) > 0.0:
        ny = int(round(options["width3d"] / dp))
        if ny < 2:
            raise SceneError(f"width3d={options['width3d']!r} is not allowed: at least 2 particle "
                             f"spacings (2 dp = {2 * dp:.4g} m), or 0 for 2D")
        dim, width = 3, ny * dp
    try:
        return SolverConfig(dim=dim, dp=dp, c0=c0, gravity=gravity, periodic_x=periodic_x,
                            width=width, **kwargs)
    except ConfigError as err:
        raise SceneError(str(err)) from None
