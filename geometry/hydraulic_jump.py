"""Hydraulic-jump scene: a horizontal flume with a supercritical inflow and a tailwater.

The Chachereau & Chanson (2010, 2011) flume (thesis paper D; shared reference notes):
0.5 m wide, 3.2 m long, sluice-gate opening 0.036 m above a horizontal bed, the jump toe
held 1.5 m downstream of the gate. One gmsh model per call, extracted into a
`SceneGeometry` (geometry/gmsh_model.py); the 2D section is the x-z plane, `width` is
only recorded (for a later 3D extrusion and for Q = q * width).

Coordinates (metres): bed at z = 0, x = 0 at the downstream face of the gate (``tank``
layout) or at the inlet (``inflow`` layout); the toe is expected at x = toe_distance;
the channel ends at x = channel_length (the outlet).

Layouts
-------
``tank`` (the thesis's approach, paper D): an upstream tank [-t - tank_length, -t] x
[0, tank_depth] (region ``tank``, WATER; it includes the gap under the gate) behind a
fixed gate [-t, 0] (t = gate_thickness) whose lip is gate_opening above the bed: a flat
lip (``gate_lip="flat"``, a plate with sharp edges) or a semicircular one of diameter t
(``"round"``: Chachereau & Chanson's gate, a semicircular rounded shape 0.3 m across,
whose jet contracts only by the streamlines' curvature under it, Cc = 0.92,
`round_lip_contraction`; the arc is a polyline of GATE_ARC_SEGMENTS). The
gate is a notch of the fluid domain from the top down to the lip (not a SOLID region:
it does not move, so its particles are fixed walls and OpenFOAM sees a wall patch). The
gate's upstream face reaches the tank top (tank_height), its downstream face the channel
top (channel_height). With ``tank_inflow`` (default) the tank's back wall below
tank_depth is the INLET ``inlet``; above it, and the whole back wall without
``tank_inflow`` (a draining tank), it is a wall. ``tank_feed`` says what the inlet
holds: ``"level"`` (default) the tank level tank_depth (the flow is whatever the gate
passes at that head; q / tank_depth is only its design estimate), ``"flow"`` the flow q
(a pump, as the flume's: q enters at q / tank_depth over the inlet, and the level,
tank_depth at t = 0, rises or falls until the gate passes q; the tank's time constant
is tank_length / (dq_0/dH), about 5.6 s for case 5's default tank).

``inflow``: the INLET ``inlet`` is the vertical segment (0, 0)-(0, d1): the prescribed
supercritical inflow (depth d1, velocity v1); the upstream end wall above it is a wall.

In both layouts the initial water downstream of the gate / inlet is a supercritical
layer d1 from x = 0 to the toe (region ``supercritical``) and the tailwater d2 from the
toe to the end (region ``tailwater``); the velocities that go with them (v1, q / d2) are
in ``parameters["derived"]``, the geometry holds no velocity. The rest is ``air`` (and
``air_tank`` above the tank water).

Tailwater control
-----------------
``outlet``: the whole downstream end (L, 0)-(L, channel_height) is the OUTLET ``outlet``;
the level d2 it holds is ``parameters["derived"]["outlet_level"]``; in the inflow layout,
where q is prescribed, ``outlet_speed_known`` says the outlet passes q at that level (an
SPH outlet then keeps its external speed at q / d2, see sph.open_boundaries).
``weir``: a sill [L - weir_length, L] x [0, weir_height] on the bed at the downstream end;
the water leaves over it through the OUTLET ``outlet`` (L, weir_height)-(L,
channel_height). The default weir height holds d2 with critical flow on a broad crest:
``w = d2 + q^2 / (2 g d2^2) - 3/2 (q^2/g)^(1/3)`` (specific energy upstream = sill +
1.5 critical depth); the default weir length, 5 critical depths, keeps the head/crest
ratio about 0.3 (the broad-crested range, Bos 1989: 0.08 < H/L < 0.33).

Boundaries (physical curves; polylines with the fluid on their left, see
geometry/gmsh_model.py): ``walls`` (WALL: bed -- including under the gate and the sill --
and the end walls), ``gate`` (WALL, tank layout: downstream face, lip, upstream face),
``inlet`` (INLET), ``outlet`` (OUTLET), ``atmosphere`` (ATMOSPHERE: the channel top and
the tank top). Disconnected pieces of one name are separate `Boundary` entries.

Probes: DepthProfile ``toe`` (x = 0 .. channel_length, the jump-toe tracker),
FlowSection ``Q_up`` at x = 0.1 toe_distance and ``Q_down`` one d2 upstream of the outlet
(or of the sill), DepthGauge ``d1`` at x = 0.8 toe_distance (between the gate and the
toe), ``d2`` at min(toe + 6 d2, x_end - d2) (the end of the jump, length about 6 d2, USBR;
x_end the outlet or the sill)
and, tank layout, ``tank_level`` mid-tank. All vertical probe lines span z = 0 to the top.
VelocityProfiles ``U0``, ``U1``, ... at x = toe_distance + k d1, k in VELOCITY_STATIONS
(those between ``Q_up`` and the ``d2`` gauge: not in an outlet's absorbing layer),
VELOCITY_POINTS points over z = 0 .. min(1.25 d2, top): the wall jet's velocity profiles for the decay of its maximum velocity.

Flow: exactly one of v1, fr1 (= v1 / sqrt(g d1)) and q (= d1 v1, per unit width) may be
given; none gives Chachereau & Chanson's case 5 (q = 0.0468 / 0.5 m^2/s with the default
d1 = 0.0444 m). d2 defaults to Bélanger's sequent depth
``d2 = d1 (sqrt(1 + 8 Fr1^2) - 1) / 2``. The tank depth defaults to the energy head of
the gate: the head that drives q through the opening without loss (Bernoulli from the
tank, approach velocity q / H, to the vena contracta y = Cc a),
``H + (q / H)^2 / (2 g) = y + q^2 / (2 g Cv^2 y^2)``, with Cc from the streamline
curvature under the round lip (`round_lip_contraction`: 0.920 for case 5, H = 0.437 m;
until 2026-12-24 Cc = 1, H = 0.377 m, a head that both solvers' gates passed 6-9 % short
of q through, as this Cc predicts) and GATE_CONTRACTION = 0.61 for the flat one (Cv =
velocity_coefficient, 1 by default). The
energy head at the toe, d1 + v1^2 / (2 g) (paper F's ``dup = d1 (Fr1^2 / 2 + 1)``), is
lower by the friction losses between the gate and the toe (case 5: 0.271 m against
0.437 m for the round lip) and drives about half of q through the real opening of a
flat-lipped gate -- what paper D found (flow rate about 50 % low; the opening had to be
enlarged 1.6-1.8 times). ``parameters["derived"]`` reports ``gate_q_estimate`` = Cc a
sqrt(2 g (H - Cc a)) and ``gate_opening_for_q`` (the lossless opening that passes q
under H).

`bbox` (the SPH domain): the fluid domain with a margin m = 0.1 * (top height) on the
sides and the bottom, and a top at 1.5 * (top height). `parameters` holds the builder's
arguments as plain data (except `out_dir`) plus ``derived``: the resolved numbers.
"""
from __future__ import annotations

