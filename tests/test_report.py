"""The report from real runs, opened in headless Chromium; and make reruns nothing when
nothing changed.

A tiny matrix: the hydrostatic tank, SPH, at two resolutions for 0.05 s (seconds each,
mostly numba compilation), run through the generated makefile with ``make -j2``, plus
an OpenFOAM run of the same matrix that is deliberately not run and a planned run: the
report must show those as missing, never as passed. Chromium must be installed
(`make setup` installs it through scripts/install_system_deps.sh); without it the test
fails, it does not skip.
"""
from __future__ import annotations

import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from benchmarks.matrix import load
from benchmarks.matrix_make import ROOT, SOURCES, generate, source_files
from reports.__main__ import write_report

pytestmark = pytest.mark.slow

CHROMIUM = "/usr/bin/chromium"
FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--enable-logging=stderr", "--v=0")
TINY = """
[[run]]
scene = "hydrostatic"
solver = "sph"
resolution = "ci"
end_time = 0.05

[[run]]
scene = "hydrostatic"
solver = "sph"
resolution = "coarse"
end_time = 0.05

[[run]]
scene = "hydrostatic"
solver = "openfoam"
resolution = "ci"
end_time = 0.05

[[planned]]
scene = "hydraulic-jump"
solver = "sph"
note = "scene not in benchmarks.scenes yet"
"""
SPH_IDS = ("hydrostatic-tank-sph-ci", "hydrostatic-tank-sph-coarse")
SECTIONS = ("What was run", "Metrics", "Time series and depth profiles", "Free-surface snapshots",
            "Error against run time", "Stability", "Missing")


def _make(*args) -> subprocess.CompletedProcess:
    make = shutil.which("make")
    if make is None:
        pytest.fail("GNU make is not installed (apt-get install -y make)", pytrace=False)
    return subprocess.run([make, *args], capture_output=True, text=True, timeout=900)


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    root = tmp_path_factory.mktemp("tiny")
    toml = root / "tiny.toml"
    toml.write_text(TINY)
    out = root / "results"
    # The source stamps are taken from a frozen copy of the sources, so that edits made
    # elsewhere in a shared checkout while this test runs do not count as "changed".
    frozen = root / "src"
    for solver in SOURCES:
        for f in source_files(solver):
            dest = frozen / f.relative_to(ROOT)
            dest.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(f, dest)
    mk = generate(load(str(toml)), out, spillbench=str(Path(sys.executable).parent / "spillbench"), root=frozen)
    targets = [str(out / i / "summary.json") for i in SPH_IDS]
    res = _make("-j2", "-f", str(mk), *targets)
    assert res.returncode == 0, res.stdout + res.stderr
    return toml, out, mk, targets, frozen


def test_make_runs_nothing_when_nothing_changed(tiny):
    toml, out, mk, targets, frozen = tiny
    generate(load(str(toml)), out, root=frozen)  # what `make ci` / `make bench` do first, every time
    assert _make("-q", "-f", str(mk), *targets).returncode == 0
    dry = _make("-n", "-f", str(mk), *targets)
    assert dry.returncode == 0 and "spillbench" not in dry.stdout and "rm -rf" not in dry.stdout, dry.stdout
    # the run that was never made is still due
    assert _make("-q", "-f", str(mk), str(out / "hydrostatic-tank-openfoam-ci" / "summary.json")).returncode == 1


@pytest.fixture(scope="module")
def report(tiny):
    out = tiny[1]
    page, twin = write_report(out)
    return out, page, twin


def _chromium_dom(page: Path) -> tuple[str, str]:
    if not Path(CHROMIUM).is_file():
        pytest.fail(f"{CHROMIUM} is missing: the report test renders the page in headless Chromium. "
                    f"Install it with `bash scripts/install_system_deps.sh` (make setup does; as root) "
                    f"or `sudo apt-get install -y chromium`.", pytrace=False)
    with tempfile.TemporaryDirectory() as profile:
        res = subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", "--dump-dom", page.resolve().as_uri()],
                             capture_output=True, text=True, timeout=180)
    assert res.returncode == 0, res.stderr[-2000:]
    return res.stdout, res.stderr


