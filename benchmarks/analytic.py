"""Analytic solutions and empirical correlations the benchmark scenes are judged by.

Every function states its formula and its reference. SI units; x downstream, z up.
Sources of the formulas: the project's reference notes (thesis = Jonsson, *SPH
modelling of hydraulic jumps*, Luleå, chapter 2 and papers C, D, E) and the original
papers named in each docstring. Pure numpy; no scipy.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

G = 9.81
"""Gravitational acceleration used throughout the project [m/s^2]."""


# --------------------------------------------------------------------------------------
# Dam break: Ritter (dry bed) and Stoker (wet bed), shallow-water theory
# --------------------------------------------------------------------------------------
def ritter_front(t, h0: float, x0: float = 0.0, g: float = G):
    """Front position of the dry-bed dam break [m].

    ``x_f = x0 + 2 sqrt(g h0) t``

    Ritter (1892), Die Fortpflanzung der Wasserwellen, Z. Ver. Dtsch. Ing. 36; shallow
    water, frictionless, infinitely long reservoir of depth h0 at x < x0, dry bed at
    x > x0, dam removed instantly at t = 0.
    """
    return x0 + 2.0 * math.sqrt(g * h0) * np.asarray(t, dtype=float)


def _fan_depth(xi, c0: float, g: float):
    """Depth in the centred rarefaction fan, xi = (x - x0)/t: ``(2 c0 - xi)^2 / (9 g)``."""
    return (2.0 * c0 - xi) ** 2 / (9.0 * g)


def ritter_depth(x, t: float, h0: float, x0: float = 0.0, g: float = G):
    """Depth h(x, t) of the dry-bed dam break (Ritter 1892) [m].

    With c0 = sqrt(g h0):

    * ``h = h0``                                   for x <= x0 - c0 t  (undisturbed)
    * ``h = (2 c0 - (x - x0)/t)^2 / (9 g)``        for x0 - c0 t < x < x0 + 2 c0 t
    * ``h = 0``                                    for x >= x0 + 2 c0 t (dry)

    Valid while the negative wave has not reached the reservoir's back wall
    (t < L / c0 for a reservoir of length L). At t <= 0 the initial step is returned.
    """
    x = np.asarray(x, dtype=float)
    if t <= 0.0:
        return np.where(x <= x0, h0, 0.0)
    c0 = math.sqrt(g * h0)
    xi = (x - x0) / t
    h = np.where(xi <= -c0, h0, _fan_depth(xi, c0, g))
    return np.where(xi >= 2.0 * c0, 0.0, h)


def ritter_velocity(x, t: float, h0: float, x0: float = 0.0, g: float = G):
    """Depth-averaged velocity of the Ritter solution [m/s].

    ``u = 2/3 ((x - x0)/t + c0)`` in the fan x0 - c0 t < x < x0 + 2 c0 t, 0 behind it
    (and 0 on the dry bed ahead). Ritter (1892).
    """
    x = np.asarray(x, dtype=float)
    if t <= 0.0:
        return np.zeros_like(x)
    c0 = math.sqrt(g * h0)
    xi = (x - x0) / t
    u = 2.0 / 3.0 * (xi + c0)
    return np.where((xi <= -c0) | (xi >= 2.0 * c0), 0.0, u)


@dataclass(frozen=True)
class StokerState:
    """Wet-bed dam-break solution of Stoker (1957), Water Waves, ch. 10.

    Reservoir depth h0 (x < x0), tailwater depth hr (x > x0). The solution is a
    rarefaction fan from x0 - c0 t to x0 + (2 c0 - 3 cm) t, a constant state
    (hm, um) up to the bore at x0 + S t, then the undisturbed tailwater hr.
    """

    h0: float
    hr: float
    g: float
    c0: float  # sqrt(g h0) [m/s]
    cm: float  # wave celerity of the middle state [m/s]
    hm: float  # middle-state depth cm^2/g [m]
    um: float  # middle-state velocity 2 (c0 - cm) [m/s]
    bore_speed: float  # S [m/s]

    @property
    def fan_tail_speed(self) -> float:
        """Speed of the fan's downstream end, um - cm = 2 c0 - 3 cm [m/s]."""
        return self.um - self.cm