import math
from pathlib import Path

from geometry.dam_break import _check, _plain, _positive
from geometry.gmsh_model import BoundarySpec, RegionSpec, build_scene_model
from geometry.model import BoundaryKind, RegionKind, SceneGeometry
from geometry.probes import DepthGauge, DepthProfile, FlowSection, VelocityProfile

G = 9.81  # [m/s^2], as benchmarks.analytic.G
GATE_CONTRACTION = 0.61  # contraction coefficient of a sharp-edged sluice gate (estimate only)
#: lip shape -> contraction coefficient Cc; None: from the lip's curvature
#: (`round_lip_contraction`)
GATE_LIPS = {"flat": GATE_CONTRACTION, "round": None}
GATE_ARC_SEGMENTS = 32  # polyline segments of a round lip's half circle
FLUME_LENGTH = 3.2  # Chachereau & Chanson's flume [m]: the shortest default channel
HEADROOM = 2.0
#: VelocityProfile stations, in inflow depths d1 from the expected toe: every 4 d1 from
#: 16 d1 upstream (a toe that settles upstream) to 32 d1 downstream of it (the developing
#: shear layer, where Chanson's (2010) maximum-velocity decay is fitted, past a toe that
#: settles downstream; no further than the d2 gauge), and the points of each over
#: 0 .. 1.25 d2.
VELOCITY_STATIONS = tuple(range(-16, 33, 4))
VELOCITY_POINTS = 40
"""The channel's default height is (1 + HEADROOM) d2: interFoam loses to the atmosphere
patch what its roller throws past the top (SPH's particles fall back), so the top must
stay clear of the splash. Measured at ci under a 2 d2 top: case 10 lost 61 % of q
through it (8 s), case 5 6.1 % (12 s; 1.1 % in 5 s); under 3 d2: case 10 0.3 % (8 s),
case 5 0.6 % (5 s) (2026-12-20/21)."""
CASE5_D1 = 0.0444  # Chachereau & Chanson case 5: d1 [m], Q = 0.0468 m^3/s over 0.5 m
CASE5_Q = 0.0468 / 0.5  # [m^2/s]
FR1_MAX = 20.0
LAYOUTS = ("tank", "inflow")
TAILWATER = ("outlet", "weir")
TANK_FEEDS = ("level", "flow")
SCENE = "hydraulic_jump"


