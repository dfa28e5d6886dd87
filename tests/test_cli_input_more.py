"""More bad input (issue 6), beside tests/test_cli_input.py: malformed matrix files, scene
and solver values out of range, OpenFOAM programs missing from PATH, results folders that
cannot be written (as root too), corrupt or mismatched checkpoints, ``--resume`` with
nothing to resume. Each gets exit code 2, one line on stderr naming the field and value,
no traceback, and nothing compiled (numba is never imported) or meshed."""
from __future__ import annotations

import os
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from benchmarks.scenes import get_scene, parse_sets, resolve
from benchmarks.scenes.foam_options import FOAM_PARAMS
from benchmarks.scenes.sph_options import SPH_PARAMS, spec_config, sph_config
from sph.checkpoint import checkpoint_path, fingerprint, write_checkpoint

ROOT = Path(__file__).resolve().parents[1]
PROBE = ("import sys; sys.argv = ['spillbench'] + sys.argv[1:]; "
         "from benchmarks.cli import main; rc = main(); "
         "sys.stderr.write('NUMBA_IMPORTED\\n' if 'numba' in sys.modules else ''); sys.exit(rc)")


def _cli(args, env=None):
    return subprocess.run([sys.executable, "-c", PROBE, *args], capture_output=True, text=True,
                          timeout=120, cwd=ROOT, env=env)


def _assert_one_line_exit_2(r, needle, out: Path | None = None):
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert "Traceback" not in r.stderr, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ln]
    assert "NUMBA_IMPORTED" not in lines, "numba was imported before the input was rejected"
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("spillbench: error:") and needle in lines[0], lines[0]
    if out is not None:
        assert not (out / "summary.json").exists()


# --------------------------------------------------------------------------------------
# malformed matrix files
# --------------------------------------------------------------------------------------
GOOD_RUN = 'scene = "hydrostatic"\nsolver = "sph"\nresolution = "ci"\n'
MATRICES = [
    ("not-toml", "[[run]\nscene = ", "not valid TOML"),
    ("no-runs", "# nothing here\n", "run=None"),
    ("run-not-table", "run = [1, 2]\n", "run[0]=1"),
    ("unknown-key", "[[run]]\n" + GOOD_RUN + "colour = 'red'\n", "run[0].colour='red'"),
    ("scene-not-string", "[[run]]\nscene = 3\nsolver = 'sph'\nresolution = 'ci'\n", "run[0].scene=3"),
    ("unknown-scene", "[[run]]\nscene = 'weir'\nsolver = 'sph'\nresolution = 'ci'\n", "scene='weir'"),
    ("set-out-of-range", "[[run]]\n" + GOOD_RUN + "set = { alpha = 5.0 }\n", "alpha='5.0'"),
    ("duplicate-id", "[[run]]\n" + GOOD_RUN + "[[run]]\n" + GOOD_RUN, "hydrostatic-tank-sph-ci"),
    ("negative-end-time", "[[run]]\n" + GOOD_RUN + "end_time = -1.0\n", "--end-time=-1.0"),
    ("bad-resolution", "[[run]]\nscene = 'hydrostatic'\nsolver = 'sph'\nresolution = 'xl'\n",
     "--resolution='xl'"),
]


@pytest.mark.parametrize("name, text, needle", MATRICES, ids=[m[0] for m in MATRICES])
def test_malformed_matrix_file(tmp_path, name, text, needle):
    path = tmp_path / f"{name}.toml"
    path.write_text(text)
    out = tmp_path / "out"
    _assert_one_line_exit_2(_cli(["matrix", str(path), "--out", str(out)]), needle, out)


def test_matrix_path_is_a_folder(tmp_path):
    folder = tmp_path / "m.toml"
    folder.mkdir()
    _assert_one_line_exit_2(_cli(["matrix", str(folder), "--out", str(tmp_path / "o")]), "matrix=")