def _stoker_residual(cm: float, c0: float, ghr: float) -> float:
    """``-8 g hr cm^2 (c0 - cm)^2 + (cm^2 - g hr)^2 (cm^2 + g hr)`` (Stoker 1957)."""
    cm2 = cm * cm
    return -8.0 * ghr * cm2 * (c0 - cm) ** 2 + (cm2 - ghr) ** 2 * (cm2 + ghr)


def stoker(h0: float, hr: float, g: float = G) -> StokerState:
    """Solve Stoker's wet-bed dam break for the middle state and the bore speed.

    cm solves ``-8 g hr cm^2 (c0 - cm)^2 + (cm^2 - g hr)^2 (cm^2 + g hr) = 0`` with
    c0 = sqrt(g h0), on the bracket sqrt(g hr) < cm < c0 (the residual is negative at
    the lower end and positive at the upper end; found by bisection to round-off).
    Then ``hm = cm^2/g``, ``um = 2 (c0 - cm)`` and the bore speed
    ``S = 2 cm^2 (c0 - cm) / (cm^2 - g hr)``.

    Stoker (1957), Water Waves, Interscience, ch. 10.8; as used for the Janosi et al.
    (2004) wet-bed case in the thesis (paper B): h0 = 0.15, hr = 0.018 gives
    hm = 0.0634 m, um = 0.849 m/s, S = 1.186 m/s.
    """
    if not (h0 > 0.0):
        raise ValueError(f"stoker: h0 must be > 0, got {h0!r}")
    if not (0.0 < hr < h0):
        raise ValueError(
            f"stoker: hr must satisfy 0 < hr < h0 = {h0!r}, got {hr!r} "
            "(hr = 0 is the dry bed: use ritter_depth)"
        )
    c0 = math.sqrt(g * h0)
    ghr = g * hr
    lo, hi = math.sqrt(ghr), c0
    f_lo = _stoker_residual(lo, c0, ghr)
    if not (f_lo < 0.0 < _stoker_residual(hi, c0, ghr)):
        raise RuntimeError("stoker: root not bracketed (should not happen for 0 < hr < h0)")
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid <= lo or mid >= hi:  # interval at round-off
            break
        f_mid = _stoker_residual(mid, c0, ghr)
        if f_mid == 0.0:
            lo = hi = mid
            break
        if (f_mid < 0.0) == (f_lo < 0.0):
            lo, f_lo = mid, f_mid
        else:
            hi = mid
    cm = 0.5 * (lo + hi)
    return StokerState(
        h0=h0,
        hr=hr,
        g=g,
        c0=c0,
        cm=cm,
        hm=cm * cm / g,
        um=2.0 * (c0 - cm),
        bore_speed=2.0 * cm * cm * (c0 - cm) / (cm * cm - ghr),
    )


def stoker_depth(x, t: float, h0: float, hr: float, x0: float = 0.0, g: float = G):
    """Depth h(x, t) of Stoker's wet-bed dam break [m].

    With the state of `stoker` (c0, cm, hm, S) and xi = (x - x0)/t:

    * ``h0``                          for xi <= -c0
    * ``(2 c0 - xi)^2 / (9 g)``       for -c0 < xi < 2 c0 - 3 cm  (rarefaction fan)
    * ``hm = cm^2 / g``               for 2 c0 - 3 cm <= xi < S    (middle state)
    * ``hr``                          for xi >= S                  (ahead of the bore)

    Stoker (1957), Water Waves, ch. 10.8. Frictionless, instantaneous dam removal
    (a real gate lifted at finite speed, as in Janosi et al. 2004, lags it).
    """
    x = np.asarray(x, dtype=float)
    if t <= 0.0:
        return np.where(x <= x0, h0, hr)
    s = stoker(h0, hr, g)
    xi = (x - x0) / t
    h = np.where(xi <= -s.c0, h0, _fan_depth(xi, s.c0, g))
    h = np.where(xi >= s.fan_tail_speed, s.hm, h)
    return np.where(xi >= s.bore_speed, hr, h)


