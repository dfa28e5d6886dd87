"""Analytic solutions: Stoker (Janosi numbers), Ritter mass, Bélanger, Hager, WES."""
import math

import numpy as np
import pytest

from benchmarks import analytic as an


def sig3(x):
    return float(f"{x:.3g}")


def test_stoker_janosi_numbers():
    s = an.stoker(0.15, 0.018)
    assert sig3(s.hm) == 0.0634
    assert sig3(s.um) == 0.849
    assert sig3(s.bore_speed) == 1.19  # 1.186 m/s to 3 significant digits
    assert s.bore_speed == pytest.approx(1.186, abs=5e-4)
    assert math.sqrt(9.81 * 0.018) < s.cm < s.c0
    assert an._stoker_residual(s.cm, s.c0, 9.81 * 0.018) == pytest.approx(0.0, abs=1e-12)


def test_stoker_bad_input():
    with pytest.raises(ValueError):
        an.stoker(0.15, 0.0)
    with pytest.raises(ValueError):
        an.stoker(0.15, 0.2)


def test_stoker_depth_profile_states():
    s = an.stoker(0.15, 0.018)
    t = 0.4
    x = np.array([-1.0, (s.fan_tail_speed + s.bore_speed) / 2 * t, 2.0])
    h = an.stoker_depth(x, t, 0.15, 0.018)
    assert h == pytest.approx([0.15, s.hm, 0.018])
    # continuous at the fan tail
    xt = s.fan_tail_speed * t
    assert an.stoker_depth(xt - 1e-9, t, 0.15, 0.018) == pytest.approx(s.hm, rel=1e-6)


def test_stoker_mass_conservation():
    h0, hr, t, x0 = 0.15, 0.018, 0.3, 0.0
    x = np.linspace(-1.0, 1.0, 400_001)
    h = an.stoker_depth(x, t, h0, hr, x0)
    vol = np.trapezoid(h, x)
    assert vol == pytest.approx(h0 * 1.0 + hr * 1.0, rel=1e-5)


def test_ritter_front_and_mass_conservation():
    h0, x0, t, L = 0.3, 0.6, 0.2, 0.6
    c0 = math.sqrt(9.81 * h0)
    assert an.ritter_front(t, h0, x0) == pytest.approx(x0 + 2 * c0 * t)
    assert c0 * t < L  # negative wave has not reached the back wall
    x = np.linspace(0.0, x0 + 2 * c0 * t + 0.5, 400_001)
    h = an.ritter_depth(x, t, h0, x0)
    assert np.trapezoid(h, x) == pytest.approx(h0 * L, rel=1e-5)
    assert an.ritter_depth(x0, t, h0, x0) == pytest.approx(4 * h0 / 9)  # depth at the dam
    assert float(an.ritter_depth(x0 + 2 * c0 * t + 1e-6, t, h0, x0)) == 0.0
    # u = 2/3 (xi + c0): at the dam 2/3 c0
    assert an.ritter_velocity(x0, t, h0, x0) == pytest.approx(2 * c0 / 3)


def test_belanger_against_chachereau_table():
    worst = 0.0
    for c in an.CHACHEREAU_CHANSON_CASES:
        err = abs(an.belanger_d2(c.d1, c.fr1) / c.d2 - 1)
        worst = max(worst, err)
        assert err < 0.15, (c.case, err)
    # measured d2 vs theory: 12.8 % worst with the tabulated Fr1 (case 8), 6 % with
    # Fr1 recomputed from Q and d1
    print(f"Belanger vs measured d2: worst {worst:.1%}")
    worst_q = max(abs(an.belanger_d2(c.d1, c.fr1_from_flow) / c.d2 - 1) for c in an.CHACHEREAU_CHANSON_CASES)
    assert worst_q < 0.07


def test_chachereau_table_shape():
    cases = an.CHACHEREAU_CHANSON_CASES
    assert [c.case for c in cases] == list(range(1, 11))
    assert all(c.width == 0.5 and c.gate_opening == 0.036 and c.toe_x == 1.5 for c in cases)
    with pytest.raises(Exception):
        cases[0].Q = 1.0  # frozen


def test_belanger_froude_identity():
    assert an.belanger_d2(0.02, 1.0) == pytest.approx(0.02)
    assert an.froude(1.5, 0.02) == pytest.approx(1.5 / math.sqrt(9.81 * 0.02))


def test_hager_range():
    assert an.hager_roller_length(0.02, 3.4) == pytest.approx(0.02 * (160 * math.tanh(0.17) - 12))
    for fr in (1.5, 2.0, 16.0, 20.0):
        with pytest.raises(ValueError):
            an.hager_roller_length(0.02, fr)


def test_correlations():
    assert an.chanson_vmax_decay(1.5, 1.5, 0.04) == pytest.approx(1.0)
    assert an.murzyn_chanson_fluctuation(1.0) == pytest.approx(0.0)
    assert an.chachereau_strouhal(2.4) == pytest.approx(0.143 * math.exp(-0.648))
    with pytest.raises(ValueError):
        an.chachereau_strouhal(7.0)
    assert an.jump_type(3.4) == "oscillating" and an.jump_type(10) == "strong"


def test_wes_tangent_point_on_profile():
    hd, s = 0.1, 0.8
    xt, yt = an.wes_tangent_point(s, hd)
    assert an.wes_ogee_profile(xt, hd) == pytest.approx(yt, rel=2e-3)
    eps = 1e-7
    slope = (an.wes_ogee_profile(xt + eps, hd) - an.wes_ogee_profile(xt - eps, hd)) / (2 * eps)
    assert slope == pytest.approx(-s, rel=2e-3)
    assert an.crest_discharge(2.1, 1.0, 0.1) == pytest.approx(2.1 * 0.1**1.5)
    assert an.hydrostatic_pressure(0.3) == pytest.approx(2943.0)


def test_subcritical_depth_of_momentum_is_belangers_root():
    """For the specific force of the supercritical inflow the subcritical root is
    Bélanger's d2 (the same momentum balance); below the critical minimum there is none."""
    q, d1 = 0.0936, 0.0444
    fr1 = q / d1 / math.sqrt(9.81 * d1)
    force = q * q / (9.81 * d1) + 0.5 * d1 * d1
    assert an.subcritical_depth_of_momentum(q, force) == pytest.approx(float(an.belanger_d2(d1, fr1)),
                                                                    rel=1e-9)
    yc = (q * q / 9.81) ** (1 / 3)
    assert an.subcritical_depth_of_momentum(q, 1.5 * yc * yc) == pytest.approx(yc, rel=1e-6)
    with pytest.raises(ValueError, match="below the critical minimum"):
        an.subcritical_depth_of_momentum(q, 1.4 * yc * yc)
