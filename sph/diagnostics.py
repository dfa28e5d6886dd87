"""Health checks run at every output time; a failed check stops the run with its cause.

Checks (DESIGN.md): NaN/Inf in position, velocity or density; the largest fluid density
deviation max |rho/rho0 - 1| against a limit; particles that left the domain box
(escaped: removed from the active set by the neighbour sort) or that sit behind a wall
(outside the fluid container, nearer to a wall curve than to an open boundary); the time
step collapsing below a floor (reported by the step loop itself).

Fluid trapped in a wall. A fluid particle that slipped between wall particles and sits
deeper than `depth` (`RunOptions.remove_through_wall` dp) behind the wall surface
no longer represents the flow: the wall particles around it push it about at the jet's
speed and compress it (case 5, tank layout: one particle in the bed under the tank at
7-11 % density deviation, which stopped the run as "too compressible"). `trapped`
finds them; the run takes them out of the flow (as DualSPHysics excludes particles
whose density leaves its bounds), counts them (``removed_through_wall``) and books their
mass as lost in the mass balance, so the loss is reported, not hidden.

`Health` carries the monitors' values and, when unhealthy, a sentence that says what,
where (particle index and position) and when. A density failure also says whether the
particle sits in a clump (fluid particles closer than CLUMP_DISTANCE dp to it: pairs
that close have lost the kernel's repulsion, the tensile instability of SPH, Swegle et
al. 1995) and whether it is next to an open boundary: there the cause is the particles'
arrangement, not the sound speed (the case-5 DBC tank run of 2026-12-23: 18 particles
within 0.5 mm at the held outlet's foot, stretched where the tailwater column ran ahead
of the water).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from geometry.particles import points_in_polygon


CLUMP_DISTANCE = 0.3  # [dp] fluid particles closer than this form a clump


@dataclass
class Health:
    t: float
    density_deviation: float
    n_escaped: int
    n_through_wall: int
    ok: bool = True
    cause: str = ""
    where: dict = field(default_factory=dict)


def _segments(polylines) -> np.ndarray:
    segs = [np.stack([p[:-1], p[1:]], axis=1) for p in polylines if len(p) > 1]
    return np.concatenate(segs) if segs else np.zeros((0, 2, 2))


def _distance_to_segments(pts: np.ndarray, segs: np.ndarray) -> np.ndarray:
    """Distance of each point (M, 2) to the nearest of the segments (S, 2, 2)."""
    if segs.shape[0] == 0:
        return np.full(pts.shape[0], np.inf)
    a = segs[None, :, 0, :]
    d = segs[None, :, 1, :] - a
    rel = pts[:, None, :] - a
    t = np.clip(np.sum(rel * d, axis=2) / np.maximum(np.sum(d * d, axis=2), 1e-300), 0.0, 1.0)
    nearest = a + t[..., None] * d
    return np.sqrt(np.min(np.sum((pts[:, None, :] - nearest) ** 2, axis=2), axis=1))


class HealthCheck:
    """Evaluates `Health` on a state; built once per run from the scene geometry."""

    def __init__(self, *, rho0: float, max_density_deviation: float, container,
                 wall_lines, open_lines, width: float = 0.0, dp: float = 0.0,
                 boundary_lines=()):
        """`width` > 0: a 3D slice 0 <= y <= width between side walls (positions x, y, z);
        fluid beyond either side wall counts as through the wall too. `dp` > 0: a density
        failure looks for a clump around the particle; `boundary_lines`: the inlet and
        outlet segments, named in the cause when the particle is within 3 dp of one."""
        self.width = float(width)
        self.dp = float(dp)
        self.boundary_segs = _segments(boundary_lines)
        self.rho0 = rho0
        self.limit = max_density_deviation
        self.container = np.asarray(container, dtype=float) if container is not None else None
        self.wall_segs = _segments(wall_lines)
        self.open_segs = _segments(open_lines)

    def __call__(self, t: float, state, n: int, n_fluid_total: int) -> Health:
        pos = state["pos"][:, :n]
        vel = state["vel"][:, :n]
        rho = state["rho"][:n]
        fluid = state["kind"][:n] == 0
        n_fluid = int(fluid.sum())
        n_escaped = n_fluid_total - n_fluid
        bad = ~(np.isfinite(pos).all(axis=0) & np.isfinite(vel).all(axis=0) & np.isfinite(rho))
        if bad.any():
            i = int(np.nonzero(bad)[0][0])
            return Health(t, float("nan"), n_escaped, 0, ok=False,
                          cause=f"non-finite state (NaN/Inf) in {int(bad.sum())} particles at "
                                f"t = {t:.6g} s, first particle {i} near {self._fmt(pos[:, i])}",
                          where={"particle": i, "position": pos[:, i].tolist()})
        dev = np.abs(rho[fluid] / self.rho0 - 1.0)
        max_dev = float(dev.max()) if dev.size else 0.0
        through = self._through_wall(pos[:, fluid])
        health = Health(t, max_dev, n_escaped, int(through.size))
        if max_dev > self.limit:
            i = int(np.nonzero(fluid)[0][int(np.argmax(dev))])
            health.ok = False
            health.cause = (f"density deviation {max_dev:.4g} exceeds the limit {self.limit:.4g} "
                            f"at t = {t:.6g} s, particle {i} at {self._fmt(pos[:, i])}: "
                            + self._density_diagnosis(pos, fluid, i))
            health.where = {"particle": i, "position": pos[:, i].tolist()}
        return health

    def _density_diagnosis(self, pos: np.ndarray, fluid: np.ndarray, i: int) -> str:
        """The likely cause of particle i's density failure, in words."""
        near_boundary = ""
        if self.dp > 0.0 and self.boundary_segs.shape[0]:
            d = _distance_to_segments(pos[[0, -1], i][None, :], self.boundary_segs)[0]
            if d < 3.0 * self.dp:
                near_boundary = f", {d / self.dp:.1f} dp from an inlet or outlet segment"
        if self.dp > 0.0:
            others = np.nonzero(fluid)[0]
            others = others[others != i]
            r = np.sqrt(np.sum((pos[:, others] - pos[:, i : i + 1]) ** 2, axis=0))
            k = int(np.sum(r < CLUMP_DISTANCE * self.dp))
            if k:
                return (f"it sits in a clump of {k + 1} fluid particles within "
                        f"{CLUMP_DISTANCE:g} dp{near_boundary} (the tensile instability: "
                        "particles drawn together under negative pressure, where the "
                        "flow is stretched)")
        return f"the flow is too compressible{near_boundary} (raise c0 or lower the time step)"

    def _behind_walls(self, pos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(indices, depth) of the positions (rows x[, y], z) behind a wall: outside the
        fluid container and nearer to a wall curve than to an open boundary (depth: the
        distance to the nearest wall curve), or beyond a side wall of a 3D slice (depth:
        the distance past it)."""
        if self.container is None or pos.shape[1] == 0:
            return np.zeros(0, dtype=int), np.zeros(0)
        pts = pos[[0, -1]].T  # the x-z section (2D rows x, z; 3D rows x, y, z)
        depth = np.full(pos.shape[1], -np.inf)  # -inf: not behind a wall
        outside = np.nonzero(~points_in_polygon(self.container, pts[:, 0], pts[:, 1]))[0]
        if outside.size:
            d_wall = _distance_to_segments(pts[outside], self.wall_segs)
            walled = d_wall < _distance_to_segments(pts[outside], self.open_segs)
            depth[outside[walled]] = d_wall[walled]
        if self.width > 0.0:
            side = np.maximum(-pos[1], pos[1] - self.width)
            past = side > 0.0
            depth[past] = np.maximum(depth[past], side[past])
        idx = np.nonzero(depth > -np.inf)[0]
        return idx, depth[idx]

    def _through_wall(self, pos: np.ndarray) -> np.ndarray:
        return self._behind_walls(pos)[0]

    def trapped(self, state, n: int, depth: float) -> np.ndarray:
        """Indices of fluid particles more than `depth` behind a wall surface (2D: in the
        x-z section; 3D slice: also beyond a side wall by more than `depth`)."""
        fluid = np.nonzero(state["kind"][:n] == 0)[0]
        if not depth > 0.0:
            return np.zeros(0, dtype=int)
        idx, behind = self._behind_walls(state["pos"][:, fluid])
        return fluid[idx[behind > depth]]

    @staticmethod
    def _fmt(p) -> str:
        return "(" + ", ".join(f"{v:.4g}" for v in p) + ") m"
