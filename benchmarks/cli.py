"""The `spillbench` command line: one entry for make, CI and users.

    spillbench run SCENE --solver sph --resolution ci [--preset P] [--dp DP]
                   [--set KEY=VALUE ...] [--end-time T] --out DIR
                   [--checkpoint-interval SECONDS] [--resume]
    spillbench scenes [--json]
    spillbench matrix NAME --out DIR [--only-missing]

Bad input (unknown scene, unknown --set key, a non-number, dp <= 0, a column taller
than its tank, an end time <= 0, an unwritable folder, ...) gives a one-line error on
stderr and exit code 2, before anything is compiled or meshed.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from benchmarks.scenes import RESOLUTIONS, SCENES, SceneError, get_scene, parse_sets, resolve
from sph.checkpoint import CheckpointError

EXIT_BAD_INPUT = 2
EXIT_UNSTABLE = 3


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2 (argparse prints usage over several)
        print(f"spillbench: error: {message}", file=sys.stderr)
        raise SystemExit(EXIT_BAD_INPUT)


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="spillbench", description="SPH vs OpenFOAM benchmark suite for spillway flows")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    r = sub.add_parser("run", help="run one scene with one solver")
    r.add_argument("scene")
    r.add_argument("--solver", default="sph")
    r.add_argument("--preset", default=None)
    r.add_argument("--resolution", default="ci", help="one of " + ", ".join(RESOLUTIONS))
    r.add_argument("--dp", default=None, help="particle spacing [m]; overrides --resolution")
    r.add_argument("--set", dest="sets", action="append", default=[], metavar="KEY=VALUE")
    r.add_argument("--end-time", default=None)
    r.add_argument("--out", required=True)
    r.add_argument("--quiet", action="store_true", help="no progress output")
    r.add_argument("--resume", action="store_true", help="SPH: continue from the checkpoint in --out")
    r.add_argument("--checkpoint-interval", default=None, metavar="SECONDS",
                   help="SPH: wall-clock seconds between checkpoints (default 60; 0: none)")
    s = sub.add_parser("scenes", help="list scenes, parameters, units, defaults, ranges")
    s.add_argument("--json", action="store_true")
    m = sub.add_parser("matrix", help="run a benchmark matrix (benchmarks/matrices/NAME.toml)")
    m.add_argument("name")
    m.add_argument("--out", required=True)
    m.add_argument("--only-missing", action="store_true")
    m.add_argument("--quiet", action="store_true")
    return p


def _number(field: str, raw):
    if raw is None:
        return None
    try:
        return float(raw)
    except ValueError:
        raise SceneError(f"{field}={raw!r} is not allowed: a number") from None


def _cmd_run(a) -> int:
    from benchmarks.preflight import preflight  # noqa: PLC0415
    from benchmarks.run import check_writable, run, solver_params  # noqa: PLC0415

    scene = get_scene(a.scene)
    spec = resolve(scene, solver=a.solver, solver_params=solver_params(a.solver), preset=a.preset,
                   sets=parse_sets(a.sets), resolution=a.resolution, dp=_number("--dp", a.dp),
                   end_time=_number("--end-time", a.end_time))
    config = None
    if spec.solver == "sph":  # all SPH values checked before numba is touched
        from benchmarks.scenes.sph_options import spec_config  # noqa: PLC0415

        config = spec_config(spec)
    out = check_writable(Path(a.out))
    interval = preflight(spec, config, out, resume=a.resume, interval=a.checkpoint_interval)
    record = run(spec, out, progress=not a.quiet, resume=a.resume, checkpoint_interval=interval)
    _print_result(record, out)
    return 0 if record["stable"] else EXIT_UNSTABLE


def _print_result(record: dict, out: Path) -> None:
    status = "stable" if record["stable"] else f"UNSTABLE: {record.get('cause')}"
    count = record.get("n_particles", record.get("n_cells"))
    print(f"{record['scene']}/{record['preset']} {record['solver']} {record['resolution']}: {status}; "
          f"{count} {'particles' if 'n_particles' in record else 'cells'}, {record.get('n_steps')} steps, "
          f"{record['wall_time_s']:.1f} s wall -> {out / 'summary.json'}")
    for name, m in record.get("metrics", {}).items():
        print(f"  {name}: {_metric_line(m)}")


def _metric_line(m: dict) -> str:
    """One metric for the terminal; a value, reference or error that could not be measured
    (NaN in the run, null in summary.json) prints as 'not measured' instead of failing."""
    def num(v, spec: str) -> str:
        return "not measured" if v is None else format(v, spec)

    verdict = "" if m["passed"] is None else (" pass" if m["passed"] else " FAIL")
    ref = "" if m["reference"] is None else f" (reference {num(m['reference'], '.4g')})"
    tol = "" if m["tolerance"] is None else f" error {num(m['error'], '+.4g')} / tolerance {m['tolerance']:.3g}"
    return f"{num(m['value'], '.4g')} {m['unit']}{ref}{tol}{verdict}"


def _cmd_scenes(a) -> int:
    from benchmarks.scenes.sph_options import SPH_PARAMS  # noqa: PLC0415

    data = {"scenes": [s.describe() for s in SCENES.values()],
            "solvers": {"sph": [p.describe() for p in SPH_PARAMS]}}
    if a.json:
        print(json.dumps(data, indent=2))
        return 0
    for s in data["scenes"]:
        print(f"{s['name']}: {s['description']}")
        print(f"  presets: {', '.join(s['presets'])} (default {s['default_preset']})")
        for p in s["parameters"]:
            print(f"  {p['name']:<18} default {p['default']!s:<22} {p['allowed']}  {p['doc']}")
    print("sph solver (--set):")
    for p in data["solvers"]["sph"]:
        print(f"  {p['name']:<18} default {p['default']!s:<22} {p['allowed']}  {p['doc']}")
    return 0


def _cmd_matrix(a) -> int:
    from benchmarks.matrix import run_matrix  # noqa: PLC0415
    from benchmarks.run import check_writable  # noqa: PLC0415

    out = check_writable(Path(a.out))
    results = run_matrix(a.name, out, progress=not a.quiet, only_missing=a.only_missing)
    total = sum(r.get("wall_time_s", 0.0) for r in results)
    print(f"matrix {a.name}: {len(results)} runs, {total:.1f} s wall -> {out / 'matrix.md'}")
    return 0 if all(r["stable"] for r in results) else EXIT_UNSTABLE


def main(argv: list[str] | None = None) -> int:
    a = _parser().parse_args(argv)
    try:
        return {"run": _cmd_run, "scenes": _cmd_scenes, "matrix": _cmd_matrix}[a.command](a)
    except SceneError as err:
        print(f"spillbench: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except CheckpointError as err:  # found only once the particles exist (preflight checks the rest)
        print(f"spillbench: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except NotImplementedError as err:  # a scene feature a solver does not have yet
        print(f"spillbench: error: not available: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
