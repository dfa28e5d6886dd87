"""`njit`: numba's njit with an on-disk cache that also works for the step's closures.

The step is built from closures (`sph.step.make_step` and the stage builders): each
stage function captures the configuration's constants and the other stage functions it
calls. numba caches a closure under a key that includes the pickle of its cell contents,
and a captured dispatcher pickles with a per-process uuid, so with plain
``numba.njit(cache=True)`` every closure over another jitted function missed the cache
on every run (and wrote a new object file each time). Compiling the DualSPHysics dam
break's step took 6.6-8.5 s per run, as long as the 0.5 s of simulation it served.

Here a jitted function's cache key is a digest of what determines its machine code:

* its module, qualified name and first line, and the njit options (parallel, fastmath...);
* every captured value, recursively: numbers, strings, enums, tuples, numpy arrays, and
  for a captured jitted function its own key (a captured value of any other type turns
  caching off for that function: it compiles every run, as before);
* the digest of every source file of the packages the step's code comes from (sph and
  geometry: a module-level helper or constant changed anywhere there invalidates every
  entry, since numba does not see a global's change itself) and numpy's version. A
  global computed at import from the environment is not in the sources: it must reach
  the key as an njit option or a captured value (`sph.config.LIGHT_PARALLEL` is the
  ``parallel`` option), never be read inside a jitted body.

numba adds the target machine (CPU name and features) and its own version. The cache
lives where numba puts it (``__pycache__`` beside the sources, or ``NUMBA_CACHE_DIR``);
``SPILLBENCH_JIT_CACHE=0`` turns it off. Functions compiled with ``inline="always"`` are
inlined into their callers and only carry a key.

Every keyed function's qualified name carries the first 12 hex digits of its key, so the
machine code of two variants of one closure never shares a symbol name: numba mangles
names from the qualified name and a per-process counter, and the 2D and the 3D step,
compiled in two processes under the same counter and then loaded from the cache into
one (the test suite: the 3D tank, then a 2D run with inlets), linked the 2D step's call
to its force stage to the 3D one's code and crashed (2026-12-22, a segmentation fault in
a parfor of the 3D interactions).

Code loaded from the cache and the same function compiled in the process agree to
round-off, not bitwise: on one dam-break state the interaction sums differed in their
last bits (2026-12-15; each path is deterministic run to run). A bitwise comparison of
two runs needs both on the same path (tests that need it set SPILLBENCH_JIT_CACHE=0).
"""
from __future__ import annotations

import enum
import hashlib
import os
from pathlib import Path

import numba
import numpy as np
from numba.core.caching import FunctionCache, IndexDataCacheFile
from numba.core.dispatcher import Dispatcher

_ROOT = Path(__file__).resolve().parents[1]
_PACKAGES = ("sph", "geometry")
KEY_ATTR = "_spillbench_key"


def _sources_digest() -> str:
    h = hashlib.sha256(np.__version__.encode())
    for package in _PACKAGES:
        for path in sorted((_ROOT / package).rglob("*.py")):
            h.update(str(path.relative_to(_ROOT)).encode())
            h.update(path.read_bytes())
    return h.hexdigest()


SOURCES_DIGEST = _sources_digest()


def cache_enabled() -> bool:
    return os.environ.get("SPILLBENCH_JIT_CACHE", "1") not in ("0", "false", "no", "off")


def value_key(value):
    """A stable, hashable description of a captured value, or None when it has none."""
    if value is None or isinstance(value, (bool, int, float, str, np.generic)):
        return (type(value).__name__, repr(value))
    if isinstance(value, enum.Enum):
        return (type(value).__qualname__, repr(value.value))
    if isinstance(value, (tuple, list)):
        keys = tuple(value_key(v) for v in value)
        return None if any(k is None for k in keys) else (type(value).__name__, keys)
    if isinstance(value, np.ndarray):
        return ("ndarray", value.dtype.str, value.shape,
                hashlib.sha256(np.ascontiguousarray(value).tobytes()).hexdigest())
    if isinstance(value, Dispatcher):
        key = getattr(value, KEY_ATTR, None)
        if key is None and value.py_func.__closure__ is None:  # a plain numba.njit function
            key = function_key(value.py_func, value.targetoptions)
        return key
    return None


def function_key(py_func, options: dict | None = None) -> str | None:
    """The digest naming `py_func`'s machine code compiled with the njit `options`
    (see the module docstring)."""
    cells = ()
    if py_func.__closure__ is not None:
        cells = tuple(value_key(c.cell_contents) for c in py_func.__closure__)
        if any(k is None for k in cells):
            return None
    code = py_func.__code__
    opts = tuple(sorted((k, repr(v)) for k, v in (options or {}).items()))
    text = repr((py_func.__module__, py_func.__qualname__, code.co_firstlineno, cells, opts, SOURCES_DIGEST))
    return hashlib.sha256(text.encode()).hexdigest()


class _KeyedIndexFile(IndexDataCacheFile):
    """numba's index and data files, each data file named by a digest of its full key.

    numba numbers a function's data files 1, 2, ... in the order its index gains
    entries; two processes saving different entries at once (make -j2 starting two runs)
    could both pick the same number, and the index could then point one key at the other
    key's machine code. Named by the key, two entries never share a file; a lost index
    entry (the last writer wins) only means compiling again."""

    def save(self, key, data):
        overloads = self._load_index()
        digest = hashlib.sha256(repr(key).encode()).hexdigest()[:24]
        name = self._data_name_pattern.replace("{number:d}", digest)
        if overloads.get(key) != name:
            overloads[key] = name
            self._save_index(overloads)
        self._save_data(name, data)


class _KeyedCache(FunctionCache):
    """numba's function cache with the index key above instead of the pickled closure."""

    def __init__(self, py_func, key: str):
        super().__init__(py_func)
        self._key = key
        self._cache_file = _KeyedIndexFile(cache_path=self._cache_path,
                                           filename_base=self._impl.filename_base,
                                           source_stamp=self._impl.locator.get_source_stamp())

    def _index_key(self, sig, codegen):
        return (sig, codegen.magic_tuple(), self._key)


def _decorate(py_func, options: dict):
    key = function_key(py_func, options)
    if key is not None:
        # one symbol name per variant: numba mangles a function's name from its qualified
        # name and a per-process counter, so two variants of one closure (the 2D and the 3D
        # step) compiled in two processes can carry the same symbol, and loaded from the
        # cache into one process the second one's calls bind to the first one's code
        py_func.__qualname__ = f"{py_func.__qualname__}__{key[:12]}"
    dispatcher = numba.njit(**options)(py_func)
    setattr(dispatcher, KEY_ATTR, key)
    if key is not None and options.get("inline", "never") == "never" and cache_enabled():
        dispatcher._cache = _KeyedCache(py_func, key)
    return dispatcher


def njit(*args, **options):
    """Drop-in for ``numba.njit`` (``@njit``, ``@njit(...)``, ``njit(...)(f)``) that
    caches the compiled code on disk under the stable key described above."""
    if "cache" in options:
        raise TypeError("sph.jit.njit decides caching itself; do not pass cache=")
    if args and callable(args[0]) and len(args) == 1 and not options:
        return _decorate(args[0], {})
    if args:
        raise TypeError("sph.jit.njit takes keyword options only (no signatures)")
    return lambda py_func: _decorate(py_func, options)
