"""SPH evaluation of the solver-neutral probes of `geometry.probes`.

* Depth gauge / depth profile: the water volume per unit length of the vertical line
  at x, depth = int rho_I dz / rho0 with the kernel-interpolated fluid density
  rho_I(z) = sum_j m_j W(x - x_j, z - z_j). The integral over z is done exactly, per
  particle: int W dz = W1(|x - x_j|), the kernel's one-dimensional marginal (tabulated
  once, 2048 intervals over [0, 2h], linear interpolation), so
  depth = sum_j m_j W1(|x - x_j|) / rho0 over the fluid particles whose z_j lies in
  [z_bed - 2h, z_top]: the same quantity as
  OpenFOAM's int alpha.water dz, so both solvers' depths mean one thing. It is the
  clear-water depth of the momentum balance: an air cavity under an overturning jet or
  in a roller, and spray above the surface, do not count as water. Every fluid
  particle's kernel integrates to its mass, so no wall correction is needed at the bed.
  (The half-mass surface, the highest z where rho_I = rho0/2 as in DualSPHysics's
  gauges, is `surface_height`; on the Lobovsky gauges H3/H4 it reads the splash after
  the wall impact as water: RMS 0.13 H and 0.36 H against 0.03-0.05 H for the
  volume depth, measured at ci resolution.)
* Flow section: the flow rate per unit width through the vertical line at x, the same
  column integral weighted by the velocity, q = int (rho u)_I dz / rho0
  = sum_j m_j u_j W1(|x - x_j|) / rho0 [m^2/s] -- OpenFOAM's int alpha.water U_x dz.
* Momentum flux of a flow section, ``<section>:momentum``: the same integral weighted by
  u_x^2, int (rho u^2)_I dz / rho0 = sum_j m_j u_j^2 W1(|x - x_j|) / rho0 [m^3/s^2] --
  OpenFOAM's int alpha.water U_x^2 dz; with the depth d and the flow q it gives the
  momentum (Boussinesq) coefficient beta = d int u^2 dz / q^2 (1 for a uniform profile;
  Chanson 2004, The Hydraulics of Open Channel Flow, 2nd ed., eq. 6.4).
* Counted flow (with ``config.count_sections``): ``<section>:volume``, the cumulative
  volume of the particles that crossed the section (sph.flow_count, the thesis's
  particle counting).
* Pressure sensor: Shepard-normalised interpolation of the fluid pressure,
  P(x) = sum_j P_j V_j W / sum_j V_j W over fluid neighbours, V_j = m_j / rho_j;
  0 when no fluid is within the kernel support.
* Velocity profile (`geometry.probes.VelocityProfile`): at each point the water
  fraction a = sum_j V_j W (the Shepard sum over fluid particles: 1 inside the water,
  about 1/2 at its surface, 0 outside) and the water-weighted velocity
  au = sum_j V_j u_j W, so that <au> / <a> is the Shepard-interpolated velocity of the
  water averaged over time (Monaghan 2005, Rep. Prog. Phys. 68, eq. 2.6, for the
  normalised interpolation) -- OpenFOAM's <alpha U_x> / <alpha>.

3D (a slice 0 <= y <= width, positions (x, y, z)): a depth line is the vertical plane at
x across the slice, the marginal is the planar one W1(s) = int int W dy dz, and depth and
flow rate are divided by the width: the width-averaged depth and the flow rate per unit
width, (1 / width) int int rho_I dy dz / rho0 = sum_j m_j W1(|x - x_j|) / (rho0 width),
comparable with 2D as they are. Pressure sensors are read on the centreline y = width/2.
"""
from __future__ import annotations

from functools import lru_cache

import numba
import numpy as np

from geometry.probes import DepthGauge, DepthProfile, FlowSection, PressureSensor, VelocityProfile
from sph.config import SolverConfig
from sph.jit import njit
from sph.kernels import make_kernel
from sph.neighbours import Grid


@njit(inline="always")
def wrap_column(jx, ncx, period, pad):
    """Cell column jx of a neighbour walk and the x shift of its particles: with a
    periodic x axis the `pad` padding columns at either end stand for the last and
    first real columns, whose particles appear one period away."""
    if period > 0.0:
        if jx < pad:
            return jx + ncx - 2 * pad, -period
        if jx > ncx - 1 - pad:
            return jx - (ncx - 2 * pad), period
    return jx, 0.0


