"""Run matrices as data: ``benchmarks/matrices/<name>.toml`` lists runs

    [[run]]
    scene = "dam-break"      # a scene name (`spillbench scenes`)
    preset = "martin-moyce"  # optional; the scene's default preset otherwise
    solver = "sph"           # sph | openfoam
    resolution = "ci"        # ci | coarse | medium | fine
    set = { alpha = 0.02 }   # optional --set values
    end_time = 0.5           # optional

Each run writes ``<out>/<id>/summary.json`` (id = scene-preset-solver-resolution[-tag]);
`run_matrix` runs them in order and writes ``<out>/matrix.md``, a table of every run's
cost and metrics with pass/fail.
"""
from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

from benchmarks.scenes import SceneError, fail, get_scene, resolve
from benchmarks.summary import read_summary
from geometry.series import atomic_write

MATRIX_DIR = Path(__file__).parent / "matrices"


@dataclass(frozen=True)
class MatrixRun:
    id: str
    scene: str
    preset: str | None
    solver: str
    resolution: str
    sets: dict
    end_time: float | None


def load_matrix(name_or_path: str) -> list[MatrixRun]:
    path = Path(name_or_path)
    if not path.suffix:
        path = MATRIX_DIR / f"{name_or_path}.toml"
    if not path.is_file():
        known = ", ".join(sorted(p.stem for p in MATRIX_DIR.glob("*.toml")))
        fail("matrix", name_or_path, f"a matrix name ({known}) or a .toml file")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except tomllib.TOMLDecodeError as err:
        raise SceneError(f"matrix={str(path)!r} is not allowed: not valid TOML ({err})") from None
    runs = data.get("run")
    if not isinstance(runs, list) or not runs:
        fail(f"{path.name}: run", runs, "a non-empty list of [[run]] tables")
    out, seen = [], set()
    for i, r in enumerate(runs):
        if not isinstance(r, dict):
            fail(f"{path.name}: run[{i}]", r, "a table")
        unknown = set(r) - {"scene", "preset", "solver", "resolution", "set", "end_time", "tag"}
        if unknown:
            fail(f"{path.name}: run[{i}].{sorted(unknown)[0]}", r[sorted(unknown)[0]],
                 "keys scene, preset, solver, resolution, set, end_time, tag")
        for key in ("scene", "solver", "resolution"):
            if not isinstance(r.get(key), str):
                fail(f"{path.name}: run[{i}].{key}", r.get(key), "a string")
        scene = get_scene(r["scene"])
        preset = r.get("preset", scene.default_preset)
        sets = {str(k): str(v) for k, v in (r.get("set") or {}).items()}
        parts = [scene.name, preset, r["solver"], r["resolution"]] + ([str(r["tag"])] if "tag" in r else [])
        rid = "-".join(parts)
        if rid in seen:
            fail(f"{path.name}: run[{i}]", rid, "a unique scene/preset/solver/resolution (add a tag)")
        seen.add(rid)
        out.append(MatrixRun(rid, scene.name, preset, r["solver"], r["resolution"], sets, r.get("end_time")))
    return out


def spec_of(run: MatrixRun):
    from benchmarks.run import solver_params  # noqa: PLC0415

    scene = get_scene(run.scene)
    return resolve(scene, solver=run.solver, solver_params=solver_params(run.solver),
                   preset=run.preset, sets=run.sets, resolution=run.resolution, dp=None,
                   end_time=run.end_time)


def run_matrix(name: str, out: Path, *, progress: bool = True, only_missing: bool = False) -> list[dict]:
    from benchmarks.run import run  # noqa: PLC0415

    runs = load_matrix(name)
    specs = [(r, spec_of(r)) for r in runs]  # every run validated before the first starts
    results = []
    for r, spec in specs:
        folder = Path(out) / r.id
        if only_missing and (folder / "summary.json").exists():
            results.append(read_summary(folder))
            continue
        results.append(run(spec, folder, progress=progress) | {"id": r.id})
    write_table(Path(out), runs)
    return results


def write_table(out: Path, runs: list[MatrixRun]) -> Path:
    lines = ["| run | stable | particles/cells | steps | wall [s] | metric | value | reference | error | tolerance | passed |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    total = 0.0
    for r in runs:
        folder = out / r.id
        if not (folder / "summary.json").exists():
            lines.append(f"| {r.id} | missing | | | | | | | | | |")
            continue
        s = read_summary(folder)
        total += s.get("wall_time_s", 0.0)
        head = (f"| {r.id} | {s['stable']}{'' if s['stable'] else ': ' + str(s.get('cause'))} | "
                f"{s.get('n_particles', s.get('n_cells'))} | {s.get('n_steps', '')} | {s['wall_time_s']:.1f} |")
        metrics = s.get("metrics") or {"-": {}}
        for k, (name, m) in enumerate(metrics.items()):
            cells = [name] + [fmt_value(m.get(key)) for key in ("value", "reference", "error", "tolerance", "passed")]
            lines.append((head if k == 0 else "| | | | | |") + " " + " | ".join(cells) + " |")
    lines.append(f"\nTotal wall time: {total:.1f} s\n")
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
