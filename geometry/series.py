"""Probe-series file format, shared by both solvers (ground layer).

A series is a table: the first column ``t`` [s], then one column per probe quantity,
named ``<probe>`` (a gauge, a section, a sensor) or ``<probe>:<station index>`` (one
station of a `DepthProfile`; see `profile_columns`). On disk it is a CSV file::

    # format: spillbench-series 1
    # scene: dam_break_lobovsky
    # solver: sph
    # quantity: depth
    # unit: m
    # probes: [{"type": "DepthGauge", "name": "H1", "x": 0.3, "z_bed": 0.0, "z_top": 0.6}]
    t,H1,H2
    0.0,0.3,0.0
    0.001,0.29999,0.0

* Header comment block: ``# key: value`` lines. A value that is a plain one-line string
  is written as it is; anything else (numbers, lists, dicts, probe dataclasses, and
  strings that would read back as something else) as JSON on one line. `read_series`
  returns the same dict (JSON values decoded; the ``format`` line is checked and left
  out). Keys: letters, digits, ``_ . -``.
* Then the header row of column names, then one row per time, comma-separated.
* Numbers are written as Python's ``repr(float)``: the shortest decimal string that
  reads back to the same float64 bit-for-bit (``0.1``, not ``0.10000000000000001``;
  as exact as ``'%.17g'``, and shorter); NaN and infinities as ``nan``, ``inf``,
  ``-inf``. t is strictly increasing.

Writes are atomic (`write_series`: temporary file in the same folder, fsync, then
``os.replace``), so a file under its final name is always complete. The one exception is
`SeriesWriter`, which appends row by row while a run measures, to ``<name>.partial``:
an interrupted run keeps what it had measured there (readable with `read_series`; a
torn last row is dropped), and `SeriesWriter.close` rewrites the completed series
atomically under the final name and removes the partial file.
"""
from __future__ import annotations

import contextlib
import dataclasses
import json
import os
import re
import tempfile
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any, TextIO

import numpy as np

from geometry.probes import DepthGauge, DepthProfile, FlowSection, PressureSensor, Probe, VelocityProfile

FORMAT = "spillbench-series 1"
NUMBER_FORMAT = "repr"  # shortest round-trip decimal of each float64
PARTIAL_SUFFIX = ".partial"
_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_.\-]*$")
_PROBE_TYPES = {c.__name__: c for c in (DepthGauge, DepthProfile, FlowSection, PressureSensor,
                                         VelocityProfile)}


# --------------------------------------------------------------------------------------
# Probes <-> JSON
# --------------------------------------------------------------------------------------
def probe_to_dict(probe: Probe) -> dict:
    """``{"type": <class name>, **fields}`` for a probe dataclass of `geometry.probes`."""
    return {"type": type(probe).__name__, **dataclasses.asdict(probe)}


def probe_from_dict(d: Mapping) -> Probe:
    """Inverse of `probe_to_dict`."""
    fields = dict(d)
    kind = fields.pop("type", None)
    if kind not in _PROBE_TYPES:
        raise ValueError(f"unknown probe type {kind!r}; known: {sorted(_PROBE_TYPES)}")
    return _PROBE_TYPES[kind](**fields)


def probes_from_meta(meta: Mapping) -> tuple[Probe, ...]:
    """The probes recorded under ``meta["probes"]`` as dataclasses (empty if none)."""
    return tuple(probe_from_dict(d) for d in meta.get("probes", ()))


def _json_default(obj: Any):
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {"type": type(obj).__name__, **dataclasses.asdict(obj)}
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"cannot write {type(obj).__name__} into a series header")


# --------------------------------------------------------------------------------------
# Header and columns
# --------------------------------------------------------------------------------------
def _encode_value(value: Any) -> str:
    if isinstance(value, str) and value and value == value.strip() and "\n" not in value and "\r" not in value:
        try:
            json.loads(value)
        except ValueError:
            return value  # a plain string that cannot be mistaken for JSON
    return json.dumps(value, default=_json_default, allow_nan=True, separators=(", ", ": "))


def _decode_value(text: str) -> Any:
    try:
        return json.loads(text)
    except ValueError:
        return text


def _header_lines(meta: Mapping[str, Any]) -> list[str]:
    lines = [f"# format: {FORMAT}"]
    for key, value in meta.items():
        if not isinstance(key, str) or not _KEY.match(key) or key == "format":
            raise ValueError(f"bad series meta key {key!r}: letters, digits, _ . - ('format' is reserved)")
        lines.append(f"# {key}: {_encode_value(value)}")
    return lines


