"""Checkpoints of an SPH run: the whole solver state at an output time, so that a run
killed at any moment (SIGKILL, a lost machine) resumes and ends bit for bit as if it
had never stopped.

File ``<out>/checkpoint.npz``, a plain numpy ``.npz`` (no pickle; ``np.load`` opens it):

* ``header``: one JSON string: ``format`` ("spillbench-checkpoint"), ``version``,
  ``fingerprint`` (what must match for a run to resume from it: the solver
  configuration, the output interval, the scene, the particle count and a hash of the
  initial particle lattice), the scalars of the run loop (``t``, ``steps``, ``k`` the
  output index just completed, ``n`` the active particles), the VTK ``frames`` written so
  far, the ``monitors`` so far, ``wall_time_s`` spent before, and ``sha256``: the
  checksum of every other member (name, dtype, shape and bytes, in name order);
* ``state.<name>``: every array of the `ParticleState` except the reorder scratch
  (``scratch_*``), all N entries (escaped particles sit past ``n``): positions,
  velocities, densities, masses, kinds, bodies, the Verlet previous step, SPS stress,
  and the per-step work arrays too, so the restored state is the saved one byte for byte;
* ``body.<i>``: the four body arrays (prescribed velocity, travel, distance moved so far,
  current velocity);
* ``series.<name>``: the rows of each series written so far (``probes``, ``monitors``),
  float64 (n_rows, 1 + n_columns), so the resumed run rewrites them exactly.

A checkpoint is written atomically (temporary file in the same folder, fsync, rename,
fsync of the folder), so ``checkpoint.npz`` is always a complete older or newer one.
`read_checkpoint` rejects a file that is missing, truncated, not a checkpoint, of another
version, whose checksum fails or whose fingerprint differs from the run's, with
`CheckpointError` (a one-line message naming the file and what is wrong).

The solver is deterministic for a fixed thread count (gather loops over particles, no
atomics; the time-step reductions are min/max), so a resumed run reproduces the
uninterrupted one bitwise when both use the same ``NUMBA_NUM_THREADS``
(`tests/test_checkpoint.py` checks it with a SIGKILL).

This module imports numpy only (no numba), so the command line can check a checkpoint
before anything is compiled.
"""
from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import time
import zipfile
from pathlib import Path

import numpy as np

from geometry.series import atomic_write

FORMAT = "spillbench-checkpoint"
VERSION = 1
FILE_NAME = "checkpoint.npz"
DEFAULT_INTERVAL_S = 60.0  # wall-clock seconds between checkpoints


class CheckpointError(ValueError):
    """A checkpoint that cannot be used: the message is one line naming file and fault."""


def checkpoint_path(out_dir: str | os.PathLike) -> Path:
    return Path(out_dir) / FILE_NAME


def fingerprint(config, output_interval: float, **extra) -> dict:
    """What a resumed run must share with the checkpointed one: the solver configuration
    (``config.to_dict()``), the output interval (the output times are k * interval) and
    `extra` (scene, particle count, lattice hash, where known). JSON-normalised."""
    fp = {"solver": config.to_dict(), "output_interval": float(output_interval), **extra}
    return json.loads(json.dumps(fp, sort_keys=True, default=str))


def lattice_hash(pos: np.ndarray, kind: np.ndarray) -> str:
    """sha256 of the initial particle positions and kinds (a scene's particle lattice)."""
    h = hashlib.sha256()
    for a in (np.ascontiguousarray(pos, dtype=np.float64), np.ascontiguousarray(kind, dtype=np.int8)):
        h.update(a.tobytes())
    return h.hexdigest()


