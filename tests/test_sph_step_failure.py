"""A step that raises inside the compiled loop (numba's checked float division: a density
or a sound speed that reached zero) ends the run as unstable, with the cause in words,
the summary written and the last good state kept (the standards: no traceback from
inside numba, nothing a user asked for silently lost)."""
from __future__ import annotations

import json
from dataclasses import replace

import pytest

import sph.run
from benchmarks.run import run, solver_params
from benchmarks.scenes import get_scene, resolve


def test_division_by_zero_in_the_step_is_a_diagnosed_failure(tmp_path, monkeypatch):
    real = sph.run.make_step
    calls = {"advance": 0}

    def failing_plan(config, grid):
        plan = real(config, grid)

        def advance(*args):
            calls["advance"] += 1
            # the warm-up call (no step), outputs 0, 1 and 2 (every 10 ms), then it raises
            if calls["advance"] == 5:
                raise ZeroDivisionError("division by zero")
            return plan.advance(*args)

        return replace(plan, advance=advance)

    monkeypatch.setattr(sph.run, "make_step", failing_plan)
    spec = resolve(get_scene("hydrostatic"), solver="sph", solver_params=solver_params("sph"),
                   preset="tank", sets={"end_time": "0.2"}, resolution="ci",
                   dp=None, end_time=None)
    record = run(spec, tmp_path, progress=False)
    assert calls["advance"] == 5, record["cause"]
    assert record["stable"] is False
    assert "division by zero in the step after t = 0.02 s (output 2;" in record["cause"], record["cause"]
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["stable"] is False and summary["cause"] == record["cause"]
    assert (tmp_path / "vtk" / "last_good.vtp").stat().st_size > 0