@lru_cache(maxsize=None)
def make_point_interpolation(config: SolverConfig, grid: Grid):
    """njit interp(points (2, M), pos, ux, mass, rho, press, fluid, start) -> (4, M):
    rows: interpolated density sum m W, Shepard sum V W, sum P V W and sum u_x V W
    (fluid only)."""
    w_kernel, _ = make_kernel(config.kernel, config.dim, config.h)
    ncx, ncz = grid.shape[0], grid.shape[-1]
    x0, z0 = grid.origin[0], grid.origin[-1]
    inv_cell = 1.0 / grid.cell
    period = grid.period_x
    pad = grid.reach
    three = config.dim == 3
    zr = config.dim - 1
    # 3D: the sensors sit on the centreline of the slice
    py = 0.5 * config.width
    iy = int(np.floor((py - grid.origin[1]) * inv_cell)) + pad if three else 0
    oy_lo, oy_hi = (-pad, pad) if three else (0, 0)

    @njit(parallel=True, fastmath=True)
    def interp(points, pos, ux, mass, rho, press, fluid, start):
        m = points.shape[1]
        out = np.zeros((4, m))
        for k in numba.prange(m):
            px = points[0, k]
            pz = points[1, k]
            ix = int(np.floor((px - x0) * inv_cell)) + pad
            iz = int(np.floor((pz - z0) * inv_cell)) + pad
            if ix < pad or ix > ncx - 1 - pad or iz < pad or iz > ncz - 1 - pad:
                continue
            s_rho = 0.0
            s_v = 0.0
            s_p = 0.0
            s_u = 0.0
            for oy in range(oy_lo, oy_hi + 1):
                for oz in range(-pad, pad + 1):
                    for ox in range(-pad, pad + 1):
                        jx, sh = wrap_column(ix + ox, ncx, period, pad)
                        c = jx + ncx * (iz + oz + ncz * (iy + oy))
                        for j in range(start[c], start[c + 1]):
                            dx = px - (pos[0, j] + sh)
                            dz = pz - pos[zr, j]
                            r2 = dx * dx + dz * dz
                            if three:
                                dy = py - pos[1, j]
                                r2 += dy * dy
                            w = w_kernel(r2) * mass[j] * fluid[j]
                            v = w / rho[j]
                            s_rho += w
                            s_v += v
                            s_p += v * press[j]
                            s_u += v * ux[j]
            out[0, k] = s_rho
            out[1, k] = s_v
            out[2, k] = s_p
            out[3, k] = s_u
        return out

    return interp


@lru_cache(maxsize=None)
def kernel_marginal_table(config: SolverConfig, n: int = 2048) -> np.ndarray:
    """W1(s) = int W(sqrt(s^2 + z^2)) dz on s_k = k 2h / n, k = 0..n (W1(2h) = 0).

    Composite Simpson rule over z in [0, sqrt(4h^2 - s^2)] (W is even in z) with 400
    intervals: exact to ~1e-9 of W1(0) (tests check int W1 ds = 1/2 in 2D).
    3D: the planar marginal W1(s) = int int W dy dz = 2 pi int_0^R W(sqrt(s^2 + r^2)) r dr,
    R = sqrt(4h^2 - s^2), by the same rule (int W1 ds = 1/2 again)."""
    w_kernel, _ = make_kernel(config.kernel, config.dim, config.h, fastmath=False)
    support = config.support
    planar = config.dim == 3

    @njit
    def build(n, m):
        table = np.zeros(n + 1)
        for k in range(n):
            s = k * support / n
            top = np.sqrt(max(support * support - s * s, 0.0))
            dz = top / m
            if planar:
                acc = top * w_kernel(s * s + top * top)
                for i in range(1, m):
                    z = i * dz
                    acc += (4.0 if i % 2 else 2.0) * z * w_kernel(s * s + z * z)
                table[k] = 2.0 * np.pi * acc * dz / 3.0
                continue
            acc = w_kernel(s * s) + w_kernel(s * s + top * top)
            for i in range(1, m):
                z = i * dz
                acc += (4.0 if i % 2 else 2.0) * w_kernel(s * s + z * z)
            table[k] = 2.0 * acc * dz / 3.0
        return table

    return build(n, 400)


