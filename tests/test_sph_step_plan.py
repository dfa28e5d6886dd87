"""The step is built from the configuration's needs (sph/step.py, sph/particles.py).

Issue requirement: "the step of a scene without SPS allocates no SPS stress arrays and its
compiled code has no SPS loop"; likewise XSPH and Shepard are absent when off.

Two plans are compiled once per module (numba compilation dominates the runtime) on a
small hydrostatic tank wired as `sph.run.simulate` does:

* ``plain``: artificial viscosity, no XSPH, no Shepard filter;
* ``full``:  laminar + SPS viscosity, XSPH (eps = 0.5), Shepard every 2 steps, Antuono's
  density diffusion (its renormalized density gradient),

each advanced 3 steps. ``full`` is the positive control of every absence check on ``plain``.
"""
from __future__ import annotations

import os
import re
import subprocess
import sys

import numpy as np
import pytest

from geometry.dam_break import build_hydrostatic
from geometry.particles import sample_particles
from sph.config import SolverConfig
from sph.density_gradient import make_density_gradient
from sph.filters import make_shepard
from sph.initial import hydrostatic_initial_density
from sph.interactions import make_interactions
from sph.neighbours import make_grid
from sph.particles import allocate_state
from sph.run import _bodies
from sph.sps import SPS_ARRAYS, make_sps_stress
from sph.step import ARRAY_ARGS, OK, make_step

DP = 0.02
C0 = 10.0
N_STEPS = 3
CONFIGS = {
    "plain": dict(viscosity="artificial"),
    "full": dict(viscosity="laminar_sps", xsph_eps=0.5, shepard_every=2,
                 density_diffusion="antuono"),
}


class Case:
    def __init__(self, name, geometry):
        self.name = name
        self.config = SolverConfig(dp=DP, c0=C0, **CONFIGS[name])
        particles = sample_particles(geometry, self.config.dp)
        xmin, zmin, xmax, zmax = geometry.bbox
        self.grid = make_grid(2, (xmin, zmin), (xmax, zmax), self.config.support,
                              self.config.periodic_x)
        rho = hydrostatic_initial_density(self.config, particles.pos, particles.kind)
        self.n0 = particles.n
        self.n_fluid = particles.count(0)
        self.state = allocate_state(self.config, self.grid, particles.pos, particles.kind,
                                    particles.body, rho)
        self.rho_init = rho.copy()
        self.plan = make_step(self.config, self.grid)
        args = [self.state[k] for k in ARRAY_ARGS]
        dt_floor = 1e-4 * self.config.cfl * self.config.h / self.config.c0
        self.result = self.plan.advance(0.0, 1.0, N_STEPS, dt_floor, 0, self.state.n, *args,
                                        *_bodies(geometry))
        llvm = "\n".join(self.plan.advance.inspect_llvm().values())
        self.defined = set(re.findall(r'^define [^@]*@"?([^"(\s]+)', llvm, flags=re.M))
        inter = make_interactions(self.config, self.grid)
        self.interactions_signatures = list(inter.signatures)
        self.interaction_vars = set()
        for sig in inter.signatures:
            self.interaction_vars |= set(inter.overloads[sig].type_annotation.typemap)

    def defines(self, fragment: str) -> bool:
        return any(fragment in name for name in self.defined)

    def inlined(self, fragment: str) -> bool:
        return any(fragment in var for var in self.interaction_vars)


@pytest.fixture(scope="module")
def cases():
    # L = 0.8 m so that the bbox margin (0.1 L = 0.08 m) holds the 3 wall layers (0.06 m)
    geometry = build_hydrostatic(tank_length=0.8, tank_height=0.3, water_depth=0.1)
    with pytest.MonkeyPatch.context() as mp:  # compile here: code loaded from sph.jit's disk cache
        mp.setenv("SPILLBENCH_JIT_CACHE", "0")  # has no IR, type annotations or callee signatures
        return {name: Case(name, geometry) for name in CONFIGS}


def test_allocation_follows_the_configuration(cases):
    plain, full = cases["plain"].state, cases["full"].state
    n = cases["plain"].n0
    for name in SPS_ARRAYS + ("xsph", "rho_filtered", "grad_rho"):
        assert name not in plain.arrays
        assert plain[name].size == 0  # zero-length placeholder passed to the step
    assert full["tau"].shape == (3, n)
    assert full["grad_v"].shape == (4, n)
    assert full["xsph"].shape == (2, n)
    assert full["rho_filtered"].shape == (n,)
    assert full["grad_rho"].shape == (2, n)
    extra = sum(full[k].nbytes for k in ("tau", "grad_v", "xsph", "rho_filtered", "grad_rho"))
    extra += 3 * n * 8  # the reorder scratch carries tau's three rows too
    assert full.nbytes - plain.nbytes == extra


