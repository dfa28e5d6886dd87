"""Typed scene parameters: one declaration gives the CLI parser, the validation, the
`spillbench scenes` listing and the resolved record in summary.json.

Every value is checked on its own (type, range, choices) and then by the scene's
cross-field rules, all before anything is compiled or meshed. An error names the field,
the value and what is allowed, in one line.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any


class SceneError(ValueError):
    """Bad scene input: the message names the field, the value and what is allowed."""


def fail(field: str, value: Any, allowed: str) -> None:
    raise SceneError(f"{field}={value!r} is not allowed: {allowed}")


_TRUE = {"1", "true", "yes", "on"}
_FALSE = {"0", "false", "no", "off"}


def _number(raw: Any, integer: bool) -> float | int | None:
    """float/int of ``raw``, or None if it is not one (``"1.5"`` is not an integer)."""
    try:
        if integer:
            if isinstance(raw, float):
                return int(raw) if raw.is_integer() else None
            return int(str(raw).strip()) if not isinstance(raw, int) else raw
        return float(raw)
    except (TypeError, ValueError):
        return None


@dataclass(frozen=True)
class Param:
    """One parameter: ``kind`` is float, int, bool or str.

    lo/hi bound numbers (``lo_open``/``hi_open`` exclude the bound); ``choices`` lists the
    allowed strings. ``default`` may be None for "derived from other parameters" (the
    doc says how).
    """

    name: str
    kind: type
    default: Any
    unit: str = ""
    doc: str = ""
    lo: float | None = None
    hi: float | None = None
    lo_open: bool = False
    hi_open: bool = False
    choices: tuple[str, ...] = ()

    def allowed(self) -> str:
        if self.kind is bool:
            return "true or false"
        if self.kind is str:
            return "one of " + ", ".join(self.choices) if self.choices else "a string"
        what = "an integer" if self.kind is int else "a finite number"
        parts = []
        if self.lo is not None:
            parts.append(f"{'>' if self.lo_open else '>='} {self.lo:g}")
        if self.hi is not None:
            parts.append(f"{'<' if self.hi_open else '<='} {self.hi:g}")
        return what + (" " + " and ".join(parts) if parts else "") + (f" [{self.unit}]" if self.unit else "")

    def parse(self, raw: Any) -> Any:
        """The value of ``raw`` (a CLI string or a Python value), checked; SceneError if bad."""
        if raw is None and self.default is None:
            return None
        if self.kind is bool:
            if isinstance(raw, bool):
                return raw
            key = str(raw).strip().lower()
            if key in _TRUE:
                return True
            if key in _FALSE:
                return False
            fail(self.name, raw, self.allowed())
        if self.kind is str:
            value = str(raw).strip()
            if self.choices and value not in self.choices:
                fail(self.name, raw, self.allowed())
            return value
        if isinstance(raw, bool):
            fail(self.name, raw, self.allowed())
        value = _number(raw, self.kind is int)
        if value is None:
            fail(self.name, raw, self.allowed())
        if not math.isfinite(value):
            fail(self.name, raw, self.allowed())
        if self.lo is not None and (value < self.lo or (self.lo_open and value == self.lo)):
            fail(self.name, raw, self.allowed())
        if self.hi is not None and (value > self.hi or (self.hi_open and value == self.hi)):
            fail(self.name, raw, self.allowed())
        return value

    def describe(self) -> dict:
        return {"name": self.name, "type": self.kind.__name__, "default": self.default,
                "unit": self.unit, "allowed": self.allowed(), "doc": self.doc}


def resolve_params(params: tuple[Param, ...], base: dict[str, Any], overrides: dict[str, Any],
                   scene: str) -> dict[str, Any]:
    """Defaults <- ``base`` (a preset) <- ``overrides`` (``--set``), each value parsed."""
    table = {p.name: p for p in params}
    for key in overrides:
        if key not in table:
            known = ", ".join(sorted(table))
            fail("--set " + key, overrides[key], f"a parameter of scene {scene!r}: {known}")
    out = {}
    for p in params:
        raw = overrides.get(p.name, base.get(p.name, p.default))
        out[p.name] = p.parse(raw)
    return out