def hydrostatic_pressure(depth, rho: float = 1000.0, g: float = G):
    """Hydrostatic gauge pressure ``p = rho g depth`` [Pa] (depth below the surface)."""
    return rho * g * np.asarray(depth, dtype=float)


# --------------------------------------------------------------------------------------
# Hydraulic jump
# --------------------------------------------------------------------------------------
def froude(v, d, g: float = G):
    """Froude number of an open-channel flow, ``Fr = v / sqrt(g d)`` (thesis ch. 2)."""
    return np.asarray(v, dtype=float) / np.sqrt(g * np.asarray(d, dtype=float))


def belanger_d2(d1, fr1):
    """Sequent (conjugate) depth of a hydraulic jump [m].

    ``d2 = d1 (sqrt(1 + 8 Fr1^2) - 1) / 2``, Fr1 = v1 / sqrt(g d1).

    Bélanger (1828); momentum balance on a horizontal, frictionless, rectangular
    channel (thesis ch. 2, eq. of the conjugate depths).
    """
    fr1 = np.asarray(fr1, dtype=float)
    return np.asarray(d1, dtype=float) * (np.sqrt(1.0 + 8.0 * fr1**2) - 1.0) / 2.0


def subcritical_depth_of_momentum(q, specific_force, g: float = 9.81) -> float:
    """The subcritical depth d [m] of a uniform flow q [m^2/s] whose specific force per
    unit width is M [m^2]: the root d > yc = (q^2 / g)^(1/3) of

    ``M = q^2 / (g d) + d^2 / 2``

    (momentum function of a rectangular channel, Chanson 2004, The Hydraulics of Open
    Channel Flow, 2nd ed., ch. 5; Bélanger's d2 is this root for M of the inflow).
    With M = beta q^2 / (g d) + d^2 / 2 measured at a section whose velocity profile is
    not yet uniform (beta > 1), it is the depth the flow reaches once the profile has
    flattened with no force on the way (horizontal, frictionless). Bisection to 1e-12 m;
    ValueError when M is below the critical flow's minimum 1.5 yc^2 (no subcritical root)."""
    q, m = float(q), float(specific_force)
    yc = (q * q / g) ** (1.0 / 3.0)
    if not (math.isfinite(m) and m >= 1.5 * yc * yc):
        raise ValueError(f"specific force {m!r} m^2 is below the critical minimum "
                         f"1.5 yc^2 = {1.5 * yc * yc:.6g} m^2 for q = {q:g} m^2/s")
    lo, hi = yc, max(2.0 * yc, math.sqrt(2.0 * m))  # M(hi) >= hi^2 / 2 >= m
    while hi - lo > 1e-12:
        mid = 0.5 * (lo + hi)
        if q * q / (g * mid) + 0.5 * mid * mid < m:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def hager_roller_length(d1, fr1):
    """Length of the jump roller [m] (Hager, Bremen & Kawagoshi 1990).

    ``Lr / d1 = 160 tanh(Fr1 / 20) - 12``, valid for 2 < Fr1 < 16.

    Hager, Bremen & Kawagoshi (1990), Classical hydraulic jump: length of roller,
    J. Hydraul. Res. 28(5). Raises ValueError for any Fr1 outside the open interval.
    """
    fr1 = np.asarray(fr1, dtype=float)
    if np.any(~((fr1 > 2.0) & (fr1 < 16.0))):
        raise ValueError(
            f"hager_roller_length: Fr1 = {fr1.tolist()!r} outside its range of validity "
            "2 < Fr1 < 16 (Hager et al. 1990)"
        )
    return np.asarray(d1, dtype=float) * (160.0 * np.tanh(fr1 / 20.0) - 12.0)


