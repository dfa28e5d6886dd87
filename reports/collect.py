"""What a results folder holds: the runs (every ``summary.json`` under it), grouped by
case (scene and preset), and what is missing.

Missing, and shown as such (never as passed): a run of the folder's matrix without a
summary; a planned run of the matrix (a scene or a solver feature not built yet); and
any scene/preset of `benchmarks.scenes` or any solver with no run at all. The matrix is
read from ``<results>/.make/matrix.json`` (written by `benchmarks.matrix_make`), else
from ``benchmarks/matrices/<folder name>.toml`` when there is one.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from benchmarks.scenes import SCENES
from benchmarks.scenes.base import RESOLUTIONS, SOLVERS

SOLVER_LABEL = {"sph": "SPH", "openfoam": "OpenFOAM"}


@dataclass
class Run:
    """One run folder with its summary."""

    folder: Path
    rel: str  # folder relative to the results root
    summary: dict

    @property
    def scene(self) -> str:
        return self.summary.get("scene", "?")

    @property
    def preset(self) -> str:
        return self.summary.get("preset") or "-"

    @property
    def solver(self) -> str:
        return self.summary.get("solver", "?")

    @property
    def resolution(self) -> str:
        """The resolution's name, or ``dp <x> mm`` for a run whose spacing was given
        (``--dp``, a matrix run's ``dp``) instead of the one its resolution names, so
        that an extra spacing is a resolution of its own in tables, pairs and plots."""
        name = self.summary.get("resolution", "?")
        dp = self.summary.get("dp")
        named = _named_dp(self.scene, name, self.params)
        if isinstance(dp, (int, float)) and named and abs(dp / named - 1.0) > 1e-6:
            return f"dp {dp * 1e3:.3g} mm"
        return name

    @property
    def label(self) -> str:
        return f"{SOLVER_LABEL.get(self.solver, self.solver)} {self.resolution}"

    @property
    def count(self) -> int | None:
        return self.summary.get("n_particles", self.summary.get("n_cells"))

    @property
    def count_name(self) -> str:
        return "particles" if "n_particles" in self.summary else "cells"

    @property
    def params(self) -> dict:
        return (self.summary.get("parameters") or {}).get("scene_parameters") or {}

    def file(self, key: str, default: str) -> Path:
        return self.folder / ((self.summary.get("files") or {}).get(key) or default)

    def foam_versions(self) -> dict:
        """Versions an OpenFOAM case recorded in ``case/spillbench.json`` ({} if none)."""
        try:
            data = json.loads((self.folder / "case" / "spillbench.json").read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError):
            return {}
        return data.get("versions") or {}


@dataclass
class Missing:
    scene: str
    preset: str | None
    solver: str
    resolution: str | None
    why: str


@dataclass
class Case:
    """One scene and preset: its runs (both solvers, all resolutions) and what is missing."""

    scene: str
    preset: str
    variant: str = ""  # the matrix run's variant (its tag unless the matrix says otherwise)
    runs: list[Run] = field(default_factory=list)
    missing: list[Missing] = field(default_factory=list)

    @property
    def key(self) -> str:
        base = f"{self.scene}-{self.preset}" if self.preset not in ("-", "") else self.scene
        return f"{base}-{self.variant}" if self.variant else base

    @property
    def title(self) -> str:
        base = f"{self.scene} / {self.preset}" if self.preset not in ("-", "") else self.scene
        return f"{base} ({self.variant})" if self.variant else base

    def solvers(self) -> list[str]:
        return [s for s in SOLVERS if any(r.solver == s for r in self.runs)]

    def resolutions(self) -> list[str]:
        seen = {r.resolution for r in self.runs}
        return [r for r in RESOLUTIONS if r in seen] + sorted(seen - set(RESOLUTIONS))


@dataclass
class Results:
    root: Path
    matrix: dict | None
    cases: list[Case]
    unreadable: list[tuple[str, str]]  # (folder, why)


def _named_dp(scene: str, resolution: str, params: dict) -> float | None:
    """The spacing the scene's resolution gives for these parameters (None: unknown)."""
    sc = SCENES.get(scene)
    try:
        return float(sc.resolution_dp(params, resolution))
    except (AttributeError, KeyError, TypeError, ValueError, ZeroDivisionError):
        return None


def _sort_key(run: Run):
    res = RESOLUTIONS.index(run.resolution) if run.resolution in RESOLUTIONS else len(RESOLUTIONS)
    sol = SOLVERS.index(run.solver) if run.solver in SOLVERS else len(SOLVERS)
    return (sol, res, run.rel)


def read_runs(root: Path) -> tuple[list[Run], list[tuple[str, str]]]:
    runs, bad = [], []
    for path in sorted(Path(root).rglob("summary.json")):
        rel = path.parent.relative_to(root).as_posix()
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as err:
            bad.append((rel, f"unreadable summary: {err}"))
            continue
        if not isinstance(data, dict) or "scene" not in data or "solver" not in data:
            bad.append((rel, "summary without scene/solver"))
            continue
        runs.append(Run(path.parent, rel, data))
    return runs, bad


def read_matrix(root: Path) -> dict | None:
    listing = Path(root) / ".make" / "matrix.json"
    if listing.is_file():
        try:
            return json.loads(listing.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError):
            return None
    from benchmarks.matrix import MATRIX_DIR, load  # noqa: PLC0415

    toml = MATRIX_DIR / f"{Path(root).resolve().name}.toml"
    if not toml.is_file():
        return None
    m = load(str(toml))
    return {"name": m.name, "path": str(m.path),
            "runs": [{"id": r.id, "scene": r.scene, "preset": r.preset, "solver": r.solver,
                      "resolution": r.resolution, "tag": r.tag, "variant": r.case_variant}
                     for r in m.runs],
            "planned": [{"scene": p.scene, "preset": p.preset, "solver": p.solver, "note": p.note}
                        for p in m.planned]}


def collect(root: Path) -> Results:
    root = Path(root)
    runs, bad = read_runs(root)
    matrix = read_matrix(root)
    cases: dict[tuple[str, str, str], Case] = {}
    # the report case of each run: its variant (matrix.json of before variants: its tag)
    variants = {m["id"]: m.get("variant", m.get("tag", "")) for m in (matrix or {}).get("runs", [])}

    def case(scene: str, preset: str | None, variant: str = "") -> Case:
        key = (scene, preset or "-", variant)
        if key not in cases:
            cases[key] = Case(scene, preset or "-", variant)
        return cases[key]

    for r in sorted(runs, key=_sort_key):
        case(r.scene, r.preset, variants.get(r.rel, "")).runs.append(r)
    have = {(r.scene, r.preset, r.solver, r.resolution) for r in runs}
    if matrix:
        for m in matrix.get("runs", []):
            if not (root / m["id"] / "summary.json").is_file():
                why = "in the matrix, not run yet (or the run failed: see .make/" + m["id"] + ".log)"
                case(m["scene"], m["preset"], variants[m["id"]]).missing.append(
                    Missing(m["scene"], m["preset"], m["solver"], m["resolution"], why))
        for p in matrix.get("planned", []):
            case(p["scene"], p.get("preset") or _default_preset(p["scene"])).missing.append(
                Missing(p["scene"], p.get("preset"), p["solver"], None, p["note"]))
    # every scene/preset the code knows, and every solver: no run at all is missing too
    for name, scene in SCENES.items():
        for preset in scene.presets:
            c = case(name, preset)
            for solver in SOLVERS:
                if not any(k[0] == name and k[1] == preset and k[2] == solver for k in have) and \
                        not any(m.solver == solver for m in c.missing):
                    c.missing.append(Missing(name, preset, solver, None, "no run in this results folder"))
    order = {n: i for i, n in enumerate(SCENES)}
    listed = sorted(cases.values(), key=lambda c: (order.get(c.scene, len(order)), c.scene,
                                                   _preset_order(c.scene, c.preset), c.variant))
    return Results(root, matrix, listed, bad)


def _default_preset(scene: str) -> str | None:
    return SCENES[scene].default_preset if scene in SCENES else None


def _preset_order(scene: str, preset: str) -> int:
    if scene in SCENES and preset in SCENES[scene].presets:
        return list(SCENES[scene].presets).index(preset)
    return 99