@njit(inline="always")
def marginal_at(table, u):
    """W1 from `kernel_marginal_table` at u = s n / (2h) table steps, linearly interpolated."""
    i0 = int(u)
    f = u - i0
    return (1.0 - f) * table[i0] + f * table[i0 + 1]


@lru_cache(maxsize=None)
def make_column_integral(config: SolverConfig, grid: Grid):
    """njit column(xs, zlo, zhi, pos, mass, weight, start) -> sum_j m_j w_j W1(|x - x_j|)
    over particles with zlo <= z_j <= zhi, for every line x in xs (w = the fluid factor
    for a depth, fluid factor x u_x for a flow rate)."""
    table = kernel_marginal_table(config)
    n_tab = table.size - 1
    inv_ds = n_tab / config.support
    support = config.support
    ncx, ncz = grid.shape[0], grid.shape[-1]
    x0, z0 = grid.origin[0], grid.origin[-1]
    zr = config.dim - 1
    pad = grid.reach
    # 3D: the whole width of the grid (every y cell row); 2D: the one row iy = 0
    iy_lo, iy_hi = (pad, grid.shape[1] - 1 - pad) if config.dim == 3 else (0, 0)
    inv_cell = 1.0 / grid.cell
    period = grid.period_x

    @njit(parallel=True, fastmath=True)
    def column(xs, zlo, zhi, pos, mass, weight, start):
        m = xs.size
        out = np.zeros(m)
        for k in numba.prange(m):
            px = xs[k]
            ix = int(np.floor((px - x0) * inv_cell)) + pad
            if ix < pad or ix > ncx - 1 - pad:
                continue
            iz0 = max(int(np.floor((zlo[k] - z0) * inv_cell)) + pad, pad)
            iz1 = min(int(np.floor((zhi[k] - z0) * inv_cell)) + pad, ncz - 1 - pad)
            acc = 0.0
            for iy in range(iy_lo, iy_hi + 1):
                for ox in range(-pad, pad + 1):
                    jx, sh = wrap_column(ix + ox, ncx, period, pad)
                    for iz in range(iz0, iz1 + 1):
                        c = jx + ncx * (iz + ncz * iy)
                        for j in range(start[c], start[c + 1]):
                            zj = pos[zr, j]
                            if zj < zlo[k] or zj > zhi[k]:
                                continue
                            d = abs(px - (pos[0, j] + sh))
                            if d >= support:
                                continue
                            acc += mass[j] * weight[j] * marginal_at(table, d * inv_ds)
            out[k] = acc
        return out

    return column


def surface_height(z: np.ndarray, rho_i: np.ndarray, threshold: float) -> float:
    """Highest z where rho_i >= threshold, interpolated to the crossing; nan if dry."""
    wet = np.nonzero(rho_i >= threshold)[0]
    if wet.size == 0:
        return np.nan
    k = wet[-1]
    if k == z.size - 1:
        return float(z[-1])
    a, b = rho_i[k], rho_i[k + 1]
    frac = (a - threshold) / (a - b) if a != b else 0.0
    return float(z[k] + frac * (z[k + 1] - z[k]))


