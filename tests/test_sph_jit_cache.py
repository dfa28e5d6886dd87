"""The on-disk JIT cache (sph.jit): a closure is reused only where its key says the
machine code is the same, and the step's closures are all keyed."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from enum import Enum

import numba
import numpy as np

from sph import jit
from sph.config import SolverConfig
from sph.eos import make_eos
from sph.neighbours import make_grid
from sph.step import make_step

_PROBE = """
import json, sys
import numpy as np
from sph.config import SolverConfig
from sph.eos import make_eos
eos = make_eos(SolverConfig(dim=2, dp=0.01, c0=float(sys.argv[1])))
rho = np.array([1000.0, 1010.0]); out = [np.zeros(2) for _ in range(4)]
eos(2, rho, *out)
print(json.dumps({"hits": sum(eos.stats.cache_hits.values()), "misses": sum(eos.stats.cache_misses.values()),
                  "cache": type(eos._cache).__name__,
                  "press": out[0].tolist()}))
"""


def _probe(c0: float, cache_dir, enabled: bool = True) -> dict:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir), SPILLBENCH_JIT_CACHE="1" if enabled else "0")
    r = subprocess.run([sys.executable, "-c", _PROBE, str(c0)], capture_output=True, text=True, env=env,
                       check=True)
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_a_second_process_loads_the_same_closure_and_a_changed_constant_compiles_anew(tmp_path):
    first = _probe(20.0, tmp_path)
    again = _probe(20.0, tmp_path)
    other = _probe(30.0, tmp_path)
    assert (first["misses"], first["hits"]) == (1, 0)
    assert (again["misses"], again["hits"]) == (0, 1)
    assert again["press"] == first["press"]
    assert (other["misses"], other["hits"]) == (1, 0)  # c0 is in the key: no stale reuse
    data = sorted(f.name for f in tmp_path.rglob("*make_eos*.nbc"))
    assert len(data) == 2 and len({name.split(".")[-2] for name in data}) == 2  # one file per key
    b20, b30 = 20.0**2 * 1000.0 / 7.0, 30.0**2 * 1000.0 / 7.0
    assert np.isclose(other["press"][1], b30 * (1.01**7 - 1.0))
    assert np.isclose(first["press"][1], b20 * (1.01**7 - 1.0))
    off = _probe(20.0, tmp_path, enabled=False)
    assert off["hits"] == 0 and off["cache"] == "NullCache"  # SPILLBENCH_JIT_CACHE=0: nothing stored or loaded


class _Colour(Enum):
    RED = 1
    BLUE = 2


def test_value_keys_tell_apart_what_changes_machine_code():
    keys = [jit.value_key(v) for v in (1.0, 1.0 + 1e-15, 1, True, "a", _Colour.RED, _Colour.BLUE,
                                      (1.0, 2.0), (2.0, 1.0), np.arange(3.0), np.arange(3.0) + 1, None)]
    assert len(set(keys)) == len(keys)
    assert jit.value_key(object()) is None
    assert jit.value_key((1.0, object())) is None


def _builder(constant):
    @jit.njit
    def leaf(x):
        return x * constant

    @jit.njit
    def root(x):
        return leaf(x) + 1.0

    return root


def test_a_closure_over_a_jitted_function_takes_the_callee_key_and_unkeyable_captures_disable_caching():
    a, b, c = _builder(2.0), _builder(2.0), _builder(3.0)
    ka, kb, kc = (getattr(f, jit.KEY_ATTR) for f in (a, b, c))
    assert ka == kb and ka != kc  # the captured leaf's constant reaches the root's key
    assert a(1.0) == 3.0 and c(1.0) == 4.0
    opaque = {"not": "keyable"}

    @jit.njit
    def uses_opaque(x):
        return x if opaque else -x

    assert getattr(uses_opaque, jit.KEY_ATTR) is None
    assert not isinstance(uses_opaque._cache, jit._KeyedCache)

    def body(x):
        return x

    serial, threaded = jit.njit(parallel=False)(body), jit.njit(parallel=True)(body)
    assert getattr(serial, jit.KEY_ATTR) != getattr(threaded, jit.KEY_ATTR)  # options reach the key
    plain = numba.njit(fastmath=True)(body)  # a plain numba function captured by a keyed one

    @jit.njit
    def calls_plain(x):
        return plain(x)

    assert getattr(calls_plain, jit.KEY_ATTR) is not None and calls_plain(2.0) == 2.0


def test_every_compiled_stage_of_a_step_is_keyed():
    """A stage whose key is None would compile every run: the step's closures must all
    capture only keyable values."""
    config = SolverConfig(dim=2, dp=0.01, c0=20.0, viscosity="laminar_sps", nu=1e-6, xsph_eps=0.5,
                          shepard_every=30, wall="adami")
    grid = make_grid(2, (0.0, 0.0), (1.0, 1.0), config.support, 0.0)
    plan = make_step(config, grid)
    seen, todo = set(), [plan.advance, plan.refresh, make_eos(config)]
    while todo:
        f = todo.pop()
        if id(f) in seen:
            continue
        seen.add(id(f))
        assert getattr(f, jit.KEY_ATTR) is not None, f.py_func.__qualname__
        for cell in f.py_func.__closure__ or ():
            if hasattr(cell.cell_contents, "py_func"):
                todo.append(cell.cell_contents)
    assert len(seen) > 10


_VARIANTS = """
import json, sys
sys.path.insert(0, sys.argv[1])
from jit_variants import make
import numpy as np
print(json.dumps([make(float(c))(np.ones(4)) for c in sys.argv[2:]]))
"""


def _variants(cache_dir, *constants) -> list:
    env = dict(os.environ, NUMBA_CACHE_DIR=str(cache_dir), SPILLBENCH_JIT_CACHE="1")
    r = subprocess.run([sys.executable, "-c", _VARIANTS, os.path.dirname(__file__), *map(str, constants)],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 0, f"exit {r.returncode}: {r.stderr[-2000:]}"
    return json.loads(r.stdout.strip().splitlines()[-1])


def test_two_variants_compiled_apart_and_loaded_together_keep_their_own_code(tmp_path):
    """Each variant compiled in a process of its own (numba's per-process name counter
    gives both the same mangled names), then both loaded from the cache into one
    process: each caller must reach its own callee. Before variant-unique names the
    second root called the first one's parallel leaf (measured: [9.0, 9.0]); in the test
    suite the 2D step's call to its force stage bound to the 3D step's, a segmentation
    fault (2026-12-22)."""
    assert _variants(tmp_path, 2.0) == [9.0]  # 4 x 2 + 1
    assert _variants(tmp_path, 3.0) == [13.0]
    assert _variants(tmp_path, 2.0, 3.0) == [9.0, 13.0]
