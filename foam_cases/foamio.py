"""OpenFOAM dictionaries from Python data, through foamlib's serializer only.

Every case file is a Python mapping written by `write_foam_file`: foamlib turns the
values into OpenFOAM syntax (``dict`` -> sub-dictionary, ``list`` -> ``( ... )``,
``(keyword, dict)`` tuples in a list -> ``keyword { ... }`` list entries as in
setFieldsDict or the ``sets`` list, ``bool`` -> yes/no, numpy arrays -> lists of
vectors, `foamlib.Dimensioned` / `foamlib.DimensionSet` -> dimensioned values). No
file is pasted together from strings.

Writes are atomic: the file is filled under a temporary name in the same folder and
then renamed (os.replace), so an interrupted write never leaves a half file that
OpenFOAM would read.
"""
from __future__ import annotations

import contextlib
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from foamlib import FoamFile


def header(object_: str, *, class_: str = "dictionary", location: str | None = None) -> dict:
    """The ``FoamFile`` header entry (format ascii, version 2.0)."""
    h: dict[str, Any] = {"version": 2.0, "format": "ascii", "class": class_}
    if location is not None:
        h["location"] = f'"{location}"'  # a quoted string token, as OpenFOAM writes it
    h["object"] = object_
    return h


def write_foam_file(path: str | os.PathLike, entries: Mapping[str, Any], *,
                    class_: str = "dictionary", object_: str | None = None,
                    location: str | None = None, compact: bool = False) -> Path:
    """Write `entries` (keyword -> value, in order) as the OpenFOAM file `path`.

    The header's ``object`` defaults to the file name; ``location`` (e.g. "system")
    is optional. compact: serialize each top-level entry with `FoamFile.dumps` on one
    line (several times faster for big lists, e.g. hundreds of sampling lines)
    instead of foamlib's indented file layout. Returns the path written.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with contextlib.suppress(FileNotFoundError):
        tmp.unlink()
    head = header(object_ or path.name, class_=class_, location=location)
    try:
        if compact:
            parts = [FoamFile.dumps({"FoamFile": head}, ensure_header=False)]
            parts += [FoamFile.dumps({key: value}, ensure_header=False)
                      for key, value in entries.items()]
            tmp.write_bytes(b"\n\n".join(parts) + b"\n")
        else:
            f = FoamFile(tmp)
            with f:  # one save at the end of the block
                f["FoamFile"] = head
                for key, value in entries.items():
                    f[key] = value
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
    return path


def read_foam_file(path: str | os.PathLike) -> dict:
    """The entries of an OpenFOAM file as plain Python data (header left out)."""
    return FoamFile(Path(path)).as_dict(include_header=False)


def deep_merge(base: Mapping[str, Any], override: Mapping[str, Any]) -> dict:
    """`base` with `override` merged in: sub-dictionaries recursively, anything else
    replaced; a value of None deletes the keyword."""
    out = dict(base)
    for key, value in override.items():
        if value is None:
            out.pop(key, None)
        elif isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = value
    return out
