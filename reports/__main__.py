"""``python -m reports RESULTS``: a run table (Markdown) from every summary.json under
RESULTS. The full comparison report (plots, renders, HTML) is built on this in issue 5;
until then this is the report: what ran, what it cost, which metrics passed.
"""
from __future__ import annotations

import json
import sys
from pathlib import Path

from benchmarks.matrix import fmt_value
from geometry.series import atomic_write


def collect(root: Path) -> list[dict]:
    runs = []
    for path in sorted(root.rglob("summary.json")):
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError) as err:
            data = {"scene": "?", "solver": "?", "error": f"unreadable summary: {err}"}
        data["_folder"] = str(path.parent.relative_to(root))
        runs.append(data)
    return runs


def markdown(runs: list[dict]) -> str:
    lines = ["# spillbench results", "",
             "| run | scene | solver | resolution | stable | particles / cells | steps | wall [s] | metric | value | reference | tolerance | passed |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in runs:
        head = [r["_folder"], r.get("scene", "?"), r.get("solver", "?"), r.get("resolution", ""),
                fmt_value(r.get("stable")) if r.get("stable") is not False else f"no: {r.get('cause')}",
                fmt_value(r.get("n_particles", r.get("n_cells"))), fmt_value(r.get("n_steps")), fmt_value(r.get("wall_time_s"))]
        metrics = r.get("metrics") or {}
        if not metrics:
            lines.append("| " + " | ".join(head + ["(none)", "", "", "", ""]) + " |")
        for k, (name, m) in enumerate(metrics.items()):
            cells = (head if k == 0 else [""] * len(head)) + [
                name, fmt_value(m.get("value")), fmt_value(m.get("reference")), fmt_value(m.get("tolerance")), fmt_value(m.get("passed"))]
            lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    root = Path(argv[0] if argv else "results")
    if not root.is_dir():
        print(f"reports: error: results={str(root)!r} is not allowed: an existing folder of runs", file=sys.stderr)
        return 2
    runs = collect(root)
    out = root / "report.md"
    atomic_write(out, lambda fh: fh.write(markdown(runs)))
    print(f"report: {len(runs)} runs -> {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
