"""The benchmark scenes, by CLI name."""
from __future__ import annotations

from benchmarks.scenes.base import RESOLUTIONS, RunSpec, Scene, Series, parse_sets, resolve
from benchmarks.scenes.dam_break import DamBreak
from benchmarks.scenes.hydraulic_jump import HydraulicJump
from benchmarks.scenes.hydrostatic import Hydrostatic
from benchmarks.scenes.params import Param, SceneError, fail
from benchmarks.scenes.spillway import SpillwayChute

SCENES: dict[str, Scene] = {s.name: s for s in (DamBreak(), Hydrostatic(), HydraulicJump(), SpillwayChute())}


def get_scene(name: str) -> Scene:
    if name not in SCENES:
        fail("scene", name, "one of " + ", ".join(SCENES))
    return SCENES[name]


__all__ = ["RESOLUTIONS", "RunSpec", "Scene", "Series", "SCENES", "Param", "SceneError",
           "get_scene", "parse_sets", "resolve"]