def belanger_sequent(d1: float, fr1: float) -> float:
    """Bélanger's sequent depth ``d2 = d1 (sqrt(1 + 8 Fr1^2) - 1) / 2`` [m]."""
    return 0.5 * d1 * (math.sqrt(1.0 + 8.0 * fr1 * fr1) - 1.0)


def critical_depth(q: float) -> float:
    """Critical depth of a rectangular channel ``yc = (q^2 / g)^(1/3)`` [m]."""
    return (q * q / G) ** (1.0 / 3.0)


def broad_crested_weir_height(q: float, d2: float) -> float:
    """Sill height that holds d2 upstream with critical flow on a broad crest [m]:
    ``d2 + q^2 / (2 g d2^2) - 1.5 yc`` (lossless, upstream velocity head included)."""
    return d2 + q * q / (2.0 * G * d2 * d2) - 1.5 * critical_depth(q)


def gate_discharge(opening: float, head: float, cc: float = GATE_CONTRACTION) -> float:
    """Lossless free flow under a sluice gate, ``q = Cc a sqrt(2 g (H - Cc a))`` [m^2/s]."""
    y = cc * opening
    return y * math.sqrt(2.0 * G * (head - y)) if head > y else 0.0


def gate_opening_for(q: float, head: float, cc: float = GATE_CONTRACTION) -> float:
    """The opening a with gate_discharge(a, head) = q (the smaller root); nan if the head
    cannot pass q at any opening (q > the maximum, reached at Cc a = 2 H / 3)."""
    lo, hi = 0.0, 2.0 * head / 3.0
    if q > hi * math.sqrt(2.0 * G * (head - hi)):
        return float("nan")
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        if mid * math.sqrt(2.0 * G * (head - mid)) < q:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi) / cc