def _check_names(names: Iterable[str]) -> list[str]:
    names = list(names)
    for n in names:
        if not isinstance(n, str) or not n or n != n.strip() or any(c in n for c in ',\n\r#"'):
            raise ValueError(f"bad column name {n!r}: non-empty, no commas, quotes, '#' or newlines")
        if n == "t":
            raise ValueError("column name 't' is reserved for time")
    if len(set(names)) != len(names):
        raise ValueError(f"duplicate column names in {names}")
    return names


def profile_columns(probe_name: str, values) -> dict[str, np.ndarray]:
    """Columns ``<probe>:0 .. <probe>:n-1`` of a profile, values shape (n_times, n_stations)."""
    values = np.asarray(values, dtype=float)
    if values.ndim != 2:
        raise ValueError(f"profile values must be (n_times, n_stations), got {values.shape}")
    return {f"{probe_name}:{i}": values[:, i] for i in range(values.shape[1])}


def profile_from_columns(columns: Mapping[str, np.ndarray], probe_name: str) -> np.ndarray:
    """Array (n_times, n_stations) of the ``<probe>:<i>`` columns, stations in index order."""
    prefix = probe_name + ":"
    idx = sorted(int(k[len(prefix):]) for k in columns if k.startswith(prefix) and k[len(prefix):].isdigit())
    if not idx:
        raise KeyError(f"no profile columns '{prefix}<i>' in the series")
    if idx != list(range(len(idx))):
        raise ValueError(f"profile {probe_name!r} has station indices {idx}, expected 0..{len(idx) - 1}")
    return np.column_stack([columns[f"{prefix}{i}"] for i in idx])


def _format_row(values: Iterable[float]) -> str:
    return ",".join(repr(float(v)) for v in values) + "\n"


