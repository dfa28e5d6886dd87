"""``python -m reports RESULTS [--out DIR]``: the comparison report of every
summary.json under RESULTS: ``report.html`` and its Markdown twin ``report.md``, with
the figures in ``report_files/`` beside them (referenced relatively), in DIR (default
RESULTS). `reports.build` says what is in it.
"""
from __future__ import annotations

import argparse
import shutil
import sys
import time
from pathlib import Path

from geometry.series import atomic_write
from reports import html, markdown
from reports.build import FILES, build
from reports.collect import collect


def write_report(results_dir: Path, out_dir: Path | None = None) -> tuple[Path, Path]:
    """Build the report of ``results_dir``; return (report.html, report.md)."""
    results_dir = Path(results_dir)
    out = Path(out_dir) if out_dir else results_dir
    out.mkdir(parents=True, exist_ok=True)
    files = out / FILES
    if files.exists():  # figures of runs that are gone must not linger
        shutil.rmtree(files)
    files.mkdir()
    results = collect(results_dir)
    doc = build(results, files)
    page, twin = out / "report.html", out / "report.md"
    atomic_write(page, lambda fh: fh.write(html.render(doc)))
    atomic_write(twin, lambda fh: fh.write(markdown.render(doc)))
    return page, twin


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m reports", description=__doc__.splitlines()[0])
    p.add_argument("results", nargs="?", default="results")
    p.add_argument("--out", default=None, help="folder for report.html, report.md, report_files/")
    a = p.parse_args(sys.argv[1:] if argv is None else argv)
    root = Path(a.results)
    if not root.is_dir():
        print(f"reports: error: results={str(root)!r} is not allowed: an existing folder of runs", file=sys.stderr)
        return 2
    t0 = time.perf_counter()
    page, twin = write_report(root, a.out)
    print(f"report: {page} and {twin} ({time.perf_counter() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
