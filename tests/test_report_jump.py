"""The report's hydraulic-jump figures (issue 4 and 5), from synthetic result folders
(summary.json + probes.csv in the project's format, no solver run): the flow-rate, toe,
eta'/d1 and spectrum figures appear for a jump case with runs, in the HTML and the
Markdown, and not in a report without jump runs."""
from __future__ import annotations

import re

import numpy as np
import pytest
from test_jump_fluctuations import jump_params, synthetic_jump

from benchmarks.run import solver_params
from benchmarks.scenes import Series, get_scene, resolve
from benchmarks.summary import write_summary
from geometry.series import write_series
from reports.__main__ import write_report

JUMP_FIGURES = ("jump-flow", "jump-toe", "jump-fluctuation", "jump-spectrum")


def _record(spec, solver: str) -> dict:
    rec = spec.record()
    return {"scene": rec["scene"], "solver": solver, "preset": rec["preset"], "resolution": rec["resolution"],
            "dp": rec["dp"], "parameters": rec | {"solver": solver}, "stable": True, "cause": None,
            "t_end": spec.end_time, "wall_time_s": 1.0, "cpu_time_s": 1.0, "n_steps": 10,
            ("n_particles" if solver == "sph" else "n_cells"): 1000,
            "files": {"probes": "probes.csv"}, "versions": {"python": "3", "spillbench": "test"},
            "machine": {"cpu_count": 1}} | ({"stages": ["interactions", "wall_function"]}
                                             if solver == "sph" else {})


def _write_run(folder, spec, solver, t, cols, metrics):
    folder.mkdir(parents=True)
    geo = spec.scene.build_geometry(spec.params, None)
    write_series(folder / "probes.csv", t, cols, {"solver": solver, "scene": geo.scene, "probes": list(geo.probes)})
    write_summary(folder, _record(spec, solver), metrics)


def _jump_run(root, solver: str, phase: float = 0.0):
    scene, spec = jump_params()
    t, cols = synthetic_jump(scene, spec.params)
    if phase:  # a second run that differs a little
        cols = {k: v * (1 + 0.01 * np.sin(3 * t + phase)) for k, v in cols.items()}
    metrics = scene.metrics(spec.params, Series(t, cols), spec.dp)
    _write_run(root / f"hydraulic-jump-case-9-{solver}-ci", spec, solver, t, cols, metrics)


def _dam_break_run(root):
    scene = get_scene("dam-break")
    spec = resolve(scene, solver="sph", solver_params=solver_params("sph"), preset="martin-moyce",
                   sets={}, resolution="ci", dp=None, end_time=0.2)
    geo = scene.build_geometry(spec.params, None)
    t = np.linspace(0.0, 0.2, 11)
    cols = {}
    for pr in geo.probes:
        kind = type(pr).__name__
        if kind == "DepthProfile":
            x = np.array(pr.stations())
            front = 0.1 + 0.5 * t
            prof = np.where(x[None, :] < front[:, None], 0.05, 0.0)
            cols.update({f"{pr.name}:{i}": prof[:, i] for i in range(x.size)})
        else:
            cols[pr.name] = 0.01 + 0.0 * t
    _write_run(root / "dam-break-martin-moyce-sph-ci", spec, "sph", t, cols, {})


@pytest.fixture(scope="module")
def jump_report(tmp_path_factory):
    root = tmp_path_factory.mktemp("jump-results")
    _jump_run(root, "sph")
    _jump_run(root, "openfoam", phase=0.5)
    page, twin = write_report(root)
    return root, page.read_text(), twin.read_text()


@pytest.fixture(scope="module")
def dam_break_report(tmp_path_factory):
    root = tmp_path_factory.mktemp("dam-break-results")
    _dam_break_run(root)
    page, twin = write_report(root)
    return root, page.read_text(), twin.read_text()


def test_jump_report_has_the_four_jump_figures(jump_report):
    root, html, md = jump_report
    for fig in JUMP_FIGURES:
        name = f"report_files/hydraulic-jump-case-9-{fig}.png"
        assert (root / name).is_file(), name
        assert f'src="{name}"' in html, name
        assert re.search(rf"!\[[^\]]*\]\({re.escape(name)}\)", md), name
    section = md[md.index("## hydraulic-jump / case-9"):]
    section = section[:section.index("\n## ", 1)]
    assert "eta_max" in section and "st_fs" in section  # the metrics beside them
    assert "are shown once the case has runs" not in section  # the placeholder is gone where plots exist
    # a jump case without runs keeps the placeholder and has no figure
    other = md[md.index("## hydraulic-jump / case-5"):]
    other = other[:other.index("\n## ", 1)]
    assert "are shown once the case has runs" in other and "jump-flow" not in other


def test_no_jump_figures_without_jump_runs(dam_break_report):
    root, html, md = dam_break_report
    assert "dam-break-martin-moyce-front.png" in md  # the dam break's own figures are there
    for fig in JUMP_FIGURES:
        assert f"-{fig}.png" not in html and f"-{fig}.png" not in md, fig
    assert not list((root / "report_files").glob("hydraulic-jump*"))


def test_solver_comparison_scales_flows_by_q(jump_report):
    """SPH against OpenFOAM: a flow section's RMS difference is over the scene's q (not
    the depth scale). The OpenFOAM run is the SPH one times 1 + 0.01 sin(3 t + 0.5), so
    the RMS difference of Q_up is about 0.01 / sqrt(2) of the flow, q."""
    root, html, md = jump_report
    rows = re.findall(r"^\| ci \| (Q_up|d2) \| ([0-9.e+-]+) \| ([^|]+) \|$", md, flags=re.M)
    got = {name: (float(v), unit.strip()) for name, v, unit in rows}
    assert got["Q_up"][1] == "Q/q" and got["d2"][1] == "h/H", got
    assert 0.005 <= got["Q_up"][0] <= 0.009, got


def test_an_auto_option_shows_what_the_run_resolved_it_to(jump_report):
    """The jump's SPH default wall_function=auto is listed with what it became: the run's
    stages name wall_function (the synthetic record's), so the row says smooth."""
    _, _, twin = jump_report
    row = re.search(r"^\| wall_function \| auto \| (.*) \|$", twin, re.M)
    assert row is not None
    assert row.group(1) == "resolved: smooth (the step's stage wall_function ran)"
