"""summary.json: the one record of a run that the matrix, the report and the tests read.

Fields (stable; documented in the README): scene, solver, preset, resolution, dp,
parameters (every resolved scene and solver value), n_particles | n_cells, n_steps,
wall_time_s, cpu_time_s, compile_time_s, peak_memory_mb, particle_steps_per_s, stable,
cause (when unstable), where, monitors, metrics {name: {value, reference, error, unit,
tolerance, passed}}, files, versions, machine (platform, processor, cpu_model,
cpu_count, threads), started, finished.
"""
from __future__ import annotations

import json
import os
import platform
import sys
import time
from importlib import metadata
from pathlib import Path

from benchmarks.metrics import Metric
from geometry.series import atomic_write

SUMMARY = "summary.json"


def versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for dist in ("spillbench", "numpy", "numba", "gmsh", "foamlib"):
        try:
            out[dist] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            out[dist] = "not installed"
    return out


def machine() -> dict:
    return {"platform": platform.platform(), "processor": platform.processor() or platform.machine(),
            "cpu_model": cpu_model(), "cpu_count": os.cpu_count(), "threads": _threads()}


def cpu_model() -> str:
    """The CPU's model name (Linux: /proc/cpuinfo), else platform.processor()."""
    try:
        with open("/proc/cpuinfo", encoding="utf-8", errors="replace") as fh:
            for line in fh:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def _threads() -> int:
    if "numba" in sys.modules:
        import numba

        return int(numba.get_num_threads())
    return int(os.environ.get("NUMBA_NUM_THREADS", os.cpu_count() or 1))


def now() -> str:
    return time.strftime("%Y-%m-%dT%H:%M:%S%z")


def write_summary(out_dir: Path, record: dict, metrics: dict[str, Metric]) -> Path:
    """Write ``out_dir/summary.json`` atomically and return its path."""
    body = dict(record)
    body["metrics"] = {name: m.to_dict() for name, m in metrics.items()}
    body.setdefault("versions", versions())
    body.setdefault("machine", machine())
    text = json.dumps(body, indent=2, allow_nan=True, default=str)
    path = Path(out_dir) / SUMMARY
    atomic_write(path, lambda fh: fh.write(text + "\n"))
    return path


def read_summary(out_dir: Path) -> dict:
    return json.loads((Path(out_dir) / SUMMARY).read_text(encoding="utf-8"))