def round_lip_contraction(q: float, opening: float, radius: float, cv: float = 1.0) -> float:
    """Contraction coefficient Cc of the jet under a round lip of `radius`, from the
    streamline curvature at the gap (ideal flow, no loss beyond Cv).

    Under the lip's lowest point the streamlines are curved: straight on the flat bed
    (curvature 0), bent with the lip on its surface (1 / R). Fawer's (1937) assumption, the
    curvature varying linearly across the flow (Hager & Hutter 1984; Montes 1998, ch. 2),
    kappa(z) = z / (a R), with irrotational flow (du/dz = kappa u, the speed growing
    toward the centre of curvature, as in a free vortex) gives the gap's profile
    ``u(z) = u_L exp(beta (z^2 / a^2 - 1))``, beta = a / (2 R), with u_L the speed on the
    lip, where the free streamline leaves it at atmospheric pressure:
    ``u_L = Cv sqrt(2 g (E - a))`` (E the tank's energy head). The flow is
    ``q = a u_L I(beta)``, ``I(beta) = int_0^1 exp(beta (s^2 - 1)) ds
    = exp(-beta) sum_k beta^k / (k! (2k + 1))`` (0.924 for Chachereau & Chanson's lip,
    a / R = 0.24; a uniform gap, R -> inf, gives 1, a free vortex around the lip's
    centre (R / a) ln(1 + a / R) = 0.896). Downstream the streamlines straighten and the
    jet is uniform at the depth y of the same head and flow, ``E = y + q^2 / (2 g Cv^2
    y^2)`` (its supercritical root): Cc = y / a, 0.917-0.922 for cases 1-10 (q enters
    only through the small change of y with E). Measured against it (2026-12-22 runs), the
    tank fed with q (its level free) rose +15.5 / +15.0 / +16.2 % over the Cc = 1 head in
    interFoam for cases 1 / 5 / 8, where this Cc predicts +15.3 / +15.9 / +16.2 %.
    """
    a = opening
    beta = a / (2.0 * radius)
    term, series, k = 1.0, 1.0, 0
    while term > 1e-17 * series:
        k += 1
        term *= beta / k
        series += term / (2 * k + 1)
    lip_speed_head = (q / (cv * a * math.exp(-beta) * series)) ** 2 / (2.0 * G)  # E - a
    e = a + lip_speed_head
    jet = q * q / (2.0 * G * cv * cv)  # E = y + jet / y^2
    lo, hi = 0.0, (2.0 * jet) ** (1.0 / 3.0)  # the supercritical root lies below yc
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid + jet / (mid * mid) > e:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi) / a


def gate_head(q: float, opening: float, cc: float, cv: float = 1.0) -> float:
    """Tank depth H that passes q through the opening without loss [m]: Bernoulli from
    the tank (approach velocity q / H) to the vena contracta y = Cc a,
    ``H + (q / H)^2 / (2 g) = y + q^2 / (2 g Cv^2 y^2)``, solved for the deep root by
    fixed-point iteration from H = E (E the right-hand side; the approach head is small)."""
    y = cc * opening
    e = y + q * q / (2.0 * G * cv * cv * y * y)
    h = e
    for _ in range(100):
        h = e - (q / h) ** 2 / (2.0 * G)
    return h


def gate_flow(head: float, opening: float, cc: float, cv: float = 1.0) -> float:
    """Flow per unit width a tank of depth H drives through the opening [m^2/s]: the same
    Bernoulli balance as `gate_head` (approach velocity q / H, vena contracta y = Cc a),
    ``H + (q / H)^2 / (2 g) = y + q^2 / (2 g Cv^2 y^2)``, solved for q:
    ``q = Cv y H sqrt(2 g (H - y) / (H^2 - Cv^2 y^2))`` (0 when H <= y)."""
    y = cc * opening
    if head <= y:
        return 0.0
    return cv * y * head * math.sqrt(2.0 * G * (head - y) / (head * head - cv * cv * y * y))


def _gate_lip(lip: str, a: float, t: float) -> list[tuple[float, float]]:
    """The lip from the downstream face (x = 0) to the upstream one (x = -t), fluid below:
    flat: (0, a), (-t, a); round: a half circle of diameter t, lowest at (-t/2, a)."""
    if lip == "flat":
        return [(0.0, a), (-t, a)]
    r = 0.5 * t
    th = [-math.pi * k / GATE_ARC_SEGMENTS for k in range(GATE_ARC_SEGMENTS + 1)]
    return [(-r + r * math.cos(v), a + r + r * math.sin(v)) for v in th]


