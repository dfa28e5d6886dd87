"""SPH performance benchmark (issue 2, section 7): writes JSON, asserts nothing.

    python -m benchmarks.perf --out results/perf [--quick]

1. ``scaling``: the dry dam break at about 10k, 40k and 160k particles, a fixed number
   of steps each (after a warm-up that compiles), timed around `StepPlan.advance` only.
   Reports particles, steps, force evaluations per step, wall and CPU seconds, cost per
   particle-step, peak memory (each size in its own process: ru_maxrss) and the state
   arrays' bytes per particle; the memory slope between the smallest and largest run is
   the per-particle cost (the interpreter, numba and LLVM are the intercept).
2. ``dualsphysics``: the DualSPHysics 2D dam-break example (1 m x 2 m column in a
   4 m x 3 m tank; Wendland, h = sqrt(2) dp, alpha = 0.02, Fourtakas delta = 0.1, DBC,
   Verlet with an Euler step every 40, CFL 0.2, c0 = 20 sqrt(g 2 m); 0.5 s) at
   dp = 0.02, 0.015, 0.01 through the ordinary `spillbench run` path, against
   DualSPHysics 5.4 CPU on this 2-core machine: 17.3 s, 42.7 s, 142.2 s. Each dp runs
   * ``cold``: float64 into an empty JIT cache (sph.jit), so its wall time includes
     compiling the step for this dp's constants;
   * ``warm``: float64 again, the step loaded from that cache -- what every later run of
     the case costs;
   * ``cold-active`` and ``warm-active``: the same two with OMP_WAIT_POLICY=ACTIVE: the
     OpenMP worker spins between the step's threaded loops instead of sleeping (right
     for a machine to oneself, wrong beside another run: sph/__init__.py), and the light
     passes run threaded too (sph.config.LIGHT_PARALLEL: a step of its own, compiled
     cold first);
   * ``float32``: in float32 (a step of its own types: compiled, so compare its solver
     time, wall minus compilation).

Every case runs in a fresh subprocess so its peak memory is its own.
"""
from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

DUALSPHYSICS_S = {0.02: 17.3, 0.015: 42.7, 0.01: 142.2}
SCALING_SIZES = {"10k": 140, "40k": 280, "160k": 560}  # column height / dp: 9.8k, 39k, 157k fluid particles


def _scaling_case(cells: int, steps: int) -> dict:
    """One size of the scaling study (runs in its own process)."""
    import numba
    import numpy as np

    from benchmarks.scenes import get_scene, resolve
    from benchmarks.scenes.sph_options import SPH_PARAMS, spec_config
    from geometry.particles import sample_particles
    from sph.initial import hydrostatic_initial_density
    from sph.neighbours import make_grid
    from sph.particles import allocate_state
    from sph.run import WALL_LAYERS, _bodies
    from sph.step import ARRAY_ARGS, dynamic_chunks, make_step

    scene = get_scene("dam-break")
    spec = resolve(scene, solver="sph", solver_params=SPH_PARAMS, preset="martin-moyce", sets={},
                   resolution="ci", dp=None, end_time=None)
    p = spec.params
    dp = p["column_height"] / cells
    config = spec_config(spec, dp)
    geometry = scene.build_geometry(p, None)
    parts = sample_particles(geometry, dp, n_layers=WALL_LAYERS)
    margin = (WALL_LAYERS + 1) * dp + config.support
    x0, z0, x1, z1 = geometry.bbox
    grid = make_grid(2, (x0 - margin, z0 - margin), (x1 + margin, z1 + margin), config.support, 0.0)
    rho = hydrostatic_initial_density(config, parts.pos, parts.kind)
    state = allocate_state(config, grid, parts.pos, parts.kind, parts.body, rho)
    plan = make_step(config, grid)
    args = [state[k] for k in ARRAY_ARGS]
    bodies = _bodies(geometry)
    n = state.n
    with dynamic_chunks():  # as sph.run.simulate steps
        tc = time.perf_counter()
        t, s, n, status, _ = plan.advance(0.0, 1.0, 5, 0.0, 0, n, *args, *bodies)  # compile + warm up
        compile_s = time.perf_counter() - tc
        w0, c0 = time.perf_counter(), time.process_time()
        t, s, n, status, _ = plan.advance(t, 1.0, steps, 0.0, 5, n, *args, *bodies)
        wall, cpu = time.perf_counter() - w0, time.process_time() - c0
    peak_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    return {"particles": int(state.n), "fluid": int(np.sum(parts.kind == 0)), "dp": dp, "steps": int(s),
            "force_evaluations_per_step": 2 if config.integrator.value == "symplectic" else 1,
            "wall_s": wall, "cpu_s": cpu, "compile_s": compile_s,
            "particle_steps_per_s": state.n * s / wall, "ns_per_particle_step": 1e9 * wall / (state.n * s),
            "peak_memory_mb": peak_kb / 1024.0, "state_bytes_per_particle": state.nbytes / state.n,
            "threads": numba.get_num_threads(), "numba": numba.__version__, "status": int(status)}


