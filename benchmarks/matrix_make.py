"""A matrix as a makefile: each run is a file target (its ``summary.json``), so make
reruns only what is missing or stale and ``make -j2`` runs two at once.

    python -m benchmarks.matrix_make NAME --out DIR     # write DIR/.make/ (see below)
    make -f DIR/.make/runs.mk [-j2] [-k]                 # run what is missing or stale
    python -m benchmarks.matrix_make table NAME --out DIR   # DIR/matrix.md
    python -m benchmarks.matrix_make status NAME --out DIR  # exit 1: a run has no
                                                        # summary; 3: a run is unstable

What "stale" means. A run's summary depends on two stamp files in ``DIR/.make/``:

* ``<id>.spec``: the run fully resolved (scene, preset, every scene and solver
  parameter after defaults and presets, dp, end time, output interval) and the exact
  command line. Editing the matrix entry, or a scene default that changes the resolved
  value, changes it.
* ``src-<solver>.sha256``: a SHA-256 over the contents of the source files whose code
  computes that solver's numbers (`SOURCES`: geometry/, the solver's package, the
  scenes, run, metrics, references and their data, summary, and pyproject.toml, which
  pins numpy, numba, gmsh, ...; for OpenFOAM also the installed OpenFOAM version). The
  file lists each file's own hash, so a diff of two stamps says why a run went stale.
  A run with a boundary control (the jump's tailwater set to place its toe) also
  records the hash of the controller's code (`CONTROL_SOURCES`) in its spec, so a
  changed controller reruns those runs and no other. Not in it: the command-line
  parsing (its output is the resolved spec above), the matrix and report code, tests.

The generator rewrites a stamp only when its content changes, so make's time-stamp
rule becomes a content rule: checking out, touching or re-saving an unchanged file
reruns nothing; a changed number anywhere in a run's inputs reruns exactly the runs it
feeds. ``matrix.md`` depends on every summary and on ``matrix.json`` (the list of runs
and planned runs, which the report reads too).

A run's recipe removes its folder and runs ``spillbench run ... --out DIR/<id>
--quiet`` with its output in ``DIR/.make/<id>.log``. Exit 3 (the run went unstable)
counts as done: the summary is written and says why; any other failure fails the
target and leaves no summary.

``--foam-procs N`` gives every interFoam run that does not set its own ``n_procs`` N
processes (decomposePar + mpirun -np N): with the runs made one at a time (an SPH run
then takes every numba thread) each run has the whole machine -- what `make ci-alone`
measures (the ci runs' wall time on 2 cores, issues 3 and 4). The processes count is
part of each run's resolved spec, so such a matrix belongs in a folder of its own.
"""
from __future__ import annotations

import argparse
import hashlib
import json
import re
import shlex
import sys
from dataclasses import replace
from pathlib import Path

from benchmarks.matrix import Matrix, load, spec_of, write_table
from benchmarks.scenes import SceneError
from benchmarks.summary import read_summary
from geometry.series import atomic_write

ROOT = Path(__file__).resolve().parent.parent
MAKE_DIR = ".make"
_COMMON = ("geometry/**/*.py", "benchmarks/scenes/**/*.py", "benchmarks/run.py",
           "benchmarks/metrics.py", "benchmarks/analytic.py", "benchmarks/references.py",
           "benchmarks/reference/**/*", "benchmarks/summary.py", "pyproject.toml")
SOURCES = {"sph": _COMMON + ("sph/**/*.py",), "openfoam": _COMMON + ("foam_cases/**/*.py",)}
# a run with a boundary control (`Scene.has_control`) also depends on the control's code;
# its hash goes into that run's spec only, so a changed controller reruns just those runs
CONTROL_SOURCES = ("benchmarks/toe_control.py",)
_SAFE_PATH = re.compile(r"^[A-Za-z0-9_./+-]+$")


def source_files(solver: str, root: Path = ROOT) -> list[Path]:
    files = set()
    for pattern in SOURCES[solver]:
        for p in root.glob(pattern):
            if p.is_file() and "__pycache__" not in p.parts and p.suffix != ".pyc":
                files.add(p)
    return sorted(files)


