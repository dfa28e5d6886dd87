"""Checkpoints (`sph.checkpoint`): the file format and its integrity checks (fast), and a
real run killed with SIGKILL after its first checkpoint, resumed, and compared with an
uninterrupted run byte for byte (slow)."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from geometry.series import read_series
from sph.checkpoint import (CheckpointError, Checkpointer, checkpoint_path, read_checkpoint,
                            write_checkpoint)

ROOT = Path(__file__).resolve().parents[1]


def _arrays(n=7):
    rng = np.random.default_rng(1)
    return {"pos": rng.random((2, n)), "vel": rng.random((2, n)), "rho": 1000 + rng.random(n),
            "kind": np.arange(n, dtype=np.int8) % 2, "body": np.full(n, -1, np.int16),
            "start": np.arange(5, dtype=np.int64), "scratch_f8": np.zeros((4, n))}


def _bodies():
    return [np.zeros((1, 2)), np.full(1, 1e30), np.zeros(1), np.zeros((1, 2))]


def _write(path, fp=None, **over):
    header = {"fingerprint": fp or {"solver": {"cfl": 0.2}, "output_interval": 0.01},
              "t": 0.05, "steps": 123, "k": 5, "n": 7, "frames": [[0.0, "particles_00000.vtp"]],
              "monitors": {"min_dt": float("inf")}, "wall_time_s": 1.0, **over}
    rows = np.arange(12.0).reshape(6, 2)
    write_checkpoint(path, header=header, state_arrays=_arrays(), bodies=_bodies(),
                     series={"probes": rows})
    return rows


def test_round_trip_restores_arrays_in_place(tmp_path):
    rows = _write(checkpoint_path(tmp_path))
    target = {k: np.zeros_like(v) for k, v in _arrays().items()}
    keep = target["pos"]
    bodies = [np.zeros_like(b) for b in _bodies()]
    ck = Checkpointer(tmp_path, 60.0, {"solver": {"cfl": 0.2}, "output_interval": 0.01})
    head = ck.restore(target, bodies).header
    for name, a in _arrays().items():
        if not name.startswith("scratch"):
            assert np.array_equal(target[name], a) and target[name].dtype == a.dtype
    assert target["pos"] is keep  # in place: the compiled step holds these arrays
    assert not target["scratch_f8"].any()  # scratch is not saved
    assert bodies[1][0] == 1e30 and head["steps"] == 123 and head["monitors"]["min_dt"] == float("inf")
    assert np.array_equal(np.asarray(ck.rows["probes"]), rows)
    assert oct(checkpoint_path(tmp_path).stat().st_mode & 0o777) == "0o644"
    ck.finish()
    assert not checkpoint_path(tmp_path).exists()


def test_restore_takes_grown_arrays(tmp_path):
    """A run with open boundaries may have grown its arrays before the checkpoint."""
    path = checkpoint_path(tmp_path)
    big = {k: (np.concatenate([v, v], axis=-1) if k != "start" else v) for k, v in _arrays().items()}
    write_checkpoint(path, header={"fingerprint": {}, "t": 0.0, "steps": 0, "k": 0, "n": 7},
                     state_arrays=big, bodies=_bodies(), series={})
    target = {k: np.zeros_like(v) for k, v in _arrays().items()}
    Checkpointer(tmp_path, 1.0, {}).restore(target, [np.zeros_like(b) for b in _bodies()])
    assert target["pos"].shape == (2, 14) and np.array_equal(target["pos"], big["pos"])


@pytest.mark.parametrize("damage", ["truncate", "flip", "text", "empty"])
def test_damaged_checkpoint_is_rejected(tmp_path, damage):
    path = checkpoint_path(tmp_path)
    _write(path)
    raw = bytearray(path.read_bytes())
    if damage == "truncate":
        raw = raw[: len(raw) // 2]
    elif damage == "flip":  # a byte inside the stored positions: only the checksum sees it
        k = bytes(raw).index(np.asarray(_arrays()["pos"]).tobytes()[:16]) + 3
        raw[k] ^= 0xFF
    elif damage == "text":
        raw = bytearray(b"not a checkpoint\n")
    else:
        raw = bytearray()
    path.write_bytes(bytes(raw))
    with pytest.raises(CheckpointError) as err:
        read_checkpoint(path)
    assert "\n" not in str(err.value) and str(path) in str(err.value)


def test_checksum_sees_a_consistent_zip_with_changed_contents(tmp_path):
    """A member rewritten with a valid zip CRC (say, by a tool) still fails the checksum."""
    path = checkpoint_path(tmp_path)
    _write(path)
    with np.load(path) as z:
        members = {k: z[k] for k in z.files}
    members["state.rho"] = members["state.rho"] + 1.0
    with open(path, "wb") as fh:
        np.savez(fh, **members)
    with pytest.raises(CheckpointError, match="checksum does not match"):
        read_checkpoint(path)


def test_version_and_fingerprint_are_checked(tmp_path):
    path = checkpoint_path(tmp_path)
    _write(path, version=99)
    with pytest.raises(CheckpointError, match="version 99"):
        read_checkpoint(path)
    _write(path)
    read_checkpoint(path, {"output_interval": 0.01})
    with pytest.raises(CheckpointError, match=r"solver\.cfl=0\.2, this run has solver\.cfl=0\.6"):
        read_checkpoint(path, {"solver": {"cfl": 0.6}})
    with pytest.raises(CheckpointError, match="no checkpoint"):
        read_checkpoint(tmp_path / "nowhere" / "checkpoint.npz")


# --------------------------------------------------------------------------------------
# SIGKILL and resume
# --------------------------------------------------------------------------------------
RUN = ["run", "dam-break", "--preset", "martin-moyce", "--quiet", "--checkpoint-interval", "1"]


def _spillbench(args, out, **kw):
    # bitwise needs the same thread count and the same machine code: every run compiles
    # (code loaded from sph.jit's disk cache agrees with freshly compiled code only to round-off)
    env = {**os.environ, "NUMBA_NUM_THREADS": "2", "SPILLBENCH_JIT_CACHE": "0"}
    return subprocess.Popen([sys.executable, "-m", "benchmarks.cli", *args, "--out", str(out)],
                            cwd=ROOT, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, **kw)


def _rows(path):
    return [ln for ln in path.read_text().splitlines() if ln and not ln.startswith("#")][1:]


@pytest.mark.slow
def test_sigkill_then_resume_gives_the_uninterrupted_run_bitwise(tmp_path):
    ref, cut = tmp_path / "ref", tmp_path / "cut"
    p_ref = _spillbench(RUN, ref)  # the uninterrupted run, beside the one we kill
    p_cut = _spillbench(RUN, cut)
    ck = checkpoint_path(cut)
    deadline = time.monotonic() + 300
    while True:  # kill once a checkpoint exists and output has been written after it
        assert p_cut.poll() is None, "the run ended before it could be killed"
        assert time.monotonic() < deadline, "no checkpoint appeared"
        if ck.exists():
            k = read_checkpoint(ck).header["k"]
            partial = cut / "probes.csv.partial"
            if partial.exists() and len(_rows(partial)) > k + 2:
                break
        time.sleep(0.1)
    p_cut.send_signal(signal.SIGKILL)
    p_cut.communicate()
    assert p_cut.returncode == -signal.SIGKILL

    # what the killed run left: an intact checkpoint, complete rows up to it, no final file
    saved = read_checkpoint(ck)
    k = saved.header["k"]
    assert not (cut / "probes.csv").exists() and not (cut / "summary.json").exists()
    _, t_part, cols_part = read_series(cut / "probes.csv.partial")
    rows = saved.series["probes"]
    assert rows.shape[0] == k + 1 and t_part.size > k + 1
    assert np.array_equal(t_part[: k + 1], rows[:, 0])
    assert np.array_equal(np.column_stack(list(cols_part.values()))[: k + 1], rows[:, 1:])

    p_res = _spillbench(RUN + ["--resume"], cut)
    _, err = p_res.communicate(timeout=600)
    assert p_res.returncode == 0, err
    p_ref.communicate(timeout=600)
    assert p_ref.returncode == 0

    for name in ("probes.csv", "monitors.csv", "vtk/particles.pvd"):
        assert (ref / name).read_bytes() == (cut / name).read_bytes(), name
    frames = sorted(p.name for p in (ref / "vtk").glob("particles_*.vtp"))
    assert frames == sorted(p.name for p in (cut / "vtk").glob("particles_*.vtp")) and len(frames) >= 3
    for name in frames:
        assert (ref / "vtk" / name).read_bytes() == (cut / "vtk" / name).read_bytes(), name
    assert not ck.exists() and not (cut / "probes.csv.partial").exists()
    s_ref = json.loads((ref / "summary.json").read_text())
    s_cut = json.loads((cut / "summary.json").read_text())
    assert s_cut["n_steps"] == s_ref["n_steps"] and s_cut["t_end"] == s_ref["t_end"]
    assert s_cut["monitors"] == s_ref["monitors"] and s_cut["metrics"] == s_ref["metrics"]
    assert s_cut["checkpoint"]["resumed_from_t"] == saved.header["t"]
