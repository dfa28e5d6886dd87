"""Spillway-chute scene: reservoir, WES standard ogee crest, straight chute, stilling basin.

A parametric 2D section (x-z plane) of an ogee spillway in a horizontal laboratory
channel, by default near the thesis's Vattenfall model (paper E: channel 0.77 m wide,
Q = 49.6 l/s, supercritical depth about 27 mm, Fr1 about 4.6; the laser-scanned chute
is not available, so the chute is parametric). `width` is only recorded (for a later
3D extrusion over the channel width and for Q = q * width).

Coordinates (metres): crest at x = 0, z = z_c; basin floor at z = 0; reservoir floor at
z_r = z_c - crest_height (P). Without `chute_length` the chute runs down to the
reservoir floor level (the dam stands on the channel floor: z_r = 0, z_c = P); with it
the basin floor lies chute_length * sin(atan S) below the tangent point.

Crest shape (USACE Hydraulic Design Criteria 111-2/1, vertical upstream face):

* downstream of the crest, x >= 0: ``y / Hd = -0.5 (x / Hd)^1.85`` (y = z - z_c) down to
  the tangent point with the chute, where dy/dx = -0.925 (x/Hd)^0.85 = -S:
  ``x_t = Hd (S / 0.925)^(1/0.85)`` (= 1.096 S^1.176 Hd), ``y_t = -0.5 Hd (x_t/Hd)^1.85``
  (= -0.592 S^2.176 Hd);
* upstream of the crest: the USACE three-radius quadrant -- R1 = 0.5 Hd from the crest to
  x = -0.175 Hd, R2 = 0.2 Hd to x = -0.276 Hd, R3 = 0.04 Hd to the vertical upstream face
  at x = -0.2818 Hd, z = z_c - 0.136 Hd; each arc tangent to the next, R1 tangent to the
  horizontal at the crest, R3 to the vertical face. (The older two-radius form R1 = 0.5
  Hd, R2 = 0.2 Hd with the face at -0.282 Hd is not tangent-continuous: an R2 arc tangent
  to R1 at -0.175 Hd turns vertical at -0.305 Hd. R3 closes that gap exactly.)

The curved parts are sampled as a polyline: `crest_points` segments downstream (uniform
in x), and about crest_points / 2 over the quadrant (by arc length, uniform in angle per arc).

Regions: ``reservoir`` (WATER, at rest up to z_c + He: the energy head is the level of
still water) between the upstream boundary and the crest section x = 0; ``tailwater``
(WATER, depth d_tail above the basin floor, from where its surface meets the chute to the
outlet; d_tail must stay below the crest); ``air`` (the rest). The dam is the notch of the
fluid domain under the bed polyline (not a region).

Boundaries: ``walls`` (WALL: reservoir floor, upstream face, crest, chute, basin floor;
and the upstream end above the inlet), ``inlet`` (INLET: the upstream end from the
reservoir floor to z_c + He, where the head He is held), ``outlet`` (OUTLET: the whole
downstream end, holding d_tail, ``parameters["derived"]["outlet_level"]``),
``atmosphere`` (ATMOSPHERE: the top).

Probes: FlowSection ``Q_crest`` (x = 0, crest to top), ``Q_toe`` (at the chute toe) and
``Q_down`` (one d_tail before the outlet); DepthGauge ``d_toe`` at the toe, ``d2`` at
min(toe + 6 d_tail, end - d_tail) and ``head`` 3.5 Hd upstream of the crest (3-4 Hd, the
usual head-measuring section; it reads the depth above the reservoir floor, the head on
the crest is that minus P); DepthProfile ``toe`` along the basin (toe to outlet) and
``chute`` from the crest section to the toe (stations at the toe profile's spacing; the
water stored between Q_crest and Q_toe is its integral, the chute's continuity check).

Defaults: q = 0.0496 / 0.77 m^2/s; Hd = (q / C)^(2/3) = 0.0956 m with C = 2.18 m^0.5/s
(USBR Design of Small Dams, high crest at the design head: C0 = 3.95 ft^0.5/s); He = Hd;
P = 0.22 m (P/Hd = 2.3, a "high" crest, P/Hd >= 1.33, so C is near its high-dam value);
then the lossless energy balance at the toe (z_c + He = d1 + q^2 / (2 g d1^2)) gives the
thesis's supercritical depth d1 = 27 mm and Fr1 = 4.6. S = 0.8 (V:H, 38.7 degrees): a
moderate outlet-chute slope that leaves a straight chute about 3 Hd long between the
tangent point and the toe (a steep dam face, S = 1.3-1.4, would leave only 1.5 Hd).
d_tail: Bélanger's sequent depth of that lossless toe flow (the jump sits at the toe in
frictionless theory; real friction raises d1 and lowers the needed sequent depth, so
the jump is then slightly submerged). basin_length: 8 d_tail; reservoir_length (crest
to inlet): max(10 Hd, 2 (z_c + He - z_r)); height (top above the basin floor):
max(z_c + 2 He, 2 d_tail).

`bbox` (the SPH domain): the fluid domain with a margin m = 0.1 * (its height) on the
sides and the bottom and a top at z_min + 1.5 * (its height). `parameters`: the
builder's arguments as plain data (except `out_dir`) and ``derived`` (resolved numbers).
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from geometry.dam_break import _check, _plain, _positive
from geometry.gmsh_model import BoundarySpec, RegionSpec, build_scene_model
from geometry.model import BoundaryKind, RegionKind, SceneGeometry
from geometry.probes import DepthGauge, DepthProfile, FlowSection

G = 9.81  # [m/s^2], as benchmarks.analytic.G
SCENE = "spillway_chute"
VATTENFALL_Q = 0.0496  # [m^3/s], thesis paper E
VATTENFALL_WIDTH = 0.77  # [m]
DEFAULT_C = 2.18  # crest discharge coefficient at the design head, SI [m^0.5/s]
DEFAULT_HD = (VATTENFALL_Q / VATTENFALL_WIDTH / DEFAULT_C) ** (2.0 / 3.0)  # 0.0956 m
DEFAULT_CREST_HEIGHT = 0.22
DEFAULT_SLOPE = 0.8
# USACE three-radius upstream quadrant: (radius / Hd, x / Hd where the arc ends)
QUADRANT = ((0.5, -0.175), (0.2, -0.276), (0.04, None))  # None: ends vertical


def wes_profile(x, hd: float):
    """WES crest downstream of the crest, ``y = -0.5 Hd (x / Hd)^1.85`` (x >= 0) [m]."""
    return -0.5 * hd * (np.asarray(x, dtype=float) / hd) ** 1.85


def wes_tangent(slope: float, hd: float) -> tuple[float, float]:
    """Tangent point (x_t, y_t) of the WES profile with a chute of slope S = -dy/dx."""
    xt = hd * (slope / 0.925) ** (1.0 / 0.85)
    return xt, float(wes_profile(xt, hd))


def upstream_quadrant(hd: float, n: int = 20) -> np.ndarray:
    """USACE three-radius quadrant from the top of the vertical face to the crest (0, 0).

    (m, 2) points (x, y), y up, crest at the origin; about n segments in all, shared
    among the arcs by arc length (uniform in angle on each arc, at least 2 per arc).
    The first point is the face top (-0.2818 Hd, -0.136 Hd), where the tangent is
    vertical.
    """
    arcs = []  # (centre, radius, start angle, end angle), walking upstream from the crest
    centre, angle = np.array([0.0, -0.5 * hd]), 0.5 * math.pi
    prev_r = None
    for r_rel, x_end in QUADRANT:
        r = r_rel * hd
        if prev_r is not None:  # internally tangent to the previous arc at its end point
            p = centre + prev_r * np.array([math.cos(angle), math.sin(angle)])
            centre = p - r * np.array([math.cos(angle), math.sin(angle)])
        end = math.pi if x_end is None else math.acos((x_end * hd - centre[0]) / r)
        arcs.append((centre.copy(), r, angle, end))
        angle, prev_r = end, r
    total = sum(r * (a1 - a0) for _, r, a0, a1 in arcs)
    pts = []
    for c, r, a0, a1 in reversed(arcs):
        k = max(2, math.ceil(n * r * (a1 - a0) / total))
        th = np.linspace(a1, a0, k + 1)
        seg = np.column_stack([c[0] + r * np.cos(th), c[1] + r * np.sin(th)])
        pts.append(seg if not pts else seg[1:])
    out = np.vstack(pts)
    out[-1] = (0.0, 0.0)
    return out


def supercritical_depth(q: float, energy: float) -> float:
    """Supercritical root d < yc of ``d + q^2 / (2 g d^2) = energy`` (bisection) [m]."""
    yc = (q * q / G) ** (1.0 / 3.0)
    if energy < 1.5 * yc:
        return float("nan")
    lo, hi = 1e-9 * yc, yc  # the specific energy falls from +inf to 1.5 yc on (0, yc)
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid + q * q / (2.0 * G * mid * mid) > energy:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def _optional_positive(name: str, value) -> float | None:
    return None if value is None else _positive(name, value)


def _dedupe(pts) -> list[tuple[float, float]]:
    out: list[tuple[float, float]] = []
    for p in pts:
        p = (float(p[0]), float(p[1]))
        if not out or math.hypot(p[0] - out[-1][0], p[1] - out[-1][1]) > 1e-12:
            out.append(p)
    if len(out) > 1 and math.hypot(out[0][0] - out[-1][0], out[0][1] - out[-1][1]) <= 1e-12:
        out.pop()
    return out


def build_spillway_chute(*, hd: float = DEFAULT_HD, head: float | None = None,
                         crest_height: float = DEFAULT_CREST_HEIGHT,
                         slope: float = DEFAULT_SLOPE, chute_length: float | None = None,
                         basin_length: float | None = None, tail_depth: float | None = None,
                         reservoir_length: float | None = None, height: float | None = None,
                         discharge_coefficient: float = DEFAULT_C, crest_points: int = 40,
                         width: float | None = VATTENFALL_WIDTH, profile_stations: int = 200,
                         out_dir: str | Path | None = None,
                         mesh_size: float | None = None) -> SceneGeometry:
    """A 2D ogee spillway with chute and stilling basin (see the module docstring).

    hd: design head Hd. head: the upstream energy head He on the crest (default Hd),
    held at the inlet. crest_height: P, crest above the reservoir floor. slope: chute
    slope S = |dz/dx| (V:H). chute_length: along the slope, tangent point to toe (default:
    down to the reservoir-floor level). basin_length: toe to outlet. tail_depth: d_tail at
    the outlet. reservoir_length: crest to inlet. height: top of the domain above the
    basin floor. discharge_coefficient: C of Q = C L He^1.5 (for the derived crest rating
    and the default tailwater). crest_points: polyline segments of the downstream crest
    curve. width: channel width [m] (recorded only; None: unit width). With `out_dir` the
    mesh is written to ``<out_dir>/spillway_chute.msh``. Raises ValueError naming the
    field before gmsh is called.
    """
    params = {k: _plain(v) for k, v in dict(
        hd=hd, head=head, crest_height=crest_height, slope=slope, chute_length=chute_length,
        basin_length=basin_length, tail_depth=tail_depth, reservoir_length=reservoir_length,
        height=height, discharge_coefficient=discharge_coefficient, crest_points=crest_points,
        width=width, profile_stations=profile_stations, mesh_size=mesh_size).items()}
    hd = _positive("hd", hd)
    he = hd if head is None else _positive("head", head)
    P = _positive("crest_height", crest_height)
    S = _positive("slope", slope)
    C = _positive("discharge_coefficient", discharge_coefficient)
    _check(isinstance(crest_points, int) and not isinstance(crest_points, bool)
           and crest_points >= 4, "crest_points", crest_points, "an integer >= 4")
    _check(isinstance(profile_stations, int) and not isinstance(profile_stations, bool)
           and profile_stations >= 2, "profile_stations", profile_stations, "an integer >= 2")
    _optional_positive("width", width)
    _optional_positive("mesh_size", mesh_size)
    quad = upstream_quadrant(hd, max(4, crest_points // 2))
    x_face, y_face = quad[0]
    _check(P > -y_face, "crest_height", P, f"> {-y_face:.6g} m (0.136 Hd: the upstream "
           "quadrant must fit above the reservoir floor)")
    xt, yt = wes_tangent(S, hd)
    if chute_length is None:
        _check(P > -yt, "crest_height", P, f"> {-yt:.6g} m, the drop from the crest to the "
               f"tangent point with slope {S:g} (or give chute_length)")
        zc = P
    else:
        Lc = _positive("chute_length", chute_length)
        zc = -yt + Lc * S / math.hypot(1.0, S)
    zr = zc - P
    zt = zc + yt
    x_toe = xt + zt / S
    q = C * he ** 1.5
    energy = zc + he
    d1 = supercritical_depth(q, energy)
    fr1 = q / d1 / math.sqrt(G * d1)
    d2_belanger = 0.5 * d1 * (math.sqrt(1.0 + 8.0 * fr1 * fr1) - 1.0)
    dt = d2_belanger if tail_depth is None else _positive("tail_depth", tail_depth)
    _check(dt < zc, "tail_depth", dt, f"< the crest elevation above the basin floor, "
           f"{zc:.6g} m (free overflow)")
    Lb = 8.0 * dt if basin_length is None else _positive("basin_length", basin_length)
    _check(Lb >= 2.0 * dt, "basin_length", Lb, f">= 2 tail_depth = {2 * dt:.6g} m")
    zl = zc + he
    Lr = max(10.0 * hd, 2.0 * (zl - zr)) if reservoir_length is None \
        else _positive("reservoir_length", reservoir_length)
    _check(Lr >= 4.0 * hd, "reservoir_length", Lr, f">= 4 Hd = {4 * hd:.6g} m (the head "
           "gauge sits 3.5 Hd upstream of the crest)")
    top = max(zc + 2.0 * he, 2.0 * dt) if height is None else _positive("height", height)
    _check(top > zl and top > dt, "height", top,
           f"> the reservoir level {zl:.6g} m and the tailwater {dt:.6g} m")
    x_up, x_end = -Lr, x_toe + Lb

    # ------------------------------------------------------------ bed polyline
    xs = np.linspace(0.0, xt, crest_points + 1)
    ogee = np.column_stack([xs, zc + wes_profile(xs, hd)])
    ogee[-1] = (xt, zt)
    up = quad + (0.0, zc)
    upstream_bed = _dedupe([(x_up, zr), (x_face, zr), *map(tuple, up)])  # ends at the crest
    downstream_bed = _dedupe([*map(tuple, ogee), (x_toe, 0.0), (x_end, 0.0)])  # from it

    # where the tailwater surface z = dt meets the (monotonically falling) bed
    above = [p for p in downstream_bed if p[1] > dt]
    below = [p for p in downstream_bed if p[1] <= dt]
    (xa, za), (xb, zb) = above[-1], below[0]
    w = (xa + (za - dt) / (za - zb) * (xb - xa), dt)
    regions = [
        RegionSpec("reservoir", RegionKind.WATER,
                   tuple(_dedupe([*upstream_bed, (0.0, zl), (x_up, zl)]))),
        RegionSpec("tailwater", RegionKind.WATER,
                   tuple(_dedupe([w, *below, (x_end, dt)]))),
        RegionSpec("air", RegionKind.AIR, tuple(_dedupe(
            [*above, w, (x_end, dt), (x_end, top), (x_up, top), (x_up, zl), (0.0, zl)]))),
    ]
    bed = upstream_bed + downstream_bed[1:]
    walls = tuple(zip(bed[:-1], bed[1:])) + (((x_up, zl), (x_up, top)),)
    boundaries = [BoundarySpec("walls", BoundaryKind.WALL, walls),
                  BoundarySpec("inlet", BoundaryKind.INLET, (((x_up, zr), (x_up, zl)),)),
                  BoundarySpec("outlet", BoundaryKind.OUTLET, (((x_end, 0.0), (x_end, top)),)),
                  BoundarySpec("atmosphere", BoundaryKind.ATMOSPHERE,
                               (((x_end, top), (x_up, top)),))]

    x_d2 = min(x_toe + 6.0 * dt, x_end - dt)
    probes = (FlowSection(name="Q_crest", x=0.0, z0=zc, z1=top),
              FlowSection(name="Q_toe", x=x_toe, z0=0.0, z1=top),
              FlowSection(name="Q_down", x=x_end - dt, z0=0.0, z1=top),
              DepthGauge(name="d_toe", x=x_toe, z_bed=0.0, z_top=top),
              DepthGauge(name="d2", x=x_d2, z_bed=0.0, z_top=top),
              DepthGauge(name="head", x=-3.5 * hd, z_bed=zr, z_top=top),
              DepthProfile(name="toe", x0=x_toe, x1=x_end, n=profile_stations, z_bed=0.0,
                           z_top=top),
              DepthProfile(name="chute", x0=0.0, x1=x_toe,
                           n=max(2, round((profile_stations - 1) * x_toe / (x_end - x_toe)) + 1),
                           z_bed=0.0, z_top=top))
    params["derived"] = dict(
        head=he, q_rating=q, Q_rating=None if width is None else q * float(width),
        p_over_hd=P / hd, crest_z=zc, reservoir_floor_z=zr, reservoir_level=zl,
        tangent_point=(xt, zt), face_top=(float(x_face), float(zc + y_face)),
        toe_x=x_toe, end_x=x_end, inlet_x=x_up,
        chute_length=math.hypot(x_toe - xt, zt), basin_length=Lb, reservoir_length=Lr,
        height=top, d1_lossless=d1, fr1_lossless=fr1, d2_belanger=d2_belanger,
        tail_depth=dt, outlet_level=dt, tailwater_meets_bed=w,
        inlet=dict(kind="level", level=zl, head=he, mean_speed=q / (zl - zr)),
        outlet_mean_speed=q / dt, x_head=-3.5 * hd, x_d2=x_d2,
        # the water starts moving at the rated flow, as the open boundaries' mean speeds
        initial_velocity=dict(reservoir=q / (zl - zr), tailwater=q / dt))

    msh = None if out_dir is None else Path(out_dir) / f"{SCENE}.msh"
    model = build_scene_model(regions, boundaries, mesh_size=mesh_size, msh_path=msh,
                              model_name=SCENE)
    zmin = min(zr, 0.0)
    extent = top - zmin
    m = 0.1 * extent
    return SceneGeometry(scene=SCENE, dim=2, regions=model.regions,
                         boundaries=model.boundaries, probes=probes,
                         domain_polygon=model.domain_polygon,
                         bbox=(x_up - m, zmin - m, x_end + m, zmin + 1.5 * extent),
                         msh_path=model.msh_path, parameters=params)