def test_stages_name_only_what_was_asked_for(cases):
    plain, full = cases["plain"].plan.stages, cases["full"].plan.stages
    for s in ("neighbours", "eos", "interactions", "time_step", "bodies", "symplectic"):
        assert s in plain and s in full
    for s in ("sps", "xsph", "shepard", "verlet", "density_gradient", "wall_function"):
        assert s not in plain
    assert "wall_function" not in full  # DBC walls: no law of the wall (sph.config)
    for s in ("sps", "xsph", "shepard", "density_gradient"):
        assert s in full


@pytest.mark.parametrize("name", list(CONFIGS))
def test_hydrostatic_tank_steps_and_stays_at_rest(cases, name):
    case = cases[name]
    t, steps, n, status = case.result[:4]
    assert status == OK
    assert steps == N_STEPS and t > 0.0
    assert n == case.n0  # no particle lost (walls included)
    st = case.state
    for k in ("pos", "vel", "rho", "press", "ace"):
        assert np.all(np.isfinite(st[k][..., :n]))
    fluid = st["kind"][:n] == 0
    assert int(fluid.sum()) == case.n_fluid
    # a tank in hydrostatic balance barely moves in 3 steps (measured: 2e-3 m/s), and its
    # density distribution barely changes (measured: 0.03 kg/m^3; 0.6 with the Shepard pass,
    # which lowers the density next to the free surface)
    assert np.abs(st["vel"][:, :n]).max() < 1e-3 * C0
    drho = np.abs(np.sort(st["rho"][:n]) - np.sort(case.rho_init)).max()
    assert drho < 1e-3 * case.config.rho0
    if name == "full":
        # the SPS stress was really computed (fluid moves a little, walls carry none)
        assert np.all(np.isfinite(st["tau"][:, :n]))
        assert np.all(st["tau"][:, :n][:, ~fluid] == 0.0)


def test_sps_is_neither_compiled_nor_linked_without_sps(cases):
    plain, full = cases["plain"], cases["full"]
    # make_sps_stress is cached on the config: the step would have received this dispatcher
    assert make_sps_stress(plain.config).signatures == []
    assert len(make_sps_stress(full.config).signatures) >= 1
    assert not plain.defines("sps_stress")
    assert full.defines("sps_stress")
    # the SPS pair term (inlined into the gather loop) is pruned away
    assert not plain.inlined("sps_force_pair")
    assert full.inlined("sps_force_pair")


def test_xsph_shepard_and_density_gradient_absent_when_off(cases):
    plain, full = cases["plain"], cases["full"]
    assert make_shepard(plain.config, plain.grid).signatures == []
    assert len(make_shepard(full.config, full.grid).signatures) >= 1
    assert not plain.defines("make_shepard")
    assert full.defines("make_shepard")
    assert not plain.inlined("xsph_pair")
    assert full.inlined("xsph_pair")
    assert make_density_gradient(plain.config, plain.grid).signatures == []
    assert len(make_density_gradient(full.config, full.grid).signatures) >= 1
    assert not plain.defines("make_density_gradient")
    assert full.defines("make_density_gradient")
    # both plans compiled their gather loop exactly once
    assert len(plain.interactions_signatures) == 1
    assert len(full.interactions_signatures) == 1


def test_light_passes_are_threaded_only_when_the_openmp_workers_spin():
    """sph.config.LIGHT_PARALLEL: a sleeping worker's wake-up costs more than a light
    pass, a spinning one's does not (sph/config.py)."""
    probe = "import sph.config as c; print(c.LIGHT_PARALLEL)"
    seen = {}
    for policy in ("", "PASSIVE", "active"):
        env = {k: v for k, v in os.environ.items() if k != "OMP_WAIT_POLICY"}
        if policy:
            env["OMP_WAIT_POLICY"] = policy
        out = subprocess.run([sys.executable, "-c", probe], env=env, capture_output=True, text=True, check=True)
        seen[policy] = out.stdout.strip()
    assert seen == {"": "False", "PASSIVE": "False", "active": "True"}


def test_threaded_light_passes_step_the_same_run_as_serial_ones(tmp_path):
    """Active waiting threads the light passes (each an element-wise loop or an exact
    max): the run must be the passive run, sample for sample."""
    rows = {}
    for policy in ("PASSIVE", "ACTIVE"):
        out = tmp_path / policy
        env = {**os.environ, "OMP_WAIT_POLICY": policy, "NUMBA_NUM_THREADS": "2",
               "SPILLBENCH_JIT_CACHE": "0"}  # both compile: cached code agrees only to round-off
        subprocess.run([sys.executable, "-m", "benchmarks.cli", "run", "dam-break", "--preset", "martin-moyce",
                        "--end-time", "0.1", "--quiet", "--out", str(out)], env=env, check=True,
                       capture_output=True, text=True)
        lines = (out / "probes.csv").read_text().splitlines()
        rows[policy] = [ln for ln in lines if ln and not ln.startswith("#")]
    assert len(rows["PASSIVE"]) > 10
    assert rows["ACTIVE"] == rows["PASSIVE"]