def source_stamp(solver: str, root: Path = ROOT) -> str:
    """The text of ``src-<solver>.sha256``: total hash, then one line per file."""
    lines = []
    for p in source_files(solver, root):
        lines.append(f"{hashlib.sha256(p.read_bytes()).hexdigest()}  {p.relative_to(root).as_posix()}")
    if solver == "openfoam":
        from foam_cases.env import openfoam_version  # noqa: PLC0415

        lines.append(f"openfoam {openfoam_version() or 'not installed'}")
    total = hashlib.sha256("\n".join(lines).encode()).hexdigest()
    return "\n".join([f"total {total}"] + lines) + "\n"


def control_stamp(root: Path = ROOT) -> dict[str, str]:
    """SHA-256 of each of `CONTROL_SOURCES` (what a controlled run's spec records)."""
    return {rel: hashlib.sha256((root / rel).read_bytes()).hexdigest() for rel in CONTROL_SOURCES}


def stamp_diff(old: str, new: str) -> list[str]:
    """The files (or the OpenFOAM version) that differ between two source stamps."""
    def entries(text):
        out = {}
        for line in text.splitlines()[1:]:
            digest, _, name = line.partition("  ") if not line.startswith("openfoam ") else (line, "", "openfoam")
            out[name] = digest
        return out
    a, b = entries(old), entries(new)
    return sorted(k for k in set(a) | set(b) if a.get(k) != b.get(k))


def write_if_changed(path: Path, text: str) -> bool:
    """Write ``text`` atomically unless the file already holds it (keeps its mtime)."""
    try:
        if path.read_text(encoding="utf-8") == text:
            return False
    except OSError:
        pass
    atomic_write(path, lambda fh: fh.write(text))
    return True


def _check_path(path: Path) -> str:
    text = path.as_posix()
    if not _SAFE_PATH.match(text):
        raise SceneError(f"--out={text!r} is not allowed: make needs a path of letters, digits "
                         f"and _ . / + - only (no spaces)")
    return text


def generate(matrix: Matrix, out: Path, *, spillbench: str | None = None,
             python: str | None = None, root: Path = ROOT) -> Path:
    """Write ``out/.make/`` (spec and source stamps, matrix.json, runs.mk); return runs.mk."""
    out = Path(out).resolve()
    _check_path(out)
    mk = out / MAKE_DIR
    mk.mkdir(parents=True, exist_ok=True)
    exe_dir = Path(sys.executable).parent
    spillbench = spillbench or str(exe_dir / "spillbench")
    python = python or sys.executable
    specs = [(r, spec_of(r)) for r in matrix.runs]  # all validated before anything is written
    for solver in sorted({r.solver for r in matrix.runs}):
        path = mk / f"src-{solver}.sha256"
        old = path.read_text(encoding="utf-8") if path.is_file() else None
        new = source_stamp(solver, root)
        if write_if_changed(path, new) and old is not None:
            print(f"{path.name} changed ({', '.join(stamp_diff(old, new))}): the {solver} runs are stale")
    control = None  # read only when a run has a control
    for r, spec in specs:
        body = {"id": r.id, "command": ["spillbench", *r.cli_args()], "spec": spec.record()}
        if spec.scene.has_control(spec.params):
            control = control or control_stamp(root)
            body["control_sources"] = control
        write_if_changed(mk / f"{r.id}.spec", json.dumps(body, indent=2, sort_keys=True, default=str) + "\n")
    listing = {"name": matrix.name, "path": str(matrix.path),
               "runs": [{"id": r.id, "scene": r.scene, "preset": r.preset, "solver": r.solver, "tag": r.tag,
                         "variant": r.case_variant,
                         "resolution": r.resolution, "sets": r.sets, "end_time": r.end_time}
                        for r in matrix.runs],
               "planned": [{"scene": p.scene, "preset": p.preset, "solver": p.solver, "note": p.note}
                           for p in matrix.planned]}
    write_if_changed(mk / "matrix.json", json.dumps(listing, indent=2) + "\n")
    text = makefile_text(matrix, out, spillbench=spillbench, python=python)
    write_if_changed(mk / "runs.mk", text)
    return mk / "runs.mk"


