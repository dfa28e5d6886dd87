"""The fluid domain as columns: two vertical ends joined by a bed below and a ceiling above.

The shape both orthogonal meshers of a curved boundary read: the staircase
(`foam_cases.staircase`: a bed and a ceiling of any shape, each column fluid in one run)
and the bed-following blocks (`foam_cases.bed_mesh.bed_layout`: a flat ceiling, the top).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from geometry.model import SceneGeometry


def domain_tolerance(poly: np.ndarray) -> float:
    """The length below which two coordinates of the domain polygon are one: 1e-9 of its extent."""
    return 1e-9 * max(float(np.ptp(poly[:, 0])), float(np.ptp(poly[:, 1])), 1e-12)


@dataclass(frozen=True)
class ColumnDomain:
    """A domain between two vertical ends x_left, x_right whose polygon is a lower chain
    (the bed, left to right) and an upper chain (the ceiling: a flat top, or a tank's top
    and a gate hanging into the flow, right to left) joined by the ends."""

    x_left: float
    x_right: float
    lower: np.ndarray  # (k, 2) from the lowest point of the left end to the right end
    upper: np.ndarray  # (m, 2) from the highest point of the right end to the left end


def column_domain(geometry: SceneGeometry) -> ColumnDomain | None:
    """The scene's domain as a `ColumnDomain`, or None when its polygon does not run
    bed - right end - ceiling - left end (each end a vertical segment)."""
    poly = np.asarray(geometry.domain_polygon, float)
    tol = domain_tolerance(poly)
    if np.sum((poly[:, 0] - np.roll(poly[:, 0], -1)) * (poly[:, 1] + np.roll(poly[:, 1], -1))) < 0:
        poly = poly[::-1]  # counter-clockwise
    x_l, x_r = float(poly[:, 0].min()), float(poly[:, 0].max())
    on_left = np.flatnonzero(np.abs(poly[:, 0] - x_l) <= tol)
    poly = np.roll(poly, -int(on_left[np.argmin(poly[on_left, 1])]), axis=0)
    left = np.abs(poly[:, 0] - x_l) <= tol
    right = np.flatnonzero(np.abs(poly[:, 0] - x_r) <= tol)
    r0, r1 = int(right.min()), int(right.max())
    back = np.flatnonzero(left[r1 + 1:])
    if r1 - r0 + 1 != len(right) or left[1:r0 + 1].any() or not len(back):
        return None  # an end is not one vertical segment, or the domain folds back to it
    j = r1 + 1 + int(back[0])  # where the ceiling reaches the left end
    if not left[j:].all():
        return None
    return ColumnDomain(x_l, x_r, poly[:r0 + 1], poly[r1:j + 1])


__all__ = ["ColumnDomain", "column_domain", "domain_tolerance"]