def _checksum(arrays: dict[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(f"{name}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def write_checkpoint(path: str | os.PathLike, *, header: dict, state_arrays: dict[str, np.ndarray],
                     bodies, series: dict[str, np.ndarray]) -> float:
    """Write a checkpoint atomically; returns the seconds it took."""
    t0 = time.perf_counter()
    path = Path(path)
    arrays: dict[str, np.ndarray] = {}
    for name, a in state_arrays.items():
        if not name.startswith("scratch"):
            arrays[f"state.{name}"] = np.asarray(a)
    for i, a in enumerate(bodies):
        arrays[f"body.{i}"] = np.asarray(a)
    for name, rows in series.items():
        arrays[f"series.{name}"] = np.asarray(rows, dtype=np.float64)
    head = {"format": FORMAT, "version": VERSION, **header, "sha256": _checksum(arrays)}
    text = json.dumps(head, sort_keys=True, allow_nan=True)
    atomic_write(path, lambda fh: np.savez(fh, header=np.array(text), **arrays), binary=True)
    with contextlib.suppress(OSError):  # make the rename itself durable
        dfd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    return time.perf_counter() - t0


class Checkpoint:
    """A checkpoint read back and verified: `header` (dict), `state` {name: array},
    `bodies` (list of 4 arrays), `series` {name: rows}."""

    def __init__(self, path: Path, header: dict, state: dict, bodies: list, series: dict):
        self.path, self.header, self.state, self.bodies, self.series = path, header, state, bodies, series


def read_checkpoint(path: str | os.PathLike, expect: dict | None = None) -> Checkpoint:
    """Read and verify a checkpoint; `expect` is (part of) the run's `fingerprint`, and
    every key it has must match. CheckpointError (one line) on any fault."""
    path = Path(path)
    where = f"checkpoint {str(path)!r}"
    if not path.is_file():
        raise CheckpointError(f"--resume: no checkpoint in {str(path.parent)!r} ({FILE_NAME} is missing): "
                              "nothing to resume (a run deletes its checkpoint when it finishes)")
    try:
        raw = path.read_bytes()
        with np.load(io.BytesIO(raw), allow_pickle=False) as z:
            members = {k: z[k] for k in z.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError) as err:
        msg = str(err).splitlines()[0] if str(err) else type(err).__name__
        raise CheckpointError(f"{where} is corrupt or truncated (cannot read it as .npz: {msg}); "
                              "delete it to start over") from None
    if "header" not in members:
        raise CheckpointError(f"{where} is not a spillbench checkpoint (no header)")
    try:
        header = json.loads(str(members.pop("header")))
    except ValueError:
        raise CheckpointError(f"{where} has a corrupt header (not JSON)") from None
    if not isinstance(header, dict) or header.get("format") != FORMAT:
        raise CheckpointError(f"{where} is not a spillbench checkpoint (format "
                              f"{header.get('format') if isinstance(header, dict) else header!r})")
    if header.get("version") != VERSION:
        raise CheckpointError(f"{where} has version {header.get('version')!r}; this spillbench "
                              f"reads version {VERSION}")
    if header.get("sha256") != _checksum(members):
        raise CheckpointError(f"{where} is corrupt: its checksum does not match its contents; "
                              "delete it to start over")
    if expect:
        _check_fingerprint(where, header.get("fingerprint", {}), expect)
    state = {k[len("state."):]: v for k, v in members.items() if k.startswith("state.")}
    bodies = [members[f"body.{i}"] for i in range(sum(k.startswith("body.") for k in members))]
    series = {k[len("series."):]: v for k, v in members.items() if k.startswith("series.")}
    return Checkpoint(path, header, state, bodies, series)


def _check_fingerprint(where: str, have: dict, expect: dict, prefix: str = "") -> None:
    for key, want in expect.items():
        got = have.get(key, "<absent>") if isinstance(have, dict) else "<absent>"
        if isinstance(want, dict) and isinstance(got, dict):
            _check_fingerprint(where, got, want, prefix + key + ".")
        elif got != want:
            raise CheckpointError(f"{where} was written with {prefix}{key}={got!r}, this run has "
                                  f"{prefix}{key}={want!r}: resume with the same scene and settings "
                                  "(or delete the checkpoint)")


class Checkpointer:
    """The run loop's side of checkpoints: keeps the rows of the series written so far,
    decides when a checkpoint is due (every `interval_s` of wall time, at an output),
    writes it, restores a run from one, and removes it when the run finishes.

    interval_s <= 0 switches checkpoints off."""

    def __init__(self, out_dir: Path, interval_s: float, fingerprint: dict):
        self.path = checkpoint_path(out_dir)
        self.interval = float(interval_s)
        self.fingerprint = fingerprint
        self.rows: dict[str, list[list[float]]] = {}
        self.last = time.perf_counter()
        self.count = 0
        self.write_time_s = 0.0
        self.resumed_from: float | None = None
        self.previous_wall_s = 0.0

    def record(self, series: str, t: float, values) -> None:
        """One row of a series (`values` in column order) as written to its file."""
        self.rows.setdefault(series, []).append([float(t), *(float(v) for v in values)])

    def due(self, k: int, n_out: int) -> bool:
        return self.interval > 0 and k < n_out and time.perf_counter() - self.last >= self.interval

    def save(self, *, t: float, steps: int, k: int, n: int, state_arrays: dict, bodies,
             frames: list, monitors: dict, wall_time_s: float) -> None:
        header = {"fingerprint": self.fingerprint, "t": float(t), "steps": int(steps), "k": int(k),
                  "n": int(n), "frames": [[float(ft), name] for ft, name in frames],
                  "monitors": monitors, "wall_time_s": self.previous_wall_s + wall_time_s}
        series = {name: np.asarray(rows, dtype=np.float64) for name, rows in self.rows.items()}
        self.write_time_s += write_checkpoint(self.path, header=header, state_arrays=state_arrays,
                                              bodies=bodies, series=series)
        self.count += 1
        self.last = time.perf_counter()

    def restore(self, state_arrays: dict, bodies) -> Checkpoint:
        """Copy the checkpoint into the run's arrays in place (an array the run had grown
        is replaced in `state_arrays`, so the caller rebuilds the step's argument list);
        the caller takes t, steps, k, n, frames, monitors from its header."""
        ck = read_checkpoint(self.path, self.fingerprint)
        names = {k for k in state_arrays if not k.startswith("scratch")}
        if set(ck.state) != names:
            raise CheckpointError(f"checkpoint {str(self.path)!r} holds arrays {sorted(ck.state)}, "
                                  f"this run has {sorted(names)}")
        for name, saved in ck.state.items():
            a = state_arrays[name]
            if a.dtype != saved.dtype or a.shape[:-1] != saved.shape[:-1]:
                raise CheckpointError(f"checkpoint {str(self.path)!r}: array {name} is {saved.dtype}"
                                      f"{saved.shape}, this run has {a.dtype}{a.shape}")
            if a.shape == saved.shape:
                a[...] = saved
            else:  # the run had grown its arrays (open boundaries): the caller rebuilds its views
                state_arrays[name] = np.ascontiguousarray(saved).copy()
        if len(ck.bodies) != len(bodies):
            raise CheckpointError(f"checkpoint {str(self.path)!r} has {len(ck.bodies)} body arrays, "
                                  f"this run {len(bodies)}")
        for a, saved in zip(bodies, ck.bodies):
            a[...] = saved
        self.rows = {name: rows.tolist() for name, rows in ck.series.items()}
        self.resumed_from = float(ck.header["t"])
        self.previous_wall_s = float(ck.header.get("wall_time_s", 0.0))
        self.last = time.perf_counter()
        return ck

    def replay(self, series: str, writer) -> None:
        """Rewrite the restored rows of `series` into its (fresh) `SeriesWriter`."""
        for row in self.rows.get(series, []):
            writer.append(row[0], row[1:])

    def finish(self) -> None:
        """The run ended (stable or not): its checkpoint is no longer needed."""
        with contextlib.suppress(FileNotFoundError):
            self.path.unlink()

    def summary(self) -> dict:
        return {"interval_s": self.interval, "written": self.count,
                "write_time_s": self.write_time_s, "resumed_from_t": self.resumed_from,
                "wall_time_before_resume_s": self.previous_wall_s}