def test_report_opens_in_headless_chromium_with_every_section(report):
    out, page, _ = report
    dom, log = _chromium_dom(page)
    console = [ln for ln in log.splitlines() if "CONSOLE" in ln]
    assert not [ln for ln in console if re.search(r"Uncaught|Error", ln)], console
    m = re.search(r'<body data-images="(\d+)/(\d+)"', dom)
    assert m, "the page's load handler did not run (no data-images on <body>)"
    assert m.group(1) == m.group(2) and int(m.group(2)) >= 5, f"images loaded: {m.group(0)}"
    assert "image did not load: report_files" not in dom
    case = dom[dom.index('<section id="case-hydrostatic-tank">'):]
    case = case[:case.index("</section>")]
    for title in SECTIONS:
        assert f">{title}</h3>" in case, title
    assert "hydrostatic-tank-snapshots.png" in case and "hydrostatic-tank-cost.png" in case
    assert "pressure_error" in case and "surface_depth" in case
    assert "front_error" not in case and "gauge_H1_rms" not in case  # only the scene's own metrics
    # the OpenFOAM run of the matrix was not run: missing, and never a pass
    overview = dom[dom.index('<section id="overview">'):]
    overview = overview[:overview.index("</section>")]
    row = re.search(r"<tr><td>hydrostatic / tank</td><td>OpenFOAM</td>(.*?)</tr>", overview)
    assert row and 'class="missing">missing<' in row.group(1) and "pass" not in row.group(1), overview
    assert re.search(r"<tr><td>hydraulic-jump[^<]*</td><td>SPH</td><td class=\"missing\">missing<", overview)
    assert re.search(r"<tr><td>dam-break / lobovsky</td><td>SPH</td><td class=\"missing\">missing<", overview)


def test_markdown_twin_has_the_same_sections_and_its_images_exist(report):
    out, page, twin = report
    md = twin.read_text()
    for title in ("## Overview", "## hydrostatic / tank", "## hydraulic-jump", *(f"### {t}" for t in SECTIONS)):
        assert title in md, title
    images = re.findall(r"!\[[^\]]*\]\(([^)]+)\)", md)
    assert images and all((out / src).is_file() for src in images), images
    assert all(not Path(src).is_absolute() for src in images)
    assert "| hydrostatic / tank | OpenFOAM | **missing** |" in md
    assert "| hydrostatic / tank | SPH |" in md
    # the error against run time table has both resolutions of the SPH runs
    cost = md[md.index("### Error against run time"):md.index("### Stability")]
    assert "| pressure_error | SPH | ci |" in cost and "| pressure_error | SPH | coarse |" in cost


def test_changing_one_entry_reruns_only_that_run(tiny):
    toml, out, mk, targets, frozen = tiny
    toml.write_text(TINY.replace('resolution = "coarse"\nend_time = 0.05', 'resolution = "coarse"\nend_time = 0.04'))
    generate(load(str(toml)), out, root=frozen)
    assert _make("-q", "-f", str(mk), targets[0]).returncode == 0
    assert _make("-q", "-f", str(mk), targets[1]).returncode == 1