# --------------------------------------------------------------------------------------
# scene and solver values out of range
# --------------------------------------------------------------------------------------
RANGES = [
    (["dam-break", "--set", "tank_length=0"], "tank_length="),
    (["dam-break", "--set", "tank_length=1000"], "tank_length="),
    (["dam-break", "--set", "column_width=-0.1"], "column_width="),
    (["dam-break", "--set", "gate_speed=-1"], "gate_speed="),
    (["hydrostatic", "--set", "end_time=0"], "end_time="),
    (["dam-break", "--set", "c0=20000"], "c0='20000'"),
    (["dam-break", "--set", "c0_coefficient=0.5"], "c0_coefficient='0.5'"),
    (["dam-break", "--set", "h_factor=5"], "h_factor='5'"),
    (["dam-break", "--set", "verlet_euler_every=0"], "verlet_euler_every='0'"),
    (["dam-break", "--set", "delta=1.5"], "delta='1.5'"),
    (["dam-break", "--set", "diffusion_number=0.1"],
     "diffusion_number=0.1 is not allowed for this scene: 0 (it has no through-flow"),
    (["dam-break", "--set", "density_diffusion=antuno"], "density_diffusion='antuno'"),
    (["dam-break", "--set", "float32=maybe"], "float32='maybe'"),
    (["dam-break", "--solver", "openfoam", "--set", "max_co=10"], "max_co='10'"),
    (["dam-break", "--solver", "openfoam", "--set", "n_procs=0"], "n_procs='0'"),
    (["dam-break", "--solver", "openfoam", "--set", "cell_factor=100"], "cell_factor='100'"),
    (["hydraulic-jump", "--solver", "openfoam", "--set", "no_slip=false", "--set",
      "turbulence=kOmegaSST"], "no_slip=False is not allowed: only true with turbulence='kOmegaSST'"),
    (["hydraulic-jump", "--set", "tailwater=sluice"], "tailwater='sluice'"),
    (["hydraulic-jump", "--set", "wall=dbc", "--set", "wall_function=smooth"],
     "wall_function='smooth' is not allowed: 'none' unless the run has Adami walls"),
    (["hydraulic-jump", "--set", "wall_function=rough"], "wall_function='rough'"),
    (["hydraulic-jump", "--solver", "openfoam", "--set", "tailwater=toe", "--set", "n_procs=2"],
     "n_procs=2 is not allowed with this scene's boundary control"),
    (["hydraulic-jump", "--set", "tailwater=toe", "--set", "width3d=0.1"],
     "width3d=0.1 is not allowed with this scene's boundary control"),
]


@pytest.mark.parametrize("args, needle", RANGES, ids=[" ".join(a) for a, _ in RANGES])
def test_value_out_of_range(tmp_path, args, needle):
    out = tmp_path / "out"
    _assert_one_line_exit_2(_cli(["run", *args, "--out", str(out)]), needle, out)


# --------------------------------------------------------------------------------------
# OpenFOAM programs missing (PATH without them; fake programs for the ones present)
# --------------------------------------------------------------------------------------
def _path_with(tmp_path, programs):
    bin_dir = tmp_path / "bin"
    bin_dir.mkdir(exist_ok=True)
    for p in programs:
        f = bin_dir / p
        f.write_text("#!/bin/sh\nexit 1\n")
        f.chmod(f.stat().st_mode | stat.S_IXUSR)
    return {**os.environ, "PATH": str(bin_dir)}


@pytest.mark.parametrize("present, extra, needle", [
    ((), [], "gmshToFoam, topoSet, setFields, postProcess, interFoam not found"),
    (("gmshToFoam", "topoSet", "setFields", "postProcess"), [], "program interFoam not found"),
    (("gmshToFoam", "topoSet", "setFields", "postProcess", "interFoam"), ["--set", "n_procs=2"],
     "decomposePar, mpirun not found"),
], ids=["none", "no-interFoam", "parallel-no-mpirun"])
def test_openfoam_program_missing(tmp_path, present, extra, needle):
    out = tmp_path / "out"
    r = _cli(["run", "hydrostatic", "--solver", "openfoam", *extra, "--out", str(out)],
             env=_path_with(tmp_path, present))
    _assert_one_line_exit_2(r, needle, out)
    assert "--solver='openfoam'" in r.stderr
    assert not (out / "case").exists() and not (out / "geometry").exists()  # nothing meshed


def test_openfoam_mesh_style_unknown(tmp_path):
    out = tmp_path / "out"
    r = _cli(["run", "spillway-chute", "--solver", "openfoam", "--set", "mesh=stairs",
              "--out", str(out)])
    _assert_one_line_exit_2(r, "mesh='stairs' is not allowed: one of auto, structured, "
                            "staircase, bed, unstructured", out)
    assert not (out / "case").exists() and not (out / "geometry").exists()  # nothing meshed


# --------------------------------------------------------------------------------------
# results folders that cannot be written (these work as root too)
# --------------------------------------------------------------------------------------
def test_out_is_a_regular_file(tmp_path):
    f = tmp_path / "results"
    f.write_text("not a folder")
    _assert_one_line_exit_2(_cli(["run", "hydrostatic", "--out", str(f)]), f"--out={str(f)!r}")


def test_matrix_out_under_a_regular_file(tmp_path):
    f = tmp_path / "results"
    f.write_text("not a folder")
    _assert_one_line_exit_2(_cli(["matrix", "ci", "--out", str(f / "ci")]), "--out=")


def test_out_name_too_long(tmp_path):
    target = tmp_path / ("x" * 300)
    _assert_one_line_exit_2(_cli(["run", "hydrostatic", "--out", str(target)]), "--out=")