CHANSON_VMAX_DECAY = 0.028  # k of Vmax / v1 = exp(-k (x - x1) / d1), Chanson (2010)


def chanson_vmax_decay(x, x1: float, d1: float):
    """Decay of the maximum velocity in the jump's shear layer, Vmax / v1.

    ``Vmax / v1 = exp(-0.028 (x - x1) / d1)`` for x >= x1 (toe at x1).

    Chanson (2010), Convective transport of air bubbles in strong hydraulic jumps,
    Int. J. Multiphase Flow 36(10); quoted in the thesis, paper C, eq. (3).
    """
    return np.exp(-CHANSON_VMAX_DECAY * (np.asarray(x, dtype=float) - x1) / d1)


def murzyn_chanson_fluctuation(fr1):
    """Peak free-surface fluctuation in a hydraulic jump, (eta' / d1)max.

    ``(eta' / d1)max = 0.116 (Fr1 - 1)^1.235``, eta' the standard deviation of the
    free-surface elevation.

    Murzyn & Chanson (2009), Free-surface fluctuations in hydraulic jumps: experimental
    observations, Exp. Therm. Fluid Sci. 33(7); quoted in the thesis, paper C, eq. (4).
    """
    return 0.116 * (np.asarray(fr1, dtype=float) - 1.0) ** 1.235


def chachereau_strouhal(fr1):
    """Dominant free-surface Strouhal number of a hydraulic jump.

    ``St_fs = F_fs d1 / v1 = 0.143 exp(-0.27 Fr1)``, F_fs the dominant free-surface
    fluctuation frequency; fitted for 2.4 <= Fr1 <= 6.5 (the range is taken inclusive:
    the experiments it was fitted on start at Fr1 = 2.4). Raises ValueError outside.

    Chachereau & Chanson (2011), Free-surface fluctuations and turbulence in hydraulic
    jumps, Exp. Therm. Fluid Sci. 35(6); quoted in the thesis, paper C, eq. (5)
    (the experiments themselves covered 2.4 < Fr1 < 5.1).
    """
    fr1 = np.asarray(fr1, dtype=float)
    if np.any(~((fr1 >= 2.4) & (fr1 <= 6.5))):
        raise ValueError(
            f"chachereau_strouhal: Fr1 = {fr1.tolist()!r} outside the fitted range "
            "2.4 <= Fr1 <= 6.5 (Chachereau & Chanson 2011)"
        )
    return 0.143 * np.exp(-0.27 * fr1)


def jump_type(fr1: float) -> str:
    """Chow's (1959) classification of a hydraulic jump by its inflow Froude number.

    undular 1-1.7, weak 1.7-2.5, oscillating 2.5-4.5, steady 4.5-9, strong > 9;
    ``"none"`` for Fr1 <= 1 (subcritical inflow). Chow (1959), Open-Channel Hydraulics.
    """
    if fr1 <= 1.0:
        return "none"
    for upper, name in ((1.7, "undular"), (2.5, "weak"), (4.5, "oscillating"), (9.0, "steady")):
        if fr1 < upper:
            return name
    return "strong"


@dataclass(frozen=True)
class ChachereauCase:
    """One experiment of Chachereau & Chanson (2010, 2011) (thesis paper D, table 1).

    Flume 0.5 m wide, 3.2 m long, side walls 0.45 m high; sluice-gate opening 0.036 m
    above the bed; the jump toe is held at x1 = 1.5 m downstream of the gate. d2 is
    measured (not Bélanger's).
    """

    case: int
    Q: float  # flow rate [m^3/s]
    d1: float  # inflow depth at the toe [m]
    fr1: float  # inflow Froude number (as tabulated, two significant digits)
    d2: float  # measured downstream depth [m]
    width: float = 0.5  # [m]
    gate_opening: float = 0.036  # [m]
    toe_x: float = 1.5  # jump toe downstream of the gate [m]

    @property
    def q(self) -> float:
        """Flow rate per unit width Q / width [m^2/s]."""
        return self.Q / self.width

    @property
    def v1(self) -> float:
        """Inflow velocity q / d1 [m/s]."""
        return self.q / self.d1

    @property
    def fr1_from_flow(self) -> float:
        """Fr1 recomputed from the flow, v1 / sqrt(g d1) with g = 9.81.

        Agrees with the tabulated `fr1` to within 0.05 for every case but case 8, where
        Q and d1 give 3.90 against the tabulated 4.4 (the thesis's table 1 reads so too;
        Chachereau & Chanson's own report was not available to settle which is right).
        """
        return self.v1 / math.sqrt(G * self.d1)