def makefile_text(matrix: Matrix, out: Path, *, spillbench: str, python: str) -> str:
    o = _check_path(out)
    mk = f"{o}/{MAKE_DIR}"
    summaries = [f"{o}/{r.id}/summary.json" for r in matrix.runs]
    lines = [f"# Generated by `python -m benchmarks.matrix_make {matrix.name} --out {o}`; do not edit.",
             f"# Matrix: {matrix.path}. One target per run (its summary.json); see the",
             "# docstring of benchmarks/matrix_make.py for what makes a run stale.",
             f"SPILLBENCH ?= {spillbench}", f"PYTHON ?= {python}",
             ".DELETE_ON_ERROR:", ".PHONY: all runs", "",
             f"all: {o}/matrix.md", "runs: " + " ".join(summaries), ""]
    for r, target in zip(matrix.runs, summaries):
        folder, log = f"{o}/{r.id}", f"{mk}/{r.id}.log"
        cmd = " ".join(shlex.quote(a) for a in r.cli_args()).replace("$", "$$")
        lines += [
            f"{target}: {mk}/{r.id}.spec {mk}/src-{r.solver}.sha256",
            f"\t@echo 'run {r.id} (log: {log})'",
            f"\t@rm -rf {folder}",
            f"\t@$(SPILLBENCH) {cmd} --quiet --out {folder} > {log} 2>&1; rc=$$?; \\",
            "\tsed -n '1p' " + log + " | sed 's/^/  /'; \\",
            "\tif [ $$rc -ne 0 ] && [ $$rc -ne 3 ]; then tail -n 5 " + log
            + f" >&2; echo 'run {r.id} failed (exit '$$rc'), log: {log}' >&2; exit $$rc; fi",
            ""]
    lines += [f"{o}/matrix.md: {' '.join(summaries)} {mk}/matrix.json",
              f"\t@$(PYTHON) -m benchmarks.matrix_make table {shlex.quote(str(matrix.path))} --out {o}", ""]
    return "\n".join(lines)


def with_foam_procs(matrix: Matrix, n_procs: int) -> Matrix:
    """The matrix with ``n_procs = N`` set on every OpenFOAM run that has no n_procs of
    its own (SPH runs and the runs' ids unchanged)."""
    if isinstance(n_procs, bool) or not isinstance(n_procs, int) or n_procs < 1:
        raise SceneError(f"--foam-procs={n_procs!r} is not allowed: an integer >= 1 (interFoam processes)")
    runs = tuple(replace(r, sets={**r.sets, "n_procs": str(n_procs)})
                 if r.solver == "openfoam" and "n_procs" not in r.sets else r for r in matrix.runs)
    return replace(matrix, runs=runs)


def status(matrix: Matrix, out: Path) -> tuple[int, str]:
    """(exit code, one line): 1 if a run has no summary, 3 if a run is unstable, else 0."""
    missing, unstable, total = [], [], 0.0
    for r in matrix.runs:
        if not (Path(out) / r.id / "summary.json").exists():
            missing.append(r.id)
            continue
        s = read_summary(Path(out) / r.id)
        total += float(s.get("wall_time_s") or 0.0)
        if not s.get("stable", False):
            unstable.append(r.id)
    line = (f"matrix {matrix.name}: {len(matrix.runs) - len(missing)}/{len(matrix.runs)} runs have results, "
            f"{total:.1f} s wall in all; planned, not runnable yet: {len(matrix.planned)}")
    if missing:
        return 1, line + "; NO RESULT: " + ", ".join(missing)
    if unstable:
        return 3, line + "; UNSTABLE: " + ", ".join(unstable)
    return 0, line


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    action = argv.pop(0) if argv and argv[0] in ("table", "status") else "generate"
    p = argparse.ArgumentParser(prog="python -m benchmarks.matrix_make")
    p.add_argument("name", help="a matrix name (benchmarks/matrices/NAME.toml) or a .toml path")
    p.add_argument("--out", required=True)
    p.add_argument("--spillbench", default=None, help="the spillbench executable the runs use")
    p.add_argument("--foam-procs", type=int, default=None,
                   help="interFoam processes for every OpenFOAM run without its own n_procs")
    a = p.parse_args(argv)
    try:
        matrix = load(a.name)
        if a.foam_procs is not None:
            matrix = with_foam_procs(matrix, a.foam_procs)
        out = Path(a.out)
        if action == "table":
            print(f"table: {write_table(out, matrix)}")
            return 0
        if action == "status":
            code, line = status(matrix, out)
            print(line, file=sys.stderr if code else sys.stdout)
            return code
        path = generate(matrix, out, spillbench=a.spillbench)
        print(f"matrix {matrix.name}: {len(matrix.runs)} runs, {len(matrix.planned)} planned -> {path}")
        return 0
    except SceneError as err:
        print(f"matrix_make: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
