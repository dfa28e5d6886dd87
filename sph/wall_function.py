"""Wall function: the shear stress of a smooth wall's turbulent boundary layer, applied to
the fluid particles next to an Adami wall.

Why. A supercritical jet five or six particles deep cannot resolve its turbulent
boundary layer: the laminar no-slip term (Lo & Shao 2002) then gives the wall a shear
stress rho nu U / y of the first particle row, some 10^-4 of the turbulent one (U = 2.8
m/s, y = 3 mm: 0.9 Pa against about 15 Pa), and the jet from the gate reaches a jump
1.5 m downstream with nearly all of its momentum. The flume's did not (Chachereau &
Chanson 2011: 0.036 m at the gate, 0.0444 m at the toe). As a finite-volume code does
with its first cell (OpenFOAM's nutkWallFunction), the stress comes from the law of the
wall evaluated at the first particles instead.

Law of the wall (Reichardt 1951, smooth wall), one formula from the viscous sublayer
through the buffer layer to the log law:

    U+ = (1/kappa) ln(1 + kappa y+) + 7.8 [1 - exp(-y+/11) - (y+/11) exp(-y+/3)],
    U+ = U / u*,  y+ = y u* / nu,  kappa = 0.41,

which is U+ = y+ for y+ << 5 and U+ = ln(y+)/kappa + 7.8 + ln(kappa)/kappa = ln(E y+) /
kappa, E = 9.8 (B = 5.6) for y+ > 30: the log law of OpenFOAM's wall functions (E = 9.8,
kappa = 0.41), which interFoam's k-omega SST runs use (B = 5.0-5.5 in Pope 2000, Turbulent
Flows, sec. 7.1). A fluid particle i whose kernel reaches a wall
solves it for its own friction velocity u*_i from its speed along the wall U_i
(relative to the walls' body velocity near it, weighted as G_i below) and its distance
y_i to the wall surface, taken as the distance to its nearest wall particle less dp / 2
(the wall layers lie at (l + 1/2) dp behind the surface, geometry.particles); the
nearest distance is read as the norm (sum_wall (r^2 + eta^2)^-8)^(-1/16), which a
vectorised loop can sum where a running minimum stops the loop's vectorisation (the
interactions ran 3.8 times slower with it), and which is within 3 % of y for the first
two rows over a flat wall. In a log-law profile
every particle finds the same u*, wherever it stands.

Distribution. The wall stress rho u*^2 acts on the wall's area; it is spread over the
near-wall particles by the gradient of the wall's share of their kernel:

    a_i = -2 u*_i^2 |G_i| t_i,   G_i = sum_{j in wall} V_j grad_i W_ij,

t_i the unit vector of i's velocity along the wall. G_i is the gradient of the wall's
volume fraction phi_i = sum_{j in wall} V_j W_ij, which falls from 1/2 at the wall
surface to 0 one support away, so over a flat wall sum_i V_i |G_i| = int_0^2h |d phi/d y|
dy = 1/2 per unit area and sum_i m_i a_i = -rho u*^2 A: the wall's force, whatever the
kernel and the resolution (the boundary-integral view of a wall, Ferrand et al. 2013,
Int. J. Numer. Meth. Fluids 71; wall functions in SPH: Mayrhofer et al. 2015, Comput.
Phys. Commun. 196). The step looks u* up in a table of Reichardt's law against Re_y = U y / nu
(`make_wall_shear`); `friction_velocity` is the exact inversion it is checked against.
The wall pairs' laminar term is left out where the wall function is
on (Reichardt's law holds the viscous sublayer; both would count the wall twice). The
normal force (pressure) is Adami's, unchanged.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np

from sph.jit import njit

KAPPA = 0.41  # von Karman constant
_REICHARDT_C = 7.8  # Reichardt (1951)
_REICHARDT_YA = 11.0
_REICHARDT_YB = 3.0
NEWTON_STEPS = 8  # Newton in ln u*, from the laminar lower bound (see friction_velocity)
#: the step's table of ln U+ against ln Re_y, Re_y = U y / nu = y+ U+ (make_wall_shear)
TABLE_LN_RE = (-4.0, 18.0)
TABLE_STEP = 0.02

_inline = njit(inline="always", fastmath=True)


@_inline
def reichardt(yp):
    """(U+, dU+/dy+) of Reichardt's law of the wall at y+ (module docstring)."""
    ea = np.exp(-yp / _REICHARDT_YA)
    eb = np.exp(-yp / _REICHARDT_YB)
    up = (np.log(1.0 + KAPPA * yp) / KAPPA
          + _REICHARDT_C * (1.0 - ea - (yp / _REICHARDT_YA) * eb))
    dup = (1.0 / (1.0 + KAPPA * yp)
           + _REICHARDT_C * (ea / _REICHARDT_YA - eb / _REICHARDT_YA
                             + yp * eb / (_REICHARDT_YA * _REICHARDT_YB)))
    return up, dup