CHACHEREAU_CHANSON_CASES: tuple[ChachereauCase, ...] = tuple(
    ChachereauCase(case=c, Q=q, d1=d1, fr1=fr, d2=d2)
    for c, q, d1, fr, d2 in (
        (1, 0.033, 0.042, 2.4, 0.1247),
        (2, 0.0365, 0.0425, 2.7, 0.1414),
        (3, 0.04, 0.0438, 2.8, 0.1576),
        (4, 0.0446, 0.0454, 2.9, 0.1785),
        (5, 0.0468, 0.0444, 3.2, 0.187),
        (6, 0.049, 0.0442, 3.4, 0.1963),
        (7, 0.0515, 0.0412, 3.9, 0.2068),
        (8, 0.0545, 0.043, 4.4, 0.219),
        (9, 0.0573, 0.0378, 5.0, 0.235),
        (10, 0.0627, 0.0395, 5.1, 0.257),
    )
)
"""The ten Chachereau & Chanson (2010, 2011) cases, from thesis paper D, table 1 (as
copied in the project's shared reference notes (reference/README.md) when this table
was written; see benchmarks/reference/PROVENANCE.md)."""


# --------------------------------------------------------------------------------------
# Spillway: WES standard ogee crest
# --------------------------------------------------------------------------------------
def wes_ogee_profile(x, hd: float):
    """WES standard ogee crest, vertical upstream face, downstream of the crest [m].

    ``y / Hd = -0.5 (x / Hd)^1.85`` for x >= 0, origin at the crest, y up (so y <= 0),
    Hd the design head.

    US Army Corps of Engineers, Hydraulic Design Criteria, sheets 111-1 to 111-2/1
    (Waterways Experiment Station); equivalently x^1.85 = 2 Hd^0.85 (-y).
    """
    x = np.asarray(x, dtype=float)
    if np.any(x < 0.0):
        raise ValueError("wes_ogee_profile: the formula holds downstream of the crest, x >= 0")
    return -0.5 * hd * (x / hd) ** 1.85


def wes_tangent_point(slope: float, hd: float) -> tuple[float, float]:
    """Point where the WES ogee profile meets a straight chute of slope S [m].

    ``x_t / Hd = 1.096 S^1.176``, drop below the crest ``0.592 S^2.176 Hd``, with
    S = |dy/dx| of the chute (the sign is ignored). Returned as (x_t, y_t) in the
    coordinates of `wes_ogee_profile` (crest at the origin, y up: y_t < 0). Follows from
    dy/dx = -0.925 (x/Hd)^0.85 = -S; USACE Hydraulic Design Criteria 111-series.
    """
    s = abs(slope)
    if s == 0.0:
        raise ValueError("wes_tangent_point: a horizontal chute (S = 0) has no tangent point")
    return 1.096 * s**1.176 * hd, -0.592 * s**2.176 * hd


def crest_discharge(C: float, L: float, He):
    """Free-flow discharge over a spillway crest [m^3/s].

    ``Q = C L He^1.5``, C the discharge coefficient in SI units (about 2.1-2.2 near the
    design head for a WES crest), L the crest length [m], He the energy head above the
    crest [m]. USACE Hydraulic Design Criteria 111-series; USBR Design of Small Dams.
    """
    return C * L * np.asarray(He, dtype=float) ** 1.5
