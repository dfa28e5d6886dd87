"""Flow rate by counting particles through a section (sph.flow_count), on hand-made
start- and end-of-step positions, and its metric (benchmarks.metrics.counted_flow_rate)."""
from __future__ import annotations

import numpy as np
import pytest

from benchmarks.metrics import counted_flow_rate
from sph.config import ConfigError, SolverConfig
from sph.flow_count import make_flow_count, section_array

DP = 0.01
CONFIG = SolverConfig(dp=DP, c0=20.0, count_sections=2)


def test_crossings_count_signed_particle_volumes_inside_the_section_only():
    sections = section_array([(1.0, 0.0, 0.1), (2.0, 0.0, 0.1)])
    #            fwd   fwd   back  above  wall  short  lands on x_s  through both
    x0 = np.array([0.99, 0.995, 1.004, 0.99, 0.99, 0.98, 0.99, 0.99])
    x1 = np.array([1.004, 1.001, 0.996, 1.01, 1.01, 0.999, 1.0, 2.01])
    z = np.array([0.05, 0.01, 0.05, 0.15, 0.05, 0.05, 0.05, 0.05])
    kind = np.array([0, 0, 0, 0, 1, 0, 0, 0], np.int8)
    mass = np.full(8, 1000.0 * DP * DP)
    pos0, pos = np.stack([x0, z]), np.stack([x1, z])
    volume = np.zeros(2)
    make_flow_count(CONFIG)(8, pos0, pos, kind, mass, sections, volume)
    # section 1: +fwd +fwd -back +lands +through (the one above, the wall, the short one: no)
    assert volume[0] == pytest.approx(3 * DP * DP)
    assert volume[1] == pytest.approx(DP * DP)


def test_counted_flow_rate_is_the_volume_difference_over_the_window():
    t = np.linspace(0.0, 2.0, 41)
    v = 0.05 * t + 0.01 * np.sin(20.0 * t)  # q = 0.05 m^2/s plus a wobble
    q = counted_flow_rate(t, v, 0.5, 2.0)
    assert q == pytest.approx((v[-1] - np.interp(0.5, t, v)) / 1.5)
    with pytest.raises(ValueError, match="window"):
        counted_flow_rate(t, v, 1.5, 2.5)


def test_counting_needs_the_symplectic_integrator_and_proper_sections():
    with pytest.raises(ConfigError, match="count_sections"):
        SolverConfig(dp=DP, c0=20.0, count_sections=1, integrator="verlet")
    with pytest.raises(ConfigError, match="count_sections"):
        SolverConfig(dp=DP, c0=20.0, count_sections=-1)
    with pytest.raises(ValueError, match="z1 > z0"):
        section_array([(1.0, 0.1, 0.0)])
