"""Wall particles that follow a slanted or curved wall instead of the lattice's staircase.

On the square particle lattice a wall that is not axis-aligned (an ogee crest, a chute)
is a staircase of dp steps: at 3 particles across the chute's toe depth the Vattenfall
crest became a short broad-crested step (C = 1.70 instead of the ogee's 2.18 m^0.5/s)
and the chute a stepped spillway, and the SPH crest passed 11 % less than the WES rating
at the head it held. Conforming layers, as in body-fitted SPH wall generators
(DualSPHysics's mDBC cases, Adami et al. 2012's test geometries), put the wall particles
of every run of consecutive non-axis-aligned segments of a WALL polyline on offset
curves of the wall:

    x_{l,j} = c(s_j) + (l + 1/2) dp n(s_j),   l = 0 .. n_layers - 1,
    s_j = (j + 1/2) L / N,   N = max(1, round(L / dp)),

c(s) the polyline at arc length s (run length L), n(s) the unit normal pointing out of
the fluid, interpolated linearly along each segment between the vertex normals (the
mean of the two adjacent segments' normals at an interior vertex, the segment's own at
the ends of the run), so that layer l lies (l + 1/2) dp from the wall -- as the lattice
layers of an axis-aligned wall whose position is a multiple of dp from the lattice
origin -- and the spacing along the wall is dp to within L / N rounding.
Axis-aligned segments keep their lattice layers (`geometry.particles`), so tanks and
flumes are sampled exactly as before.
"""
from __future__ import annotations

import numpy as np

AXIS_EPS = 1.0e-9  # a unit tangent component below this counts as zero


def is_axis_aligned(tangent) -> bool:
    """True when the unit tangent is horizontal or vertical."""
    return abs(tangent[0]) < AXIS_EPS or abs(tangent[1]) < AXIS_EPS


def slanted_runs(points: np.ndarray, eps: float) -> list[np.ndarray]:
    """The maximal runs of consecutive non-axis-aligned segments of a polyline, each as
    its vertices (k + 1, 2); segments shorter than eps are dropped first."""
    pts = np.asarray(points, float)
    keep = np.concatenate([[True], np.hypot(*np.diff(pts, axis=0).T) > eps])
    pts = pts[keep]
    runs, current = [], []
    for a, b in zip(pts[:-1], pts[1:]):
        t = (b - a) / np.hypot(*(b - a))
        if is_axis_aligned(t):
            if current:
                runs.append(np.array(current))
            current = []
            continue
        if not current:
            current = [a]
        current.append(b)
    if current:
        runs.append(np.array(current))
    return runs


def conforming_layers(run: np.ndarray, dp: float, n_layers: int, inside) -> np.ndarray:
    """(2, n_layers N) wall particle positions along one slanted run (see module
    docstring); `inside(points (2, k)) -> bool mask` tells the fluid domain, which sets
    the side the layers go to."""
    seg = np.diff(run, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    tang = seg / lengths[:, None]
    normal = np.column_stack([tang[:, 1], -tang[:, 0]])  # right normal of each segment
    mid = run[0] + 0.5 * seg[0]
    probe = (mid + 1.0e-3 * dp * normal[0])[:, None]
    if inside(probe)[0]:
        normal = -normal  # the fluid is on the right: the wall is on the left
    vertex_n = np.vstack([normal[:1], normal[:-1] + normal[1:], normal[-1:]])
    vertex_n /= np.hypot(vertex_n[:, 0], vertex_n[:, 1])[:, None]
    total = float(lengths.sum())
    n_along = max(1, int(round(total / dp)))
    s = (np.arange(n_along) + 0.5) * total / n_along
    edges = np.concatenate([[0.0], np.cumsum(lengths)])
    k = np.clip(np.searchsorted(edges, s, side="right") - 1, 0, len(lengths) - 1)
    f = (s - edges[k]) / lengths[k]
    centre = run[k] + f[:, None] * seg[k]
    n = (1.0 - f)[:, None] * vertex_n[k] + f[:, None] * vertex_n[k + 1]
    n /= np.hypot(n[:, 0], n[:, 1])[:, None]
    layers = [centre + (layer + 0.5) * dp * n for layer in range(n_layers)]
    return np.concatenate(layers).T