def test_out_on_a_filesystem_that_takes_no_folders():
    _assert_one_line_exit_2(_cli(["run", "hydrostatic", "--out", "/proc/spillbench-results"]),
                            "--out='/proc/spillbench-results'")


# --------------------------------------------------------------------------------------
# checkpoints: corrupt, mismatched, absent
# --------------------------------------------------------------------------------------
def _fingerprint(sets=()):
    scene = get_scene("hydrostatic")
    spec = resolve(scene, solver="sph", solver_params=SPH_PARAMS, preset=None, sets=parse_sets(list(sets)),
                   resolution="ci", dp=None, end_time=None)
    config = spec_config(spec)
    return fingerprint(config, spec.output_interval)


def _checkpoint(out: Path, *, fp=None, t=0.1, version=None):
    out.mkdir(parents=True, exist_ok=True)
    header = {"fingerprint": fp or _fingerprint(), "t": t, "steps": 10, "k": 2, "n": 3,
              "frames": [], "monitors": {}, "wall_time_s": 0.0}
    if version is not None:
        header["version"] = version
    arrays = {"pos": np.arange(6.0).reshape(2, 3), "rho": np.full(3, 1000.0)}
    write_checkpoint(checkpoint_path(out), header=header, state_arrays=arrays,
                     bodies=[np.zeros(1)], series={"probes": np.zeros((3, 2))})
    return checkpoint_path(out)


def _damage(path: Path, how: str):
    raw = bytearray(path.read_bytes())
    if how == "truncated":
        raw = raw[: len(raw) - 200]
    elif how == "flipped":
        k = bytes(raw).index(np.full(3, 1000.0).tobytes())
        raw[k + 5] ^= 0x40
    else:
        raw = bytearray(b"PK\x03\x04 garbage")
    path.write_bytes(bytes(raw))


RESUME = ["run", "hydrostatic", "--resume", "--out"]


@pytest.mark.parametrize("how, needle", [
    ("truncated", "is corrupt or truncated"),
    ("flipped", "is corrupt"),  # the zip CRC or the checksum, whichever reads it first
    ("garbage", "is corrupt or truncated"),
])
def test_corrupt_checkpoint(tmp_path, how, needle):
    out = tmp_path / "run"
    _damage(_checkpoint(out), how)
    _assert_one_line_exit_2(_cli(RESUME + [str(out)]), needle, out)


def test_checkpoint_of_another_version(tmp_path):
    out = tmp_path / "run"
    _checkpoint(out, version=0)
    _assert_one_line_exit_2(_cli(RESUME + [str(out)]), "has version 0", out)


def test_checkpoint_of_other_settings(tmp_path):
    out = tmp_path / "run"
    _checkpoint(out, fp=_fingerprint(["cfl=0.3"]))
    _assert_one_line_exit_2(_cli(RESUME + [str(out)]), "solver.cfl=0.3, this run has solver.cfl=0.2", out)


def test_checkpoint_at_or_after_the_end_time(tmp_path):
    out = tmp_path / "run"
    _checkpoint(out, t=0.5)
    _assert_one_line_exit_2(_cli(RESUME + [str(out), "--end-time", "0.5"]), "--end-time=0.5", out)


