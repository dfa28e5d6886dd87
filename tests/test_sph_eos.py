"""Unit tests of sph/eos.py: Tait equation of state, its inverse and the njit fill."""
from __future__ import annotations

import numpy as np
import pytest

from sph.config import SolverConfig
from sph.eos import hydrostatic_density, make_eos, tait_pressure

RHO0 = 1000.0
C0 = 25.0


def test_tait_pressure_formula():
    rho = np.array([950.0, 990.0, 1000.0, 1003.0, 1030.0])
    b = C0**2 * RHO0 / 7.0
    expected = b * ((rho / RHO0) ** 7 - 1.0)
    assert np.allclose(tait_pressure(rho, RHO0, C0), expected, rtol=1e-14, atol=0.0)
    assert tait_pressure(RHO0, RHO0, C0) == 0.0
    assert tait_pressure(990.0, RHO0, C0) < 0.0 < tait_pressure(1010.0, RHO0, C0)
    # other gamma, and B from the configuration
    assert tait_pressure(1010.0, RHO0, C0, gamma=1.4) == pytest.approx(
        C0**2 * RHO0 / 1.4 * (1.01**1.4 - 1.0), rel=1e-14)
    cfg = SolverConfig(dp=0.01, c0=C0)
    assert cfg.tait_b == pytest.approx(b, rel=1e-15)
    # linear limit: dP/drho at rho0 is c0^2
    eps = 1e-6
    slope = (tait_pressure(RHO0 * (1 + eps), RHO0, C0) - tait_pressure(RHO0 * (1 - eps), RHO0, C0)) \
        / (2 * eps * RHO0)
    assert slope == pytest.approx(C0**2, rel=1e-8)


@pytest.mark.parametrize("gamma", (7.0, 1.4))
def test_hydrostatic_density_inverts_tait(gamma):
    depth = np.linspace(0.0, 2.0, 41)
    g = 9.81
    rho = hydrostatic_density(depth, RHO0, C0, gamma=gamma, g=g)
    assert rho[0] == RHO0
    assert np.all(np.diff(rho) > 0.0)
    p = tait_pressure(rho, RHO0, C0, gamma=gamma)
    assert np.allclose(p, RHO0 * g * depth, rtol=1e-10, atol=1e-9)
    # another gravity is honoured
    rho_moon = hydrostatic_density(1.0, RHO0, C0, gamma=gamma, g=1.62)
    assert tait_pressure(rho_moon, RHO0, C0, gamma=gamma) == pytest.approx(RHO0 * 1.62, rel=1e-10)


@pytest.fixture(scope="module", params=[7.0, 1.4], ids=["gamma7", "gamma1.4"])
def eos_case(request):
    cfg = SolverConfig(dp=0.01, c0=C0, rho0=RHO0, gamma=request.param)
    return cfg, make_eos(cfg)


def test_make_eos_fills_consistent_arrays(eos_case):
    cfg, eos = eos_case
    rng = np.random.default_rng(3)
    n_all = 257
    n = 200  # only the first n are filled
    rho = rng.uniform(0.97 * RHO0, 1.05 * RHO0, n_all)
    rho[0] = RHO0
    sentinel = -12345.0
    press, p_rho2, cs, inv_rho = (np.full(n_all, sentinel) for _ in range(4))
    eos(n, rho, press, p_rho2, cs, inv_rho)

    r = rho[:n]
    p_ref = tait_pressure(r, RHO0, C0, gamma=cfg.gamma)
    scale = cfg.tait_b  # the pressures are differences of O(B) terms
    assert np.abs(press[:n] - p_ref).max() < 1e-12 * scale
    assert press[0] == pytest.approx(0.0, abs=1e-12 * scale)
    assert np.allclose(inv_rho[:n], 1.0 / r, rtol=1e-14, atol=0.0)
    assert np.abs(p_rho2[:n] - p_ref / r**2).max() < 1e-12 * scale / RHO0**2
    # sound speed c0 (rho/rho0)^((gamma-1)/2): c0 (rho/rho0)^3 for gamma = 7
    cs_ref = C0 * (r / RHO0) ** (0.5 * (cfg.gamma - 1.0))
    if cfg.gamma == 7.0:
        assert np.allclose(cs_ref, C0 * (r / RHO0) ** 3, rtol=1e-14)
    assert np.allclose(cs[:n], cs_ref, rtol=1e-13, atol=0.0)
    assert cs[0] == pytest.approx(C0, rel=1e-14)
    # ... which is sqrt(dP/drho) of the same law
    d = 1e-4
    dpdrho = (tait_pressure(r + d, RHO0, C0, cfg.gamma) - tait_pressure(r - d, RHO0, C0, cfg.gamma)) \
        / (2 * d)
    assert np.allclose(cs[:n], np.sqrt(dpdrho), rtol=1e-7)
    # nothing written past n
    for a in (press, p_rho2, cs, inv_rho):
        assert np.all(a[n:] == sentinel)
