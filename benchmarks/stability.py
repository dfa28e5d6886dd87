"""The stability table: every run of a stability matrix (``benchmarks/matrices/stability.toml``)
as stable (with its monitors' maxima) or unstable (with the named cause, the time and
place it started, and its last good state), and what it cost.

    python -m benchmarks.stability results/stability [--matrix stability]

writes ``<folder>/stability.md`` and ``<folder>/stability.json`` from the runs'
summary.json files (the report reads them; this module runs nothing).

A run that reached its end time is *stable* when its monitors stay within the bounds of
issue 6 (`SPH_BOUNDS`, `FOAM_BOUNDS`): SPH: largest fluid density deviation below 1 %,
no particle escaped or through a wall, mechanical energy bounded (it grew by at most
1 % of M0 g H, see `sph.energy`); interFoam: alpha.water within [0, 1] to 1e-3. A run
that reached its end with a monitor past a bound is listed as *completed, monitors out
of bounds*, naming them. float32 and float64 runs of the same case are compared probe
by probe under the table.
"""
from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from benchmarks.matrix import load, load_matrix
from benchmarks.summary import read_summary
from geometry.series import atomic_write, read_series

SPH_BOUNDS = {"max_density_deviation": 0.01, "max_escaped": 0, "max_through_wall": 0,
              "max_energy_growth": 0.01}
FOAM_ALPHA_SLACK = 1e-3


def _out_of_bounds(s: dict) -> list[str]:
    m = s.get("monitors") or {}
    bad = []
    if s["solver"] == "sph":
        for key, bound in SPH_BOUNDS.items():
            v = m.get(key)
            if v is not None and not v <= bound:
                bad.append(f"{key} {_fmt(v)} > {_fmt(bound)}")
    else:
        lo, hi = m.get("alpha_min"), m.get("alpha_max")
        if lo is not None and lo < -FOAM_ALPHA_SLACK:
            bad.append(f"alpha_min {_fmt(lo)} < {-FOAM_ALPHA_SLACK:g}")
        if hi is not None and hi > 1 + FOAM_ALPHA_SLACK:
            bad.append(f"alpha_max {_fmt(hi)} > {1 + FOAM_ALPHA_SLACK:g}")
    return bad