def test_resume_without_checkpoint(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    _assert_one_line_exit_2(_cli(RESUME + [str(out)]), "--resume: no checkpoint", out)


def test_resume_openfoam(tmp_path):
    _assert_one_line_exit_2(_cli(["run", "hydrostatic", "--solver", "openfoam", "--resume", "--out",
                                  str(tmp_path / "o")]), "--resume=True")


@pytest.mark.parametrize("value, needle", [("abc", "--checkpoint-interval='abc'"),
                                           ("-5", "--checkpoint-interval='-5'"),
                                           ("inf", "--checkpoint-interval='inf'")])
def test_bad_checkpoint_interval(tmp_path, value, needle):
    out = tmp_path / "o"
    _assert_one_line_exit_2(_cli(["run", "hydrostatic", "--checkpoint-interval", value, "--out", str(out)]),
                            needle, out)


def test_result_line_with_an_unmeasured_metric():
    """A metric the run could not measure (NaN in the run, null in summary.json: a drowned
    jump has no toe) prints as 'not measured' after a run, not a TypeError (CI, stop 8)."""
    from benchmarks.cli import _metric_line  # noqa: PLC0415

    line = _metric_line({"value": None, "reference": 0.31, "error": None, "unit": "m",
                         "tolerance": 0.1, "passed": False})
    assert line == "not measured m (reference 0.31) error not measured / tolerance 0.1 FAIL"
    assert _metric_line({"value": 0.2, "reference": None, "error": None, "unit": "m",
                         "tolerance": None, "passed": None}) == "0.2 m"


@pytest.mark.parametrize("value, expected", [("true", True), ("false", False)])
def test_no_slip_option_reaches_the_solver_config(value, expected):
    """`--set no_slip=false` gives Adami walls free slip (sph.config.SolverConfig.no_slip);
    the checkpoint fingerprint tells the two apart, so a run cannot resume the other."""
    scene = get_scene("hydraulic-jump")
    spec = resolve(scene, solver="sph", solver_params=SPH_PARAMS, preset="case-5",
                   sets=parse_sets([f"no_slip={value}"]), resolution="ci", dp=None, end_time=None)
    config = spec_config(spec)
    assert config.no_slip is expected and config.wall.value == "adami"
    other = sph_config(dict(spec.solver_options, no_slip=not expected), dp=spec.dp,
                       reference_velocity=scene.reference_velocity(spec.params),
                       reference_discharge=scene.reference_discharge(spec.params))
    assert fingerprint(config, spec.output_interval) != fingerprint(other, spec.output_interval)


@pytest.mark.parametrize("sets, expected", [
    ([], "smooth"), (["layout=tank"], "smooth"), (["wall=dbc"], "none"), (["no_slip=false"], "none"),
    (["viscosity=artificial"], "none"), (["wall_function=none"], "none"),
    (["wall_function=smooth"], "smooth"),
])
def test_the_jump_takes_the_wall_function_where_it_applies(sets, expected):
    """wall_function=auto: Reichardt's smooth wall with Adami no-slip walls and a laminar
    viscosity (sph.wall_function), none with DBC, free slip or the artificial viscosity;
    auto is the jump's default (benchmarks.scenes.hydraulic_jump.solver_defaults), none
    switches it off."""
    spec = resolve(get_scene("hydraulic-jump"), solver="sph", solver_params=SPH_PARAMS,
                   preset="case-5", sets=parse_sets(sets), resolution="ci", dp=None, end_time=None)
    assert spec_config(spec).wall_function.value == expected


@pytest.mark.parametrize("scene, preset, sets, resolution, dp", [
    ("spillway-chute", None, [], "ci", None),
    ("spillway-chute", None, [], "ci", 0.00677),
    ("hydraulic-jump", "case-5", ["layout=tank"], "ci", None),
    ("hydraulic-jump", "case-10", [], "coarse", None),
])
def test_density_diffusion_bounded_by_the_through_flow(scene, preset, sets, resolution, dp):
    """The jump and the chute bound delta by their flow (``diffusion_number`` 0.1,
    benchmarks.scenes.sph_options): delta h c0 = 0.1 q exactly where that is under the
    given delta, which --set delta lowers further but cannot raise; 0 restores it."""
    sc = get_scene(scene)

    def config(extra=()):
        spec = resolve(sc, solver="sph", solver_params=SPH_PARAMS, preset=preset,
                       sets=parse_sets([*sets, *extra]), resolution=resolution, dp=dp, end_time=None)
        return spec_config(spec), sc.reference_discharge(spec.params)

    c, q = config()
    assert c.delta < 0.1
    assert c.delta * c.h * c.c0 == pytest.approx(0.1 * q, rel=1e-12)
    assert config(["delta=0.01"])[0].delta == 0.01
    assert config(["delta=0.5"])[0].delta == pytest.approx(c.delta, rel=1e-12)
    assert config(["diffusion_number=0"])[0].delta == 0.1


def test_dam_break_keeps_the_given_delta():
    spec = resolve(get_scene("dam-break"), solver="sph", solver_params=SPH_PARAMS,
                   preset="lobovsky", sets={}, resolution="ci", dp=None, end_time=None)
    assert spec_config(spec).delta == 0.1


@pytest.mark.parametrize("scene, preset, sets, max_co", [
    ("hydraulic-jump", "case-5", {}, 1.0),
    ("dam-break", "lobovsky", {}, 1.0),
    ("dam-break", "martin-moyce", {}, 1.0),
    ("dam-break", "janosi", {}, 0.5),  # its bore moves 2.3 % between 0.5 and 1
    ("spillway-chute", "vattenfall", {}, 0.5),
    ("dam-break", "lobovsky", {"max_co": "0.3"}, 0.3),  # --set overrides the scene's own
])
def test_interfoam_courant_limit_per_scene(scene, preset, sets, max_co):
    spec = resolve(get_scene(scene), solver="openfoam", solver_params=FOAM_PARAMS,
                   preset=preset, sets=sets, resolution="ci", dp=None, end_time=None)
    assert spec.solver_options["max_co"] == max_co
    air = 3.0 if preset == "janosi" else 2.0  # the Janosi tank's air cells: 3 dp tall
    assert spec.solver_options["air_cell_factor"] == air
