"""Bad input to `spillbench`: one line on stderr naming the field, the value and what is
allowed, exit code 2, and nothing compiled or meshed (numba is never imported)."""
from __future__ import annotations

import json
import subprocess
import sys

import pytest

CASES = [
    (["run", "dam-brek"], "scene='dam-brek'"),
    (["run", "dam-break", "--set", "foo=1"], "--set foo="),
    (["run", "dam-break", "--set", "alpha=abc"], "alpha='abc'"),
    (["run", "dam-break", "--set", "alpha"], "--set='alpha'"),
    (["run", "dam-break", "--dp", "-0.01"], "--dp=-0.01"),
    (["run", "dam-break", "--dp", "0"], "--dp=0.0"),
    (["run", "dam-break", "--dp", "abc"], "--dp='abc'"),
    (["run", "dam-break", "--set", "column_height=1.0"], "column_height=1.0"),
    (["run", "dam-break", "--end-time", "0"], "--end-time=0.0"),
    (["run", "dam-break", "--end-time", "-1"], "--end-time=-1.0"),
    (["run", "dam-break", "--resolution", "huge"], "--resolution='huge'"),
    (["run", "dam-break", "--solver", "lbm"], "--solver='lbm'"),
    (["run", "dam-break", "--preset", "nope"], "--preset='nope'"),
    (["run", "dam-break", "--set", "cfl=1.5"], "cfl='1.5'"),
    (["run", "dam-break", "--set", "kernel=gauss"], "kernel='gauss'"),
    (["run", "dam-break", "--set", "shepard_every=2.5"], "shepard_every='2.5'"),
    (["run", "dam-break", "--set", "gauges=0.1,x"], "gauges[1]"),
    (["run", "dam-break", "--set", "gauges=9.0"], "gauges[H1]"),
    (["run", "dam-break", "--preset", "janosi", "--set", "gate_height=0.1"], "gate_height=0.1"),
    (["run", "dam-break", "--set", "wet_bed_depth=0.5"], "wet_bed_depth=0.5"),
    (["run", "hydrostatic", "--set", "water_depth=2"], "water_depth=2.0"),
    (["run", "hydrostatic", "--set", "tank_length=nan"], "tank_length='nan'"),
    (["run", "hydraulic-jump", "--preset", "case-10", "--set", "channel_height=0.2"],
     "channel_height=0.2"),
    (["run", "hydraulic-jump", "--preset", "case-5", "--set", "channel_length=1.6"],
     "channel_length=1.6"),
    (["run", "hydraulic-jump", "--preset", "case-5", "--set", "tailwater=weir", "--set",
      "channel_length=1.9"], "channel_length = 1.9"),  # the geometry's check: room for the weir
    (["run", "hydraulic-jump", "--solver", "openfoam", "--set", "jet_cell_factor=2"],
     "jet_cell_factor='2'"),
    # the spillway geometry's own checks, before the resolution is derived from it
    (["run", "spillway-chute", "--set", "crest_height=0.011"], "crest_height = 0.011"),
    (["run", "spillway-chute", "--set", "reservoir_length=0.2"], "reservoir_length = 0.2"),
    (["run", "spillway-chute", "--set", "reservoir_length=-1"], "reservoir_length='-1'"),
    (["matrix", "no-such-matrix"], "matrix='no-such-matrix'"),
]


def _run(args, tmp_path):
    if args[0] in ("run", "matrix"):
        args = args + ["--out", str(tmp_path / "out")]
    probe = ("import sys, runpy; sys.argv = ['spillbench'] + sys.argv[1:]; "
             "from benchmarks.cli import main; rc = main(); "
             "sys.stderr.write('NUMBA_IMPORTED\\n' if 'numba' in sys.modules else ''); sys.exit(rc)")
    return subprocess.run([sys.executable, "-c", probe, *args], capture_output=True, text=True, timeout=60)


@pytest.mark.parametrize("args, needle", CASES, ids=[" ".join(a[1:]) for a, _ in CASES])
def test_bad_input_is_one_line_exit_2(args, needle, tmp_path):
    r = _run(args, tmp_path)
    assert r.returncode == 2, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln]
    assert "NUMBA_IMPORTED" not in lines, "numba was imported before the input was rejected"
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("spillbench: error:") and needle in lines[0], lines[0]
    assert "Traceback" not in r.stderr
    assert not (tmp_path / "out" / "summary.json").exists()


def test_unwritable_out(tmp_path):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        target = locked / "sub"
        r = subprocess.run([sys.executable, "-m", "benchmarks.cli", "run", "hydrostatic", "--out", str(target)],
                           capture_output=True, text=True, timeout=60)
        import os

        if os.geteuid() == 0:  # root writes anywhere: use a path under a regular file instead
            blocker = tmp_path / "file"
            blocker.write_text("x")
            r = subprocess.run([sys.executable, "-m", "benchmarks.cli", "run", "hydrostatic", "--out",
                                str(blocker / "sub")], capture_output=True, text=True, timeout=60)
        assert r.returncode == 2, r.stderr
        assert r.stderr.count("\n") == 1 and "--out=" in r.stderr
    finally:
        locked.chmod(0o700)


def test_scenes_json_lists_parameters():
    r = subprocess.run([sys.executable, "-m", "benchmarks.cli", "scenes", "--json"],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    data = json.loads(r.stdout)
    names = {s["name"] for s in data["scenes"]}
    assert {"dam-break", "hydrostatic"} <= names
    dam = next(s for s in data["scenes"] if s["name"] == "dam-break")
    assert {"martin-moyce", "lobovsky", "janosi"} <= set(dam["presets"])
    for p in dam["parameters"]:
        assert p["allowed"] and "unit" in p and "default" in p
    assert any(p["name"] == "alpha" for p in data["solvers"]["sph"])