@_inline
def friction_velocity(speed, y, nu):
    """u* with speed = u* U+(y u* / nu) (Reichardt), 0 for a fluid at rest.

    Newton's method on F(s) = s + ln U+(y e^s / nu) - ln speed, s = ln u*, which rises
    with slope 1 + y+ U+'/U+ in (1, 2], falling with s (a concave F). Started from the
    viscous sublayer's u* = sqrt(nu speed / y), which is below the root (U+ <= y+), the
    iterates rise monotonically to it; NEWTON_STEPS reach round-off for y+ up to 10^5
    (tests/test_sph_wall_function.py)."""
    if speed <= 1.0e-12:
        return 0.0
    log_speed = math.log(speed)
    s = 0.5 * math.log(nu * speed / y)
    for _ in range(NEWTON_STEPS):
        ustar = math.exp(s)
        yp = y * ustar / nu
        up, dup = reichardt(yp)
        s -= (s + math.log(up) - log_speed) / (1.0 + yp * dup / up)
    return math.exp(s)


@_inline
def wall_pair_weights(fj, mj, inv_rho_j, f, rho_sum, inv):
    """(w, q16) of pair (i, j) for the loops' wall-function sums (module docstring):
    w = V_j F_ij of a wall neighbour j (0 for fluid j), so that G_i = sum_j w (x_i - x_j)
    and the walls' velocity near i is sum_j w v_j / sum_j w; q16 = (r2 + eta2)^-8 of a
    wall j, whose sum's -1/8 power is the nearest wall particle's r2 + eta2 (the shared
    reciprocal: 1 / (r2 + eta2) = rho_sum inv)."""
    wall = 1.0 - fj
    q2 = wall * rho_sum * inv
    q4 = q2 * q2
    q8 = q4 * q4
    return wall * mj * inv_rho_j * f, q8 * q8


def friction_table() -> tuple[float, float, np.ndarray]:
    """(ln Re_0, step, ln U+ at ln Re_0 + k step): Reichardt's law as ln U+ against
    ln Re_y, Re_y = U y / nu = y+ U+(y+) (monotonic in y+), for the step's lookup.
    Sampled at 200,000 y+ from 10^-3 to 10^9 and interpolated onto the uniform ln Re_y
    grid; the lookup's linear interpolation between its points keeps u* within 10^-4 of
    the Newton solution (tests/test_sph_wall_function.py)."""
    yp = np.geomspace(1.0e-3, 1.0e9, 200_000)
    up = reichardt.py_func(yp)[0]
    lo, hi = TABLE_LN_RE
    grid = np.arange(lo, hi + 0.5 * TABLE_STEP, TABLE_STEP)
    return lo, TABLE_STEP, np.interp(grid, np.log(yp * up), np.log(up))


@lru_cache(maxsize=None)
def make_wall_shear():
    """The step's wall_shear(gwx, gwy, gwz, ux, uy, uz, r2_nearest, half_dp, nu) -> (x, y, z):
    the wall function's acceleration -2 u*^2 |G| t of a fluid particle (2D: y components 0).

    gw: G = sum_{wall j} V_j grad_i W_ij; u: its velocity relative to the walls near it;
    r2_nearest: the squared distance to its nearest wall particle (y = its root - dp/2,
    at least dp/20; the loops pass the norm of the module docstring). Zero away from walls (G = 0) and without motion along the wall.
    u* comes from `friction_table` (a logarithm, a lookup and an exponential instead of
    Newton's eight steps of four transcendental functions); below the table
    (Re_y < e^-4) from the viscous sublayer's U+ = y+, u* = sqrt(nu U / y), above it by
    the last interval's slope."""
    ln_re0, step, ln_up = friction_table()
    inv_step = 1.0 / step
    last = ln_up.size - 2

    @_inline
    def wall_shear(gwx, gwy, gwz, ux, uy, uz, r2_nearest, half_dp, nu):
        g2 = gwx * gwx + gwy * gwy + gwz * gwz
        if g2 <= 0.0:
            return 0.0, 0.0, 0.0
        g = math.sqrt(g2)
        nx = gwx / g
        ny = gwy / g
        nz = gwz / g
        un = ux * nx + uy * ny + uz * nz
        tx = ux - un * nx  # the velocity along the wall
        ty = uy - un * ny
        tz = uz - un * nz
        speed = math.sqrt(tx * tx + ty * ty + tz * tz)
        if speed <= 1.0e-12:
            return 0.0, 0.0, 0.0
        y = max(math.sqrt(r2_nearest) - half_dp, 0.1 * half_dp)
        s = (math.log(speed * y / nu) - ln_re0) * inv_step
        if s <= 0.0:
            ustar2 = nu * speed / y
        else:
            k = min(int(s), last)
            t = s - k
            ustar = speed * math.exp(-(ln_up[k] + t * (ln_up[k + 1] - ln_up[k])))
            ustar2 = ustar * ustar
        a = -2.0 * ustar2 * g / speed
        return a * tx, a * ty, a * tz

    return wall_shear