def _optional_positive(name: str, value) -> float | None:
    return None if value is None else _positive(name, value)


def _poly(*pts) -> tuple[tuple[float, float], ...]:
    """Polygon vertices with consecutive duplicates (and a repeated first vertex) dropped."""
    out: list[tuple[float, float]] = []
    for p in pts:
        p = (float(p[0]), float(p[1]))
        if not out or p != out[-1]:
            out.append(p)
    if len(out) > 1 and out[0] == out[-1]:
        out.pop()
    return tuple(out)


def _flow(d1: float, v1, fr1, q) -> tuple[float, float, float]:
    """(v1, Fr1, q) from d1 and at most one of v1, fr1, q (none: Chachereau case 5's q)."""
    given = [k for k, v in (("v1", v1), ("fr1", fr1), ("q", q)) if v is not None]
    _check(len(given) <= 1, "v1/fr1/q", dict(v1=v1, fr1=fr1, q=q),
           "at most one of v1, fr1 and q (the others follow from d1)")
    if v1 is not None:
        v = _positive("v1", v1)
    elif fr1 is not None:
        v = _positive("fr1", fr1) * math.sqrt(G * d1)
    else:
        v = (CASE5_Q if q is None else _positive("q", q)) / d1
    fr = v / math.sqrt(G * d1)
    field = given[0] if given else "d1"
    value = {"v1": v1, "fr1": fr1, "q": q}.get(field, d1)
    _check(1.0 < fr <= FR1_MAX, field, value,
           f"such that 1 < Fr1 = v1 / sqrt(g d1) <= {FR1_MAX:g} (got Fr1 = {fr:.4g}): "
           "the inflow must be supercritical")
    return v, fr, v * d1