def test_a_tagged_run_is_its_own_case(tmp_path):
    """Runs that differ by their matrix tag (the tank layout of case 5, a stability
    variant) are separate cases, not more runs of the plain preset; a missing tagged run
    is missing in its own case."""
    import json

    from reports.collect import collect

    def run(rid, **kw):
        (tmp_path / rid).mkdir()
        (tmp_path / rid / "summary.json").write_text(json.dumps(
            {"scene": "hydraulic-jump", "preset": "case-5", "solver": "sph", "resolution": "ci",
             "stable": True, "metrics": {}, **kw}))

    base = {"scene": "hydraulic-jump", "preset": "case-5", "solver": "sph", "resolution": "ci"}
    (tmp_path / ".make").mkdir()
    (tmp_path / ".make" / "matrix.json").write_text(json.dumps({"name": "t", "planned": [], "runs": [
        {"id": "hydraulic-jump-case-5-sph-ci", "tag": "", **base},
        {"id": "hydraulic-jump-case-5-sph-ci-tank-adami", "tag": "tank-adami", **base},
        {"id": "hydraulic-jump-case-5-sph-ci-tank-dbc", "tag": "tank-dbc", **base}]}))
    run("hydraulic-jump-case-5-sph-ci")
    run("hydraulic-jump-case-5-sph-ci-tank-adami")
    cases = {c.key: c for c in collect(tmp_path).cases if c.scene == "hydraulic-jump" and c.preset == "case-5"}
    assert len(cases["hydraulic-jump-case-5"].runs) == 1
    assert len(cases["hydraulic-jump-case-5-tank-adami"].runs) == 1
    assert cases["hydraulic-jump-case-5-tank-adami"].title == "hydraulic-jump / case-5 (tank-adami)"
    dbc = cases["hydraulic-jump-case-5-tank-dbc"]
    assert not dbc.runs and [m.solver for m in dbc.missing] == ["sph"]


def test_an_extra_spacing_joins_the_untagged_case_as_a_resolution_of_its_own(tmp_path):
    """A matrix run with its own dp and ``variant = ""`` (the spillway at 4 particles
    across d1, between ci and coarse) is one more resolution of the plain case, labelled
    by its spacing, so the error-against-run-time plot and the SPH-OpenFOAM pairs get a
    third point; a run at its resolution's own spacing keeps the resolution's name."""
    import json

    from benchmarks.matrix import load
    from reports.collect import collect

    toml = tmp_path / "m.toml"
    toml.write_text('[[run]]\nscene = "spillway-chute"\nsolver = "sph"\nresolution = "ci"\n'
                    'dp = 0.00677\ntag = "4-per-d1"\nvariant = ""\n\n'
                    '[[run]]\nscene = "spillway-chute"\nsolver = "sph"\nresolution = "ci"\n'
                    'tag = "other"\n')
    runs = load(str(toml)).runs
    assert [r.case_variant for r in runs] == ["", "other"]

    out = tmp_path / "res"
    params = {"hd": 0.095578, "head": 0.0, "crest_height": 0.22, "slope": 0.8,
              "discharge_coefficient": 2.18, "reservoir_length": 0.0, "end_time": 4.0, "window": 1.5}
    for rid, dp in (("spillway-chute-vattenfall-sph-ci", 0.009025005839441944),
                    ("spillway-chute-vattenfall-sph-ci-4-per-d1", 0.00677)):
        (out / rid).mkdir(parents=True)
        (out / rid / "summary.json").write_text(json.dumps(
            {"scene": "spillway-chute", "preset": "vattenfall", "solver": "sph", "resolution": "ci",
             "dp": dp, "stable": True, "metrics": {},
             "parameters": {"scene_parameters": params}}))
    base = {"scene": "spillway-chute", "preset": "vattenfall", "solver": "sph", "resolution": "ci"}
    (out / ".make").mkdir()
    (out / ".make" / "matrix.json").write_text(json.dumps({"name": "t", "planned": [], "runs": [
        {"id": "spillway-chute-vattenfall-sph-ci", "tag": "", "variant": "", **base},
        {"id": "spillway-chute-vattenfall-sph-ci-4-per-d1", "tag": "4-per-d1", "variant": "", **base}]}))
    cases = {c.key: c for c in collect(out).cases if c.scene == "spillway-chute"}
    assert "spillway-chute-vattenfall-4-per-d1" not in cases
    plain = cases["spillway-chute-vattenfall"]
    assert plain.resolutions() == ["ci", "dp 6.77 mm"]