class ProbeSampler:
    """Builds the sample points of every probe once and evaluates them on a state."""

    def __init__(self, config: SolverConfig, grid: Grid, probes, z_limit: float):
        self.config = config
        self.interp = make_point_interpolation(config, grid)
        self.lines: list[tuple[str, float, float, float]] = []  # column, x, z_bed, z_top
        self.flows: list[tuple[str, float, float, float]] = []  # column, x, z0, z1
        self.sensors: list[tuple[str, float, float]] = []
        self.profiles: list[VelocityProfile] = []
        self.column = make_column_integral(config, grid)
        for probe in probes:
            if isinstance(probe, VelocityProfile):
                self.profiles.append(probe)
                continue
            if isinstance(probe, DepthGauge):
                stations = [(probe.name, probe.x)]
            elif isinstance(probe, DepthProfile):
                stations = [(f"{probe.name}:{i}", x) for i, x in enumerate(probe.stations())]
            elif isinstance(probe, PressureSensor):
                self.sensors.append((probe.name, probe.x, probe.z))
                continue
            elif isinstance(probe, FlowSection):
                self.flows.append((probe.name, probe.x, probe.z0 - config.support,
                                   min(probe.z1, z_limit)))
                continue
            else:
                continue
            top = min(probe.z_top, z_limit)
            for name, x in stations:
                self.lines.append((name, x, probe.z_bed, top))
        self.line_x = np.array([x for _, x, _, _ in self.lines], dtype=np.float64)
        self.line_zlo = np.array([zb - config.support for _, _, zb, _ in self.lines], dtype=np.float64)
        self.line_zhi = np.array([zt for _, _, _, zt in self.lines], dtype=np.float64)
        self.flow_x = np.array([x for _, x, _, _ in self.flows], dtype=np.float64)
        self.flow_zlo = np.array([z for _, _, z, _ in self.flows], dtype=np.float64)
        self.flow_zhi = np.array([z for _, _, _, z in self.flows], dtype=np.float64)
        pts = [np.array([[x], [z]]) for _, x, z in self.sensors]
        pts += [np.array([[probe.x] * probe.n, probe.points()]) for probe in self.profiles]
        self.points = np.ascontiguousarray(np.concatenate(pts, axis=1)) if pts else np.zeros((2, 0))

    @property
    def names(self) -> list[str]:
        return ([name for name, *_ in self.lines] + [name for name, *_ in self.flows]
                + [f"{name}:momentum" for name, *_ in self.flows]
                + [name for name, *_ in self.sensors] + self.profile_names + self.volume_names)

    @property
    def profile_names(self) -> list[str]:
        """Each velocity profile's water-fraction columns, then its velocity columns."""
        out: list[str] = []
        for probe in self.profiles:
            fraction, velocity = probe.columns()
            out += fraction + velocity
        return out

    @property
    def volume_names(self) -> list[str]:
        """`<section>:volume`: the cumulative volume of the particles counted through each
        flow section (sph.flow_count), when the step counts them."""
        return [f"{name}:volume" for name, *_ in self.flows] if self.config.count_sections else []

    def sample(self, state, n: int) -> dict[str, float]:
        """Depth [m] of every gauge/profile station, flow rate [m^2/s] and momentum flux
        [m^3/s^2] of every section and pressure [Pa] of every sensor."""
        values: dict[str, float] = {}
        inv_rho0 = 1.0 / self.config.rho0
        if self.config.dim == 3:
            inv_rho0 /= self.config.width  # width-averaged depth, flow rate per unit width
        if self.lines:
            depth = self.column(self.line_x, self.line_zlo, self.line_zhi, state["pos"],
                                state["mass"], state["fluid"], state["start"])
            for k, (name, *_rest) in enumerate(self.lines):
                values[name] = float(depth[k]) * inv_rho0
        if self.flows:
            flux = self.column(self.flow_x, self.flow_zlo, self.flow_zhi, state["pos"], state["mass"],
                               state["fluid"] * state["vel"][0], state["start"])
            for k, (name, *_rest) in enumerate(self.flows):
                values[name] = float(flux[k]) * inv_rho0
            ux = state["vel"][0]
            momentum = self.column(self.flow_x, self.flow_zlo, self.flow_zhi, state["pos"],
                                   state["mass"], state["fluid"] * ux * ux, state["start"])
            for k, (name, *_rest) in enumerate(self.flows):
                values[f"{name}:momentum"] = float(momentum[k]) * inv_rho0
        for name, volume in zip(self.volume_names, state["section_volume"]):
            values[name] = float(volume)
        if self.points.shape[1] == 0:
            return values
        out = self.interp(self.points, state["pos"], np.ascontiguousarray(state["vel"][0]),
                          state["mass"], state["rho"], state["press"], state["fluid"], state["start"])
        k = 0
        for name, *_ in self.sensors:
            s_v, s_p = out[1, k], out[2, k]
            values[name] = float(s_p / s_v) if s_v > 0.0 else 0.0
            k += 1
        for probe in self.profiles:
            fraction, velocity = probe.columns()
            for a_name, au_name in zip(fraction, velocity):
                values[a_name] = float(out[1, k])
                values[au_name] = float(out[3, k])
                k += 1
        return values