def build_hydraulic_jump(*, layout: str = "tank", d1: float = CASE5_D1,
                         v1: float | None = None, fr1: float | None = None,
                         q: float | None = None, d2: float | None = None,
                         gate_opening: float = 0.036, gate_thickness: float = 0.025,
                         gate_lip: str = "flat",
                         toe_distance: float = 1.5, channel_length: float | None = None,
                         channel_height: float | None = None,
                         tank_length: float | None = None, tank_depth: float | None = None,
                         tank_height: float | None = None, velocity_coefficient: float = 1.0,
                         tank_inflow: bool = True, tank_feed: str = "level",
                         tailwater: str = "outlet",
                         weir_height: float | None = None, weir_length: float | None = None,
                         width: float | None = 0.5, profile_stations: int = 200,
                         out_dir: str | Path | None = None,
                         mesh_size: float | None = None) -> SceneGeometry:
    """A 2D hydraulic jump in a horizontal flume (see the module docstring).

    layout: ``"tank"`` (tank behind a fixed gate) or ``"inflow"`` (an inlet of depth d1).
    d1, v1 / fr1 / q: the supercritical inflow; d2: tailwater depth (default Bélanger).
    gate_opening, gate_thickness: the gate (tank layout; 0.025 m gives 3 wall layers at
    the thesis's dp = gate_opening / 5); gate_lip: "flat" or "round" (a half circle of
    diameter gate_thickness). toe_distance: expected toe, downstream of x = 0.
    channel_length: x = 0 to the outlet, default max(3.2, toe + 8 d2 [+ weir_length]).
    channel_height: default (1 + HEADROOM) d2 = 3 d2. tank_length: default 2 tank_depth.
    tank_depth: default `gate_head` (the lossless head for q through the opening).
    tank_height: default 1.25 tank_depth. tank_feed: ``"level"`` or ``"flow"`` (above).
    tailwater: ``"outlet"`` or ``"weir"`` (weir_height, weir_length: defaults above).
    width: channel width [m] (recorded only; None for a unit width). With `out_dir` the
    mesh is written to ``<out_dir>/hydraulic_jump.msh``. Raises ValueError naming the
    field before gmsh is called.
    """
    params = {k: _plain(v) for k, v in dict(
        layout=layout, d1=d1, v1=v1, fr1=fr1, q=q, d2=d2, gate_opening=gate_opening,
        gate_thickness=gate_thickness, gate_lip=gate_lip, toe_distance=toe_distance,
        channel_length=channel_length, channel_height=channel_height,
        tank_length=tank_length, tank_depth=tank_depth, tank_height=tank_height,
        velocity_coefficient=velocity_coefficient, tank_inflow=tank_inflow,
        tank_feed=tank_feed, tailwater=tailwater, weir_height=weir_height, weir_length=weir_length,
        width=width,
        profile_stations=profile_stations, mesh_size=mesh_size).items()}
    _check(layout in LAYOUTS, "layout", layout, f"one of {LAYOUTS}")
    _check(tailwater in TAILWATER, "tailwater", tailwater, f"one of {TAILWATER}")
    _check(gate_lip in GATE_LIPS, "gate_lip", gate_lip, f"one of {tuple(GATE_LIPS)}")
    _check(isinstance(tank_inflow, bool), "tank_inflow", tank_inflow, "True or False")
    _check(tank_feed in TANK_FEEDS, "tank_feed", tank_feed, f"one of {TANK_FEEDS}")
    _check(isinstance(profile_stations, int) and not isinstance(profile_stations, bool)
           and profile_stations >= 2, "profile_stations", profile_stations, "an integer >= 2")
    _optional_positive("mesh_size", mesh_size)
    _optional_positive("width", width)
    tank = layout == "tank"
    d1 = _positive("d1", d1)
    v1, fr, qq = _flow(d1, v1, fr1, q)
    yc = critical_depth(qq)
    d2_belanger = belanger_sequent(d1, fr)
    d2 = d2_belanger if d2 is None else _positive("d2", d2)
    _check(d2 > yc, "d2", d2, f"> the critical depth (q^2/g)^(1/3) = {yc:.6g} m "
           "(the tailwater must be subcritical)")
    x_toe = _positive("toe_distance", toe_distance)

    w = wl = 0.0
    if tailwater == "weir":
        w = broad_crested_weir_height(qq, d2) if weir_height is None \
            else _positive("weir_height", weir_height)
        _check(w < d2, "weir_height", w, f"< d2 = {d2:.6g} m (the sill must be submerged)")
        wl = 5.0 * yc if weir_length is None else _positive("weir_length", weir_length)
    L = max(FLUME_LENGTH, x_toe + 8.0 * d2 + wl) if channel_length is None \
        else _positive("channel_length", channel_length)
    x_sill = L - wl
    _check(x_toe + 2.0 * d2 <= x_sill + 1e-12, "channel_length", L,
           f">= toe_distance + 2 d2{' + weir_length' if wl else ''} = {x_toe + 2 * d2 + wl:.6g} m"
           " (room for the tailwater between the toe and the outlet)")
    Hc = (1.0 + HEADROOM) * d2 if channel_height is None \
        else _positive("channel_height", channel_height)
    _check(Hc > d2, "channel_height", Hc, f"> d2 = {d2:.6g} m")

    # the tank layout's fields are checked in both layouts (the inflow layout ignores them)
    a = _positive("gate_opening", gate_opening)
    t = _positive("gate_thickness", gate_thickness)
    cv = _positive("velocity_coefficient", velocity_coefficient)
    _check(cv <= 1.0, "velocity_coefficient", cv, "0 < velocity_coefficient <= 1")
    for name, value in (("tank_length", tank_length), ("tank_depth", tank_depth),
                        ("tank_height", tank_height)):
        _optional_positive(name, value)
    Lt = H = Ht = 0.0
    if tank:
        _check(a < Hc, "gate_opening", a, f"< channel_height = {Hc:.6g} m")
        cc = GATE_LIPS[gate_lip]
        lip_top = a + (0.5 * t if gate_lip == "round" else 0.0)
        if tank_depth is None:  # the lossless head: the opening must make a supercritical jet
            yc = critical_depth(qq)
            # a flat lip's jet, Cc a; a round lip's gap itself (its Cc follows from the gap)
            jet = 1.0 if cc is None else cc
            gap = "gap" if cc is None else f"jet (Cc a, Cc = {cc:g} for the {gate_lip} lip)"
            _check(jet * a < yc, "gate_opening", a,
                   f"< {yc / jet:.6g} m for q = {qq:.6g} m^2/s: its {gap} must be below "
                   f"the critical depth {yc:.6g} m, or the gate does not control the flow and no "
                   "tank head exists (lower the opening or raise q)")
        if cc is None:  # the round lip: the gap's streamline curvature (supercritical gap)
            cc = round_lip_contraction(qq, a, 0.5 * t, cv)
        if tank_depth is None:
            H = gate_head(qq, a, cc, cv)
            _check(H > lip_top, "gate_opening", a,
                   f"such that the lossless head for q = {qq:.6g} m^2/s ({H:.6g} m) stands above the "
                   f"gate lip's top = {lip_top:.6g} m (the opening plus the radius of a round lip): "
                   "lower the opening, raise q, or give tank_depth")
        else:
            H = float(tank_depth)
            _check(H > lip_top, "tank_depth", H, f"> the gate lip's top = {lip_top:.6g} m "
                   "(gate_opening, plus the radius of a round lip)")
        Lt = 2.0 * H if tank_length is None else float(tank_length)
        Ht = 1.25 * H if tank_height is None else float(tank_height)
        _check(Ht > H, "tank_height", Ht, f"> tank_depth = {H:.6g} m")
    else:
        t = 0.0

    # ---------------------------------------------------------------- regions
    bed_end = [((x_sill, 0.0), (x_sill, w)), ((x_sill, w), (L, w))] if w > 0 else []
    tail = _poly((x_toe, 0.0), (x_sill, 0.0), (x_sill, w), (L, w), (L, d2), (x_toe, d2))
    regions = [RegionSpec("supercritical", RegionKind.WATER,
                          _poly((0, 0), (x_toe, 0), (x_toe, d1), (0, d1))),
               RegionSpec("tailwater", RegionKind.WATER, tail)]
    xb = -t - Lt
    if tank:
        lip = _gate_lip(gate_lip, a, t)
        regions.insert(0, RegionSpec("tank", RegionKind.WATER,
                                     _poly((xb, 0), (0, 0), *lip, (-t, H), (xb, H))))
        z_lip = lip[0][1]  # where the lip meets the downstream face
        gap_side = [(0.0, Hc), (0.0, z_lip), (0.0, d1)] if d1 < z_lip else [(0.0, Hc), (0.0, d1)]
        regions.append(RegionSpec("air", RegionKind.AIR, _poly(
            (0, d1), (x_toe, d1), (x_toe, d2), (L, d2), (L, Hc), *gap_side)))
        regions.append(RegionSpec("air_tank", RegionKind.AIR,
                                  _poly((xb, H), (-t, H), (-t, Ht), (xb, Ht))))
    else:
        regions.append(RegionSpec("air", RegionKind.AIR, _poly(
            (0, d1), (x_toe, d1), (x_toe, d2), (L, d2), (L, Hc), (0, Hc))))

    # ---------------------------------------------------------------- boundaries
    x0 = xb if tank else 0.0
    walls = [((x0, 0.0), (x_sill, 0.0))] + bed_end
    if tank and tank_inflow:
        walls.append(((xb, H), (xb, Ht)))
        inlet = ((xb, 0.0), (xb, H))
    elif tank:
        walls.append(((xb, Ht), (xb, 0.0)))
        inlet = None
    else:
        walls.append(((0.0, d1), (0.0, Hc)))
        inlet = ((0.0, 0.0), (0.0, d1))
    boundaries = [BoundarySpec("walls", BoundaryKind.WALL, tuple(walls))]
    if tank:
        gate_line = [(0.0, Hc), *lip, (-t, Ht)]
        boundaries.append(BoundarySpec("gate", BoundaryKind.WALL, tuple(
            (p0, p1) for p0, p1 in zip(gate_line[:-1], gate_line[1:]))))
    if inlet is not None:
        boundaries.append(BoundarySpec("inlet", BoundaryKind.INLET, (inlet,)))
    boundaries.append(BoundarySpec("outlet", BoundaryKind.OUTLET, (((L, w), (L, Hc)),)))
    atm = [((L, Hc), (0.0, Hc))] + ([((-t, Ht), (xb, Ht))] if tank else [])
    boundaries.append(BoundarySpec("atmosphere", BoundaryKind.ATMOSPHERE, tuple(atm)))

    # ---------------------------------------------------------------- probes
    x_d2 = min(x_toe + 6.0 * d2, x_sill - d2)
    probes = [DepthProfile(name="toe", x0=0.0, x1=L, n=profile_stations, z_bed=0.0, z_top=Hc),
              FlowSection(name="Q_up", x=0.1 * x_toe, z0=0.0, z1=Hc),
              FlowSection(name="Q_down", x=x_sill - d2, z0=0.0, z1=Hc),
              FlowSection(name="Q_d2", x=x_d2, z0=0.0, z1=Hc),
              DepthGauge(name="d1", x=0.8 * x_toe, z_bed=0.0, z_top=Hc),
              DepthGauge(name="d2", x=x_d2, z_bed=0.0, z_top=Hc)]
    if tank:
        probes.append(DepthGauge(name="tank_level", x=0.5 * (xb - t), z_bed=0.0, z_top=Ht))
    stations = [x_toe + k * d1 for k in VELOCITY_STATIONS if 0.1 * x_toe < x_toe + k * d1 <= x_d2]
    probes += [VelocityProfile(name=f"U{i}", x=x, z0=0.0, z1=min(1.25 * d2, Hc), n=VELOCITY_POINTS)
               for i, x in enumerate(stations)]

    params["derived"] = dict(
        q=qq, v1=v1, fr1=fr, d2=d2, d2_belanger=d2_belanger, critical_depth=yc,
        fr2=qq / d2 / math.sqrt(G * d2), Q=None if width is None else qq * float(width),
        channel_length=L, channel_height=Hc, toe_x=x_toe,
        inlet=(dict(kind=tank_feed, level=H, velocity=qq / H) if tank and tank_inflow else
               None if tank else dict(kind="velocity", depth=d1, velocity=v1)),
        outlet_level=d2 if tailwater == "outlet" else None, outlet_mean_speed=qq / d2,
        outlet_speed_known=not tank,  # the inflow layout prescribes q: the outlet passes q / d2
        weir_height=w if tailwater == "weir" else None,
        weir_length=wl if tailwater == "weir" else None,
        initial_velocity=dict(supercritical=v1, tailwater=qq / d2),
        x_d1=0.8 * x_toe, x_d2=x_d2, x_q_up=0.1 * x_toe, x_q_down=x_sill - d2)
    if tank:
        params["derived"].update(
            tank_depth=H, tank_length=Lt, tank_height=Ht, gate_x=(-t, 0.0), gate_opening=a,
            gate_contraction=cc, gate_q_estimate=gate_discharge(a, H, cc),
            gate_opening_for_q=gate_opening_for(qq, H, cc))

    msh = None if out_dir is None else Path(out_dir) / f"{SCENE}.msh"
    model = build_scene_model(regions, boundaries, mesh_size=mesh_size, msh_path=msh,
                              model_name=SCENE)
    top = max(Hc, Ht)
    m = 0.1 * top
    return SceneGeometry(scene=SCENE, dim=2, regions=model.regions,
                         boundaries=model.boundaries, probes=tuple(probes),
                         domain_polygon=model.domain_polygon,
                         bbox=(x0 - m, -m, L + m, 1.5 * top), msh_path=model.msh_path,
                         parameters=params)
