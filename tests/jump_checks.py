"""Checks of a hydraulic-jump run's summary shared by the SPH and interFoam ci tests."""
from __future__ import annotations


def assert_wall_jet_decays(metrics: dict) -> None:
    """The jet's maximum velocity (the profile maximum of the water's time-mean
    velocity at the velocity stations, `benchmarks.scenes.hydraulic_jump.velocity_decay`)
    must fall downstream of the toe (decay constant > 0) and, ten d1 past it, lie
    between the tailwater's mean velocity (q / d2 over v1 = q / d1: d1 / d2, which no
    profile's maximum can be below) and v1. Chanson's (2010) exp(-0.28) = 0.756 and
    k = 0.028 are reported, not held: the ci runs' figures are in docs/jump-and-chute.md (the thesis's
    SPH decayed too fast)."""
    k, at10 = metrics["vmax_decay"]["value"], metrics["vmax_10d1"]["value"]
    floor = metrics["d1_at_toe"]["value"] / metrics["d2"]["value"]
    print(f"vmax_decay {k:.4f} (Chanson 0.028), Vmax/v1 at 10 d1 {at10:.3f} (0.756), floor {floor:.3f}")
    assert k > 0.0, metrics["vmax_decay"]
    assert floor < at10 < 1.0, (floor, metrics["vmax_10d1"])
