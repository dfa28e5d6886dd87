"""Run matrices as data: ``benchmarks/matrices/<name>.toml`` lists runs

    [[run]]
    scene = "dam-break"      # a scene name (`spillbench scenes`)
    preset = "martin-moyce"  # optional; the scene's default preset otherwise
    solver = "sph"           # sph | openfoam
    resolution = "ci"        # ci | coarse | medium | fine
    set = { alpha = 0.02 }   # optional --set values
    end_time = 0.5           # optional
    dp = 0.0135              # optional: the spacing [m] instead of the resolution's
    tag = "alpha0.02"        # optional; needed when two runs share scene/preset/solver/resolution
    variant = ""             # optional: the report case the run belongs to (default: its
                             # tag, so a tagged run is a case of its own; "" puts an extra
                             # resolution, e.g. a dp between two named ones, into the
                             # untagged case and its error-against-run-time plot)

and the runs the matrix is meant to hold but that cannot run yet (a scene not built, a
feature a solver lacks), so that tables and the report show them as missing:

    [[planned]]
    scene = "hydraulic-jump"
    solver = "openfoam"      # or solvers = ["sph", "openfoam"]
    preset = "chachereau-5"  # optional
    note = "scene not built yet"

Each run writes ``<out>/<id>/summary.json`` (id = scene-preset-solver-resolution[-tag]).
`benchmarks.matrix_make` turns a matrix into a makefile with one file target per run
(what `make ci` / `make bench` use); `run_matrix` runs them in order in this process
(`spillbench matrix`). Both write ``<out>/matrix.md``, a table of every run's cost and
metrics with pass/fail, and of the planned runs as missing.
"""
from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from benchmarks.scenes import SceneError, fail, get_scene, resolve
from benchmarks.scenes.base import SOLVERS
from benchmarks.summary import read_summary
from geometry.series import atomic_write

MATRIX_DIR = Path(__file__).parent / "matrices"
_ID = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]*$")
_RUN_KEYS = {"scene", "preset", "solver", "resolution", "set", "end_time", "tag", "dp", "variant"}
_PLANNED_KEYS = {"scene", "preset", "solver", "solvers", "note"}


@dataclass(frozen=True)
class MatrixRun:
    id: str
    scene: str
    preset: str | None
    solver: str
    resolution: str
    sets: dict
    end_time: float | None
    dp: float | None = None  # overrides the resolution's spacing [m]
    tag: str = ""  # what tells this run from others of its scene/preset/solver/resolution
    variant: str | None = None  # the report case it belongs to; None: the tag's

    @property
    def case_variant(self) -> str:
        """The variant of its report case: the tag unless `variant` says otherwise."""
        return self.tag if self.variant is None else self.variant

    def cli_args(self) -> list[str]:
        """``spillbench`` arguments of this run, less ``--out``."""
        args = ["run", self.scene, "--preset", str(self.preset), "--solver", self.solver,
                "--resolution", self.resolution]
        for key, value in sorted(self.sets.items()):
            args += ["--set", f"{key}={value}"]
        if self.end_time is not None:
            args += ["--end-time", repr(float(self.end_time))]
        if self.dp is not None:
            args += ["--dp", repr(float(self.dp))]
        return args


@dataclass(frozen=True)
class Planned:
    """A run a matrix is meant to hold but cannot run yet: always shown as missing."""

    scene: str
    preset: str | None
    solver: str
    note: str


@dataclass(frozen=True)
class Matrix:
    name: str
    path: Path
    runs: tuple[MatrixRun, ...]
    planned: tuple[Planned, ...] = field(default=())


def matrix_path(name_or_path: str) -> Path:
    path = Path(name_or_path)
    if not path.suffix:
        path = MATRIX_DIR / f"{name_or_path}.toml"
    if not path.is_file():
        known = ", ".join(sorted(p.stem for p in MATRIX_DIR.glob("*.toml")))
        fail("matrix", name_or_path, f"a matrix name ({known}) or a .toml file")
    return path