def _in_subprocess(args: list[str]) -> dict:
    r = subprocess.run([sys.executable, "-m", "benchmarks.perf", *args], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"benchmark case {args} failed:\n{r.stderr[-2000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


#: The DualSPHysics-example variants of each dp: (label, float32, environment).
_PASSIVE, _ACTIVE = {"OMP_WAIT_POLICY": "PASSIVE"}, {"OMP_WAIT_POLICY": "ACTIVE"}  # whatever the caller's
DSPH_VARIANTS = (
    ("cold", False, _PASSIVE),
    ("warm", False, _PASSIVE),
    ("cold-active", False, _ACTIVE),
    ("warm-active", False, _ACTIVE),
    ("float32", True, _PASSIVE),
)


def _dualsphysics_case(dp: float, out: Path, float32: bool = False, env: dict | None = None) -> dict:
    cmd = [sys.executable, "-m", "benchmarks.cli", "run", "dam-break", "--preset", "dualsphysics",
           "--dp", str(dp), "--set", "integrator=verlet", "--set", "alpha=0.02", "--set", "cfl=0.2",
           "--set", "density_diffusion=fourtakas", "--set", "delta=0.1", "--set", "c0_coefficient=10",
           "--set", f"float32={str(float32).lower()}", "--end-time", "0.5", "--quiet", "--out", str(out)]
    w0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, **(env or {})))
    process_s = time.perf_counter() - w0
    if r.returncode not in (0, 3):
        raise RuntimeError(f"dualsphysics case dp={dp} failed:\n{r.stderr[-2000:]}")
    s = json.loads((out / "summary.json").read_text())
    solver_s = s["wall_time_s"] - s["compile_time_s"]
    ref = DUALSPHYSICS_S[dp]
    front = s["metrics"].get("front_at_0.5s", {})
    return {"dp": dp, "float": "float32" if float32 else "float64", "particles": s["n_particles"], "steps": s["n_steps"], "c0": s["c0"],
            "wall_s": s["wall_time_s"], "compile_s": s["compile_time_s"], "solver_s": solver_s,
            "process_s": process_s, "cpu_s": s["cpu_time_s"], "peak_memory_mb": s["peak_memory_mb"],
            "particle_steps_per_s": s["particle_steps_per_s"], "dualsphysics_s": ref,
            "ratio_wall_to_dualsphysics": s["wall_time_s"] / ref,
            "ratio_solver_to_dualsphysics": solver_s / ref,
            "front_at_0.5s_m": front.get("value"), "front_error_vs_dualsphysics": front.get("error"),
            "stable": s["stable"]}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m benchmarks.perf")
    ap.add_argument("--out", default="results/perf")
    ap.add_argument("--quick", action="store_true", help="smaller sizes (a smoke test of the benchmark)")
    ap.add_argument("--scaling-case", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--steps", type=int, default=200)
    a = ap.parse_args(argv)
    if a.scaling_case:
        print(json.dumps(_scaling_case(a.scaling_case, a.steps)))
        return 0
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    sizes = {"2k": 30, "8k": 60} if a.quick else SCALING_SIZES
    scaling = {}
    for label, cells in sizes.items():
        scaling[label] = _in_subprocess(["--scaling-case", str(cells), "--steps", str(a.steps)])
        print(f"scaling {label}: {json.dumps(scaling[label])}", file=sys.stderr)
    rows = list(scaling.values())
    small, big = rows[0], rows[-1]
    summary = {
        "cost_per_particle_step_ratio_largest_to_smallest": big["ns_per_particle_step"] / small["ns_per_particle_step"],
        "memory_slope_bytes_per_particle": (big["peak_memory_mb"] - small["peak_memory_mb"]) * 2**20
        / (big["particles"] - small["particles"]),
    }
    dsph = []
    if not a.quick:
        with tempfile.TemporaryDirectory(prefix="jit-cache-") as cache:  # starts empty: "cold" compiles
            for dp in DUALSPHYSICS_S:
                for label, float32, env in DSPH_VARIANTS:
                    env = dict(env, NUMBA_CACHE_DIR=cache, SPILLBENCH_JIT_CACHE="1")
                    row = _dualsphysics_case(dp, out / f"dualsphysics_dp{dp}_{label}", float32, env)
                    dsph.append({"variant": label, **row})
                    print(f"dualsphysics dp={dp} {label}: {json.dumps(dsph[-1])}", file=sys.stderr)
    result = {"machine": {"cpu_count": os.cpu_count(), "numba_threads": rows[0]["threads"],
                          "numba": rows[0]["numba"], "float": "float64"},
              "scaling": scaling, "scaling_summary": summary, "dualsphysics": dsph}
    path = out / "sph_perf.json"
    tmp = path.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(result, indent=2) + "\n")
    os.replace(tmp, path)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