# --------------------------------------------------------------------------------------
# Atomic write / read
# --------------------------------------------------------------------------------------
def atomic_write(path: str | os.PathLike, write: Callable[[TextIO], None], *,
                 binary: bool = False) -> Path:
    """Write a file atomically: `write(f)` fills a temporary file in the same folder
    (text, or bytes with `binary`), which is fsynced and then renamed over `path`
    (os.replace). On any error the temporary file is removed and `path` is left as it
    was."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with (os.fdopen(fd, "wb") if binary else os.fdopen(fd, "w", encoding="utf-8", newline="\n")) as f:
            write(f)
            f.flush()
            os.fsync(f.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    return path


def _as_table(t, columns: Mapping[str, Any]) -> tuple[np.ndarray, list[str], np.ndarray]:
    t = np.asarray(t, dtype=float)
    if t.ndim != 1:
        raise ValueError(f"t must be 1-D, got shape {t.shape}")
    if not np.all(np.isfinite(t)) or (t.size > 1 and not np.all(np.diff(t) > 0)):
        raise ValueError("t must be finite and strictly increasing")
    names = _check_names(columns)
    cols = [np.asarray(columns[n], dtype=float) for n in names]
    for n, c in zip(names, cols):
        if c.shape != t.shape:
            raise ValueError(f"column {n!r} has shape {c.shape}, t has {t.shape}")
    return t, names, np.column_stack([t, *cols]) if t.size else np.empty((0, 1 + len(names)))


def write_series(path: str | os.PathLike, t, columns: Mapping[str, Any], meta: Mapping[str, Any]) -> Path:
    """Write a probe series atomically (see the module docstring for the format).

    `columns` maps column names (``<probe>`` or ``<probe>:<i>``) to 1-D arrays of len(t),
    in the order they are to appear; `meta` is the header (scene, solver, quantity,
    unit, probes, ...). Returns the path written.
    """
    t, names, table = _as_table(t, columns)
    header = _header_lines(meta)

    def fill(f: TextIO) -> None:
        f.write("\n".join(header) + "\n")
        f.write(",".join(["t", *names]) + "\n")
        for row in table:
            f.write(_format_row(row))

    return atomic_write(path, fill)


def read_series(path: str | os.PathLike) -> tuple[dict, np.ndarray, dict[str, np.ndarray]]:
    """Read a probe series: ``(meta, t, columns)``; columns keep the file's order.

    A last row without its newline (a run killed while appending to a ``.partial``
    file) is dropped with a warning; any other malformed row raises ValueError.
    """
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    lines = text.split("\n")
    if lines and lines[-1] == "":
        lines.pop()  # the final newline
    elif lines:
        warnings.warn(f"{path}: last line has no newline (torn write); dropped: {lines[-1]!r}")
        lines.pop()
    meta: dict[str, Any] = {}
    i = 0
    while i < len(lines) and lines[i].startswith("#"):
        key, sep, value = lines[i][1:].strip().partition(":")
        if not sep:
            raise ValueError(f"{path}:{i + 1}: header line is not '# key: value'")
        key, value = key.strip(), value.strip()
        if key == "format":
            if value != FORMAT:
                raise ValueError(f"{path}: format {value!r}, this reader knows {FORMAT!r}")
        else:
            meta[key] = _decode_value(value)
        i += 1
    if i == 0 or not lines[0].startswith("# format:"):
        raise ValueError(f"{path}: not a spillbench series (no '# format: {FORMAT}' line)")
    if i >= len(lines):
        raise ValueError(f"{path}: no header row")
    names = lines[i].split(",")
    if names[0] != "t":
        raise ValueError(f"{path}:{i + 1}: the first column must be 't', got {names[0]!r}")
    body = lines[i + 1:]
    if body:
        table = np.loadtxt(body, delimiter=",", ndmin=2, dtype=float)
        if table.shape[1] != len(names):
            raise ValueError(f"{path}: rows have {table.shape[1]} fields, header has {len(names)}")
    else:
        table = np.empty((0, len(names)))
    return meta, table[:, 0].copy(), {n: table[:, k].copy() for k, n in enumerate(names[1:], start=1)}


# --------------------------------------------------------------------------------------
# Incremental writer
# --------------------------------------------------------------------------------------
class SeriesWriter:
    """Append one row per output time while a run measures.

    Rows go to ``<path>.partial`` and are flushed after every row (not fsynced unless
    ``fsync=True``), so an interrupted process leaves everything it had measured there;
    this file is the one exception to the project's atomic writes, and its name says it
    is not complete. `close()` (called by ``with`` on a normal exit) rewrites the
    completed series atomically to `path` and deletes the partial file; leaving a
    ``with`` block by an exception calls `abort()`, which keeps the partial file and
    leaves `path` untouched (an older complete file there stays as it was).
    """

    def __init__(self, path: str | os.PathLike, names: Sequence[str], meta: Mapping[str, Any], *, fsync: bool = False):
        self.path = Path(path)
        self.partial_path = self.path.with_name(self.path.name + PARTIAL_SUFFIX)
        self.names = tuple(_check_names(names))
        self._fsync = fsync
        self._last_t = -np.inf
        self.rows = 0
        header = _header_lines(meta)
        self.partial_path.parent.mkdir(parents=True, exist_ok=True)
        self._f: TextIO | None = open(self.partial_path, "w", encoding="utf-8", newline="\n")
        self._f.write("\n".join(header) + "\n" + ",".join(["t", *self.names]) + "\n")
        self._flush()

    def _flush(self) -> None:
        self._f.flush()
        if self._fsync:
            os.fsync(self._f.fileno())

    def append(self, t: float, values: Mapping[str, float] | Sequence[float]) -> None:
        """Append the row at time t; `values` by column name or in column order."""
        if self._f is None:
            raise ValueError(f"SeriesWriter for {self.path} is closed")
        t = float(t)
        if not (np.isfinite(t) and t > self._last_t):
            raise ValueError(f"t = {t!r} must be finite and after the last row's t = {self._last_t!r}")
        if isinstance(values, Mapping):
            extra = set(values) - set(self.names)
            if extra:
                raise KeyError(f"unknown columns {sorted(extra)}; the writer has {list(self.names)}")
            row = [float(values[n]) for n in self.names]  # KeyError names a missing column
        else:
            row = [float(v) for v in values]
            if len(row) != len(self.names):
                raise ValueError(f"{len(row)} values for {len(self.names)} columns")
        self._f.write(_format_row([t, *row]))
        self._flush()
        self._last_t = t
        self.rows += 1

    def abort(self) -> Path:
        """Stop writing; keep ``<path>.partial`` as the record of an incomplete run."""
        if self._f is not None:
            self._f.close()
            self._f = None
        return self.partial_path

    def close(self) -> Path:
        """Publish the completed series atomically under `path`; remove the partial file."""
        if self._f is None:
            if self.path.exists() and not self.partial_path.exists():
                return self.path  # already closed
            raise ValueError(f"SeriesWriter for {self.path} was aborted; the partial file stays")
        self._f.close()
        self._f = None
        meta, t, columns = read_series(self.partial_path)
        write_series(self.path, t, columns, meta)
        self.partial_path.unlink()
        return self.path

    def __enter__(self) -> "SeriesWriter":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()
