"""Particle sampling of a SceneGeometry on ONE square lattice (fluid, fixed and moving walls).

Lattice: points (x_ref + (i + 1/2) dp, z_ref + (k + 1/2) dp) for integers i, k, with
(x_ref, z_ref) the lower-left corner (min x, min z) of `domain_polygon`. Every particle,
whatever its kind, sits on this lattice -- except the wall layers of slanted or curved
walls, which follow the wall (`geometry.conforming_walls`) instead of a staircase -- so
no two lattice particles are closer than dp, and an axis-aligned tank wall whose
position is a multiple of dp from (x_ref, z_ref) lies half a spacing from the first
fluid and the first wall layer.

Kinds (`ParticleKind`, int8):

* FLUID (0): lattice points inside a WATER region and not inside any SOLID region;
* MOVING_WALL (2): lattice points inside a SOLID region (e.g. a gate); `body` is the index
  of that region in ``geometry.regions`` (the first one if solids overlap), -1 otherwise;
* FIXED_WALL (1): along axis-aligned segments, lattice points OUTSIDE `domain_polygon`
  within n_layers * dp of a WALL-kind boundary polyline, where "within" means: in the band |normal distance| <=
  n_layers * dp alongside a segment (between its end points), or, at an interior vertex
  of a polyline (a corner), in the parallelogram |(p - v) . n1|, |(p - v) . n2| <=
  n_layers * dp spanned by the two segments' normals (cut to |p - v| <= sqrt(2) n_layers
  dp). For axis-aligned tanks this gives exactly n_layers layers along walls and square,
  filled corners (a Euclidean distance would miss the outermost corner particle); at the
  open end of a polyline (a wall meeting an inlet, outlet or the atmosphere) the band
  runs (just under) dp/2 past the end, so the wall reaches its end even off the lattice, and no
  further: points near atmosphere, inlet or outlet curves only are not walls. Along
  runs of slanted segments: n_layers conforming layers at (l + 1/2) dp from the wall,
  after the lattice walls in the output.

Point-in-polygon uses a half-open crossing-number rule (a point exactly on an edge shared
by two regions belongs to exactly one of them). Output order: fluid, then fixed wall,
then moving wall; within each kind sorted by lattice index (i, then k). `pos` is (2, N),
row 0 = x, row 1 = z, float64.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from geometry.conforming_walls import conforming_layers, is_axis_aligned, slanted_runs
from geometry.model import BoundaryKind, RegionKind, SceneGeometry

_OFF = 1 << 20  # lattice indices are packed as (i + _OFF) << 21 | (k + _OFF)
_SHIFT = 21


class ParticleKind(IntEnum):
    """Particle kinds shared by the sampler, the SPH solver and its VTK output."""

    FLUID = 0
    FIXED_WALL = 1
    MOVING_WALL = 2
    INLET = 3
    OUTLET = 4


@dataclass(frozen=True, eq=False)
class SampledParticles:
    """Particles of one scene: positions (2, N), kind (N,) int8, body (N,) int16."""

    pos: np.ndarray
    kind: np.ndarray
    body: np.ndarray
    dp: float
    origin: tuple[float, float] = (0.0, 0.0)  # (x_ref, z_ref) of the lattice

    @property
    def n(self) -> int:
        return int(self.kind.size)

    def count(self, kind: ParticleKind) -> int:
        return int(np.count_nonzero(self.kind == kind))


def points_in_polygon(poly: np.ndarray, x: np.ndarray, z: np.ndarray) -> np.ndarray:
    """Boolean mask of points inside `poly` (n, 2), half-open crossing-number rule.

    A point on an edge shared by two adjacent polygons lands in exactly one of them
    (the one to its right / above), so adjacent regions never sample a point twice.
    """
    inside = np.zeros(x.shape, dtype=bool)
    xs, zs = poly[:, 0], poly[:, 1]
    for j in range(len(poly)):
        x0, z0, x1, z1 = xs[j - 1], zs[j - 1], xs[j], zs[j]
        if z0 == z1:
            continue
        crosses = (z0 > z) != (z1 > z)
        xint = x0 + (z - z0) * (x1 - x0) / (z1 - z0)
        inside ^= crosses & (x < xint)
    return inside


class _Lattice:
    def __init__(self, x_ref: float, z_ref: float, dp: float):
        self.x_ref, self.z_ref, self.dp = x_ref, z_ref, dp

    def window(self, xmin: float, zmin: float, xmax: float, zmax: float):
        """Indices (i, k) and coordinates of all lattice points in the box (flattened)."""
        d = self.dp
        i = np.arange(math.floor((xmin - self.x_ref) / d - 0.5),
                      math.ceil((xmax - self.x_ref) / d - 0.5) + 1)
        k = np.arange(math.floor((zmin - self.z_ref) / d - 0.5),
                      math.ceil((zmax - self.z_ref) / d - 0.5) + 1)
        ii, kk = np.meshgrid(i, k, indexing="ij")
        ii, kk = ii.ravel(), kk.ravel()
        return ii, kk, self.x_ref + (ii + 0.5) * d, self.z_ref + (kk + 0.5) * d

    def inside(self, poly: np.ndarray) -> np.ndarray:
        """Packed keys of the lattice points inside a polygon."""
        lo, hi = poly.min(axis=0), poly.max(axis=0)
        ii, kk, x, z = self.window(lo[0], lo[1], hi[0], hi[1])
        m = points_in_polygon(poly, x, z)
        return _pack(ii[m], kk[m])

    def position(self, keys: np.ndarray) -> np.ndarray:
        i = (keys >> _SHIFT) - _OFF
        k = (keys & ((1 << _SHIFT) - 1)) - _OFF
        return np.vstack([self.x_ref + (i + 0.5) * self.dp, self.z_ref + (k + 0.5) * self.dp])


def lattice_points(origin: tuple[float, float], dp: float, lo, hi) -> tuple[np.ndarray, np.ndarray]:
    """(x, z) of every point of the particle lattice with lower-left corner `origin` and
    spacing dp in the box [lo, hi] (flattened), for callers that place more particles
    on the same lattice (the SPH solver's inlet and outlet buffers)."""
    _, _, x, z = _Lattice(origin[0], origin[1], dp).window(lo[0], lo[1], hi[0], hi[1])
    return x, z


def _pack(i: np.ndarray, k: np.ndarray) -> np.ndarray:
    return ((i.astype(np.int64) + _OFF) << _SHIFT) | (k.astype(np.int64) + _OFF)


def _wall_keys(lat: _Lattice, points: np.ndarray, h: float) -> list[np.ndarray]:
    """Keys of lattice points in the wall band of one polyline (see module docstring)."""
    eps = 1e-9 * lat.dp
    out = []
    seg = np.diff(points, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    ok = lengths > eps
    a_pts, seg, lengths = points[:-1][ok], seg[ok], lengths[ok]
    tang = seg / lengths[:, None]
    norm = np.column_stack([-tang[:, 1], tang[:, 0]])
    closed = len(a_pts) > 2 and np.allclose(points[0], points[-1])
    last = len(a_pts) - 1
    slanted = [not is_axis_aligned(t) for t in tang]
    for k, (a, t, nrm, length) in enumerate(zip(a_pts, tang, norm, lengths)):
        if slanted[k]:
            continue  # conforming layers (geometry.conforming_walls), not the staircase
        # an open end (a wall meeting an inlet, an outlet or the atmosphere) gets half a
        # spacing of band beyond it, so the wall reaches its end within dp/sqrt(2) even
        # where the end is not on a lattice half-step
        # (strictly less than dp/2: a lattice point exactly half a step past the end of
        # an axis-aligned tank wall would add a row above the wall's top)
        s_lo = -(0.5 * lat.dp - eps) if (k == 0 and not closed) else -eps
        s_hi = length + (0.5 * lat.dp - eps if (k == last and not closed) else eps)
        b = a + t * length
        lo, hi = np.minimum(a, b) - h, np.maximum(a, b) + h
        ii, kk, x, z = lat.window(lo[0], lo[1], hi[0], hi[1])
        dx, dz = x - a[0], z - a[1]
        s = dx * t[0] + dz * t[1]
        dn = dx * nrm[0] + dz * nrm[1]
        m = (s >= s_lo) & (s <= s_hi) & (np.abs(dn) <= h + eps)
        out.append(_pack(ii[m], kk[m]))
    corners = range(len(a_pts)) if closed else range(1, len(a_pts))
    for j in corners:
        if slanted[j - 1] and slanted[j]:
            continue
        v, n1, n2 = a_pts[j], norm[j - 1], norm[j]
        r = math.sqrt(2.0) * h
        ii, kk, x, z = lat.window(v[0] - r, v[1] - r, v[0] + r, v[1] + r)
        dx, dz = x - v[0], z - v[1]
        m = ((np.abs(dx * n1[0] + dz * n1[1]) <= h + eps)
             & (np.abs(dx * n2[0] + dz * n2[1]) <= h + eps)
             & (np.hypot(dx, dz) <= r + eps))
        # beside a slanted neighbour the conforming layers stand: the lattice fills only
        # the rest of the corner (alongside the axis-aligned one and the outer wedge)
        if slanted[j]:
            m &= dx * tang[j][0] + dz * tang[j][1] <= eps
        if slanted[j - 1]:
            m &= dx * tang[j - 1][0] + dz * tang[j - 1][1] >= -eps
        out.append(_pack(ii[m], kk[m]))
    return out


def sample_particles(geometry: SceneGeometry, dp: float, n_layers: int = 3) -> SampledParticles:
    """Sample fluid, fixed-wall and moving-wall particles of `geometry` at spacing `dp`.

    n_layers: number of fixed-wall layers (0 gives none). See the module docstring for
    the lattice, the kinds and the wall band. Fluid count x dp^2 equals the water area up
    to lattice rounding (exactly, when the water edges are multiples of dp from the
    domain's lower-left corner).
    """
    if not (isinstance(dp, (int, float)) and math.isfinite(dp) and dp > 0):
        raise ValueError(f"dp must be a finite number > 0, got {dp!r}")
    if not (isinstance(n_layers, int) and n_layers >= 0):
        raise ValueError(f"n_layers must be an integer >= 0, got {n_layers!r}")
    dp = float(dp)
    domain = np.asarray(geometry.domain_polygon, dtype=float)
    x_ref, z_ref = float(domain[:, 0].min()), float(domain[:, 1].min())
    lat = _Lattice(x_ref, z_ref, dp)
    empty = np.empty(0, dtype=np.int64)

    solid_keys, solid_body = [empty], [np.empty(0, dtype=np.int16)]
    fluid_keys = [empty]
    for idx, region in enumerate(geometry.regions):
        poly = np.asarray(region.polygon, dtype=float)
        if region.kind == RegionKind.SOLID:
            keys = lat.inside(poly)
            solid_keys.append(keys)
            solid_body.append(np.full(keys.size, idx, dtype=np.int16))
        elif region.kind == RegionKind.WATER:
            fluid_keys.append(lat.inside(poly))
    solid, first = np.unique(np.concatenate(solid_keys), return_index=True)
    body = np.concatenate(solid_body)[first]
    fluid = np.setdiff1d(np.concatenate(fluid_keys), solid)

    wall_parts = [empty]
    h = n_layers * dp
    if n_layers > 0:
        for b in geometry.boundaries_of(BoundaryKind.WALL):
            wall_parts += _wall_keys(lat, np.asarray(b.points, dtype=float), h)
    wall = np.setdiff1d(np.unique(np.concatenate(wall_parts)), solid)
    if wall.size:
        wpos = lat.position(wall)
        wall = wall[~points_in_polygon(domain, wpos[0], wpos[1])]
    wall = np.setdiff1d(wall, fluid)
    lattice_wall = lat.position(wall)
    bent = _conforming_walls(geometry, domain, dp, n_layers, np.hstack([lattice_wall, lat.position(solid)]))

    pos = np.hstack([lat.position(fluid), lattice_wall, bent, lat.position(solid)])
    n_wall = wall.size + bent.shape[1]
    kind = np.concatenate([np.full(fluid.size, ParticleKind.FLUID, dtype=np.int8),
                           np.full(n_wall, ParticleKind.FIXED_WALL, dtype=np.int8),
                           np.full(solid.size, ParticleKind.MOVING_WALL, dtype=np.int8)])
    bodies = np.concatenate([np.full(fluid.size + n_wall, -1, dtype=np.int16), body])
    return SampledParticles(pos=pos, kind=kind, body=bodies, dp=dp, origin=(x_ref, z_ref))


def _conforming_walls(geometry: SceneGeometry, domain: np.ndarray, dp: float, n_layers: int,
                      others: np.ndarray) -> np.ndarray:
    """Fixed-wall particles (2, k) on the slanted runs of the WALL polylines
    (`geometry.conforming_walls`), less any in the fluid domain or within dp/2 of a
    lattice wall particle (where a run meets an axis-aligned wall's corner fill)."""
    out = [np.zeros((2, 0))]
    if n_layers == 0:
        return out[0]
    def inside(q):
        return points_in_polygon(domain, q[0], q[1])

    for b in geometry.boundaries_of(BoundaryKind.WALL):
        for run in slanted_runs(np.asarray(b.points, float), 1e-9 * dp):
            q = conforming_layers(run, dp, n_layers, inside)
            q = q[:, ~inside(q)]
            if others.shape[1] and q.shape[1]:
                near = np.zeros(q.shape[1], bool)
                for lo in range(0, others.shape[1], 4096):
                    o = others[:, lo:lo + 4096]
                    d2 = (q[0][:, None] - o[0]) ** 2 + (q[1][:, None] - o[1]) ** 2
                    near |= (d2 < (0.5 * dp) ** 2).any(axis=1)
                q = q[:, ~near]
            out.append(q)
    return np.hstack(out)


def slice_rows(width: float, dp: float) -> np.ndarray:
    """y of the lattice rows across a 3D slice of `width` (a multiple of dp): (k + 1/2) dp."""
    ny = int(round(width / dp))
    if ny < 1 or abs(ny * dp - width) > 1e-9 * max(width, dp):
        raise ValueError(f"width={width!r} is not allowed: a positive multiple of dp = {dp!r}")
    return (np.arange(ny) + 0.5) * dp


def extrude(pos2: np.ndarray, width: float, dp: float) -> tuple[np.ndarray, np.ndarray]:
    """The 2D section `pos2` (2, N) (rows x, z) repeated on the lattice rows across a slice
    0 <= y <= width: (pos (3, N ny) rows (x, y, z), index (N ny,) of each point's 2D
    particle), ordered row by row in y."""
    y = slice_rows(width, dp)
    n = pos2.shape[1]
    pos = np.empty((3, n * y.size))
    pos[0] = np.tile(pos2[0], y.size)
    pos[1] = np.repeat(y, n)
    pos[2] = np.tile(pos2[1], y.size)
    return pos, np.tile(np.arange(n), y.size)


def side_walls(footprint: np.ndarray, width: float, dp: float, n_layers: int) -> np.ndarray:
    """Fixed-wall particles (3, M) of the two side walls of a 3D slice: n_layers lattice
    layers at y = -(l + 1/2) dp and width + (l + 1/2) dp under every x-z point of
    `footprint` (2, K) (the section's fluid, wall and buffer particles and the lattice
    points of the domain, so the walls stand wherever the water can go), layer by layer
    (each layer in footprint order)."""
    fp = footprint
    ys = np.concatenate([-(np.arange(n_layers) + 0.5) * dp, width + (np.arange(n_layers) + 0.5) * dp])
    k = fp.shape[1]
    out = np.empty((3, k * ys.size))
    out[0] = np.tile(fp[0], ys.size)
    out[1] = np.repeat(ys, k)
    out[2] = np.tile(fp[1], ys.size)
    return out


def domain_lattice(geometry: SceneGeometry, origin: tuple[float, float], dp: float) -> np.ndarray:
    """(2, K) lattice points inside the domain polygon (water and air)."""
    domain = np.asarray(geometry.domain_polygon, dtype=float)
    lo, hi = domain.min(axis=0), domain.max(axis=0)
    x, z = lattice_points(origin, dp, lo, hi)
    keep = points_in_polygon(domain, x, z)
    return np.vstack([x[keep], z[keep]])


def near(points: np.ndarray, seeds: np.ndarray, origin: tuple[float, float], dp: float,
         reach: float) -> np.ndarray:
    """Mask of `points` (2, K) within `reach` (to within one dp) of any of `seeds` (2, S):
    both are binned on the lattice cells and the seeds' cells dilated by a disc of
    radius reach."""
    if points.shape[1] == 0 or seeds.shape[1] == 0:
        return np.zeros(points.shape[1], bool)
    o = np.asarray(origin, float)[:, None]
    pi = np.floor((points - o) / dp).astype(np.int64)
    si = np.floor((seeds - o) / dp).astype(np.int64)
    r = int(math.ceil(reach / dp))
    lo = np.minimum(pi.min(axis=1), si.min(axis=1)) - r
    hi = np.maximum(pi.max(axis=1), si.max(axis=1)) + r
    occ = np.zeros(tuple(hi - lo + 1), bool)
    occ[si[0] - lo[0], si[1] - lo[1]] = True
    grown = occ.copy()
    for a in range(-r, r + 1):
        for b in range(-r, r + 1):
            if a * a + b * b <= r * r and (a or b):
                grown[max(a, 0):occ.shape[0] + min(a, 0), max(b, 0):occ.shape[1] + min(b, 0)] |= \
                    occ[max(-a, 0):occ.shape[0] + min(-a, 0), max(-b, 0):occ.shape[1] + min(-b, 0)]
    return grown[pi[0] - lo[0], pi[1] - lo[1]]