def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool):
        return str(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else f"{v:.3g}"
    return str(v)


def nonfinite_values(folder: Path) -> int | None:
    """Number of NaN/Inf values in the run's probe series (None: no series)."""
    for name in ("probes.csv", "probes.csv.partial"):
        if (folder / name).exists():
            _, t, cols = read_series(folder / name)
            return int(sum(np.count_nonzero(~np.isfinite(c)) for c in cols.values())
                       + np.count_nonzero(~np.isfinite(t)))
    return None


def case_row(run_id: str, s: dict | None, folder: Path | None = None) -> dict:
    """One row of the table (a dict, also what stability.json holds)."""
    if s is None:
        return {"id": run_id, "outcome": "missing"}
    m = s.get("monitors") or {}
    row = {"id": run_id, "solver": s["solver"], "settings": (s.get("parameters") or {}).get("overrides", {}),
           "end_time": (s.get("parameters") or {}).get("end_time"), "t_end": s.get("t_end"),
           "wall_time_s": s.get("wall_time_s"), "n_steps": s.get("n_steps"),
           "size": s.get("n_particles", s.get("n_cells")), "monitors": m,
           "nonfinite_probe_values": None if folder is None else nonfinite_values(folder)}
    if s.get("stable"):
        bad = _out_of_bounds(s)
        row["outcome"] = "stable" if not bad else "completed, monitors out of bounds"
        row["cause"] = "; ".join(bad) or None
    else:
        row["outcome"] = "unstable"
        row["cause"] = s.get("cause")
        row["where"] = s.get("where") or {}
        lg = (s.get("files") or {}).get("last_good")
        row["last_good"] = (lg if lg and (folder is None or (folder / lg).exists())
                            else "none: the first check failed")
    return row


def _monitor_text(row: dict) -> str:
    m = row.get("monitors") or {}
    if row.get("solver") == "sph":
        keys = [("rho dev", "max_density_deviation"), ("escaped", "max_escaped"),
                ("through wall", "max_through_wall"), ("removed from walls", "removed_through_wall"),
                ("energy growth", "max_energy_growth"),
                ("mass error", "max_mass_error"), ("bed p noise", "max_bed_pressure_noise"),
                ("min dt", "min_dt")]
    else:
        keys = [("max Co", "max_courant"), ("continuity", "max_continuity_error"),
                ("cumulative", "cumulative_continuity_error"), ("alpha min", "alpha_min"),
                ("alpha max", "alpha_max")]
    return ", ".join(f"{label} {_fmt(m.get(k))}" for label, k in keys if k in m)


def _where_text(row: dict) -> str:
    w = row.get("where") or {}
    if not w:
        return ""
    pos = w.get("position")
    text = f"particle {w.get('particle')}" if "particle" in w else ""
    if pos:
        text += " at (" + ", ".join(f"{v:.4g}" for v in pos) + ") m"
    return text


def float_precision_notes(folder: Path, ids: list[str]) -> list[str]:
    """float32 against float64 runs of one case: the largest probe difference."""
    notes = []
    for rid in ids:
        if not rid.endswith("-float32"):
            continue
        ref = rid[: -len("float32")] + "float64"
        a, b = folder / rid / "probes.csv", folder / ref / "probes.csv"
        if not (a.exists() and b.exists()):
            continue
        _, ta, ca = read_series(a)
        _, tb, cb = read_series(b)
        k = min(ta.size, tb.size)
        depth = [c for c in ca if c in cb and not c.startswith("P")]
        if not depth or k == 0:
            continue
        diff = max(float(np.nanmax(np.abs(ca[c][:k] - cb[c][:k]))) for c in depth)
        scale = max(float(np.nanmax(np.abs(cb[c][:k]))) for c in depth)
        notes.append(f"{rid} vs {ref}: largest depth difference over {len(depth)} depth columns and "
                     f"{k} times {diff:.3g} m ({diff / scale:.2%} of the largest depth {scale:.3g} m)")
    return notes


def write_stability_table(folder: Path, matrix: str = "stability") -> Path:
    folder = Path(folder)
    ids = [r.id for r in load_matrix(matrix)]
    rows = []
    for rid in ids:
        path = folder / rid / "summary.json"
        rows.append(case_row(rid, read_summary(folder / rid) if path.exists() else None, folder / rid))
    lines = ["| case | outcome | cause / bounds exceeded | t reached [s] | where | last good state | "
             "monitors (maxima) | NaN/Inf in probes | size | steps | wall [s] |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        if r["outcome"] == "missing":
            lines.append(f"| {r['id']} | missing | | | | | | | | | |")
            continue
        cause = (r.get("cause") or "").replace("|", "/")
        lines.append(f"| {r['id']} | {r['outcome']} | {cause} | {_fmt(r.get('t_end'))} | {_where_text(r)} | "
                     f"{r.get('last_good') or ''} | {_monitor_text(r)} | {_fmt(r.get('nonfinite_probe_values'))} | "
                     f"{r.get('size')} | "
                     f"{r.get('n_steps')} | {_fmt(r.get('wall_time_s'))} |")
    total = sum(r.get("wall_time_s") or 0.0 for r in rows)
    lines.append(f"\nTotal wall time: {total:.1f} s. Stable means: reached the end time with "
                 f"SPH density deviation < 1 %, no escaped or through-wall particles, energy growth "
                 f"<= 1 % of M0 g H; interFoam alpha.water within [0, 1] to {FOAM_ALPHA_SLACK:g}.")
    notes = float_precision_notes(folder, ids)
    notes += [f"planned, not run here: {p.scene} ({p.preset or 'default preset'}) {p.solver}: {p.note}"
              for p in load(matrix).planned]
    if notes:
        lines += [""] + [f"- {n}" for n in notes]
    md = folder / "stability.md"
    atomic_write(md, lambda fh: fh.write("\n".join(lines) + "\n"))
    atomic_write(folder / "stability.json",
                 lambda fh: fh.write(json.dumps({"cases": rows, "notes": notes}, indent=2, default=str) + "\n"))
    return md


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="python -m benchmarks.stability")
    p.add_argument("folder")
    p.add_argument("--matrix", default="stability")
    a = p.parse_args(argv)
    print(write_stability_table(Path(a.folder), a.matrix))
    return 0


if __name__ == "__main__":
    sys.exit(main())