def load(name_or_path: str) -> Matrix:
    """Read and check a matrix: every run's scene, preset, solver and resolution."""
    path = matrix_path(name_or_path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as err:
        raise SceneError(f"matrix={str(path)!r} is not allowed: not valid TOML ({err})") from None
    unknown = set(data) - {"run", "planned"}
    if unknown:
        key = sorted(unknown)[0]
        fail(f"{path.name}: {key}", data[key], "[[run]] and [[planned]] tables only")
    runs = data.get("run")
    if not isinstance(runs, list) or not runs:
        fail(f"{path.name}: run", runs, "a non-empty list of [[run]] tables")
    return Matrix(path.stem, path, tuple(_runs(path.name, runs)),
                  tuple(_planned(path.name, data.get("planned", []))))


def load_matrix(name_or_path: str) -> list[MatrixRun]:
    return list(load(name_or_path).runs)


def _runs(fname: str, runs: list) -> list[MatrixRun]:
    out, seen = [], set()
    for i, r in enumerate(runs):
        if not isinstance(r, dict):
            fail(f"{fname}: run[{i}]", r, "a table")
        unknown = set(r) - _RUN_KEYS
        if unknown:
            fail(f"{fname}: run[{i}].{sorted(unknown)[0]}", r[sorted(unknown)[0]],
                 "keys " + ", ".join(sorted(_RUN_KEYS)))
        for key in ("scene", "solver", "resolution"):
            if not isinstance(r.get(key), str):
                fail(f"{fname}: run[{i}].{key}", r.get(key), "a string")
        scene = get_scene(r["scene"])
        preset = r.get("preset", scene.default_preset)
        sets = {str(k): str(v) for k, v in (r.get("set") or {}).items()}
        parts = [scene.name, preset, r["solver"], r["resolution"]] + ([str(r["tag"])] if "tag" in r else [])
        rid = "-".join(parts)
        if not _ID.match(rid):
            fail(f"{fname}: run[{i}]", rid, "an id of letters, digits, '.', '_' and '-' (check the tag)")
        if rid in seen:
            fail(f"{fname}: run[{i}]", rid, "a unique scene/preset/solver/resolution (add a tag)")
        seen.add(rid)
        end_time = r.get("end_time")
        if end_time is not None and (isinstance(end_time, bool) or not isinstance(end_time, (int, float))):
            fail(f"{fname}: run[{i}].end_time", end_time, "a number [s]")
        dp = r.get("dp")
        if dp is not None and (isinstance(dp, bool) or not isinstance(dp, (int, float)) or not dp > 0):
            fail(f"{fname}: run[{i}].dp", dp, "a number > 0 [m] (the particle / cell spacing)")
        variant = r.get("variant")
        if variant is not None and not isinstance(variant, str):
            fail(f"{fname}: run[{i}].variant", variant, "a string (the report case's tag; \"\": the untagged case)")
        out.append(MatrixRun(rid, scene.name, preset, r["solver"], r["resolution"], sets,
                             None if end_time is None else float(end_time),
                             None if dp is None else float(dp), str(r.get("tag", "")), variant))
    return out


def _planned(fname: str, items) -> list[Planned]:
    if not isinstance(items, list):
        fail(f"{fname}: planned", items, "a list of [[planned]] tables")
    out = []
    for i, p in enumerate(items):
        if not isinstance(p, dict):
            fail(f"{fname}: planned[{i}]", p, "a table")
        unknown = set(p) - _PLANNED_KEYS
        if unknown:
            fail(f"{fname}: planned[{i}].{sorted(unknown)[0]}", p[sorted(unknown)[0]],
                 "keys " + ", ".join(sorted(_PLANNED_KEYS)))
        if not isinstance(p.get("scene"), str) or not isinstance(p.get("note"), str) or not p["note"]:
            fail(f"{fname}: planned[{i}]", p, "a scene and a note saying why it cannot run yet")
        solvers = p.get("solvers", [p["solver"]] if "solver" in p else list(SOLVERS))
        for s in solvers:
            if s not in SOLVERS:
                fail(f"{fname}: planned[{i}].solver", s, "one of " + ", ".join(SOLVERS))
        out += [Planned(p["scene"], p.get("preset"), s, p["note"]) for s in solvers]
    return out


def spec_of(run: MatrixRun):
    from benchmarks.run import solver_params  # noqa: PLC0415

    scene = get_scene(run.scene)
    return resolve(scene, solver=run.solver, solver_params=solver_params(run.solver),
                   preset=run.preset, sets=run.sets, resolution=run.resolution, dp=run.dp,
                   end_time=run.end_time)


def run_matrix(name: str, out: Path, *, progress: bool = True, only_missing: bool = False) -> list[dict]:
    from benchmarks.run import run  # noqa: PLC0415

    matrix = load(name)
    specs = [(r, spec_of(r)) for r in matrix.runs]  # every run validated before the first starts
    results = []
    for r, spec in specs:
        folder = Path(out) / r.id
        if only_missing and (folder / "summary.json").exists():
            results.append(read_summary(folder))
            continue
        results.append(run(spec, folder, progress=progress) | {"id": r.id})
    write_table(Path(out), matrix)
    return results


def write_table(out: Path, matrix: Matrix | list[MatrixRun]) -> Path:
    """``out/matrix.md``: each run's cost and metrics (missing when it has no summary),
    then the planned runs, all as missing, and the total wall time of the runs."""
    if not isinstance(matrix, Matrix):
        matrix = Matrix("?", Path("?"), tuple(matrix))
    lines = [f"# matrix {matrix.name}", "",
             "| run | stable | particles/cells | steps | wall [s] | metric | value | reference | error | tolerance | passed |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    total, n_done = 0.0, 0
    for r in matrix.runs:
        folder = out / r.id
        if not (folder / "summary.json").exists():
            lines.append(f"| {r.id} | missing (not run) | | | | | | | | | |")
            continue
        s = read_summary(folder)
        n_done += 1
        total += s.get("wall_time_s", 0.0)
        head = (f"| {r.id} | {s['stable']}{'' if s['stable'] else ': ' + str(s.get('cause'))} | "
                f"{s.get('n_particles', s.get('n_cells'))} | {s.get('n_steps', '')} | {s['wall_time_s']:.1f} |")
        metrics = s.get("metrics") or {"-": {}}
        for k, (name, m) in enumerate(metrics.items()):
            cells = [name] + [fmt_value(m.get(key)) for key in ("value", "reference", "error", "tolerance", "passed")]
            lines.append((head if k == 0 else "| | | | | |") + " " + " | ".join(cells) + " |")
    for p in matrix.planned:
        label = "-".join(x for x in (p.scene, p.preset, p.solver) if x)
        lines.append(f"| {label} | missing: {p.note} | | | | | | | | | |")
    lines.append(f"\n{n_done} of {len(matrix.runs)} runs have results ({len(matrix.planned)} more planned, "
                 f"not runnable yet). Total wall time of the runs: {total:.1f} s\n")
    path = out / "matrix.md"
    atomic_write(path, lambda fh: fh.write("\n".join(lines) + "\n"))
    return path


def fmt_value(v) -> str:
    """A table cell: '' for None, pass/FAIL for booleans, 4 significant digits."""
    if v is None:
        return ""
    if isinstance(v, bool):
        return "pass" if v else "FAIL"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)
