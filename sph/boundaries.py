"""Prescribed motion of rigid wall bodies (moving boundary particles, e.g. a gate).

DBC moving walls (Crespo et al. 2007): the particles of body b move with the prescribed
velocity and keep integrating their density like fixed walls. Body b moves with the
constant velocity `velocity[b]` from t = 0 until it has travelled `travel[b]` metres
(the Janosi et al. 2004 gate: lifted at 1.5 m/s), then stops.
"""
from __future__ import annotations

import numpy as np

from sph.jit import njit


@njit
def body_velocities(velocity, travel, moved, dt, out):
    """Velocity of each body over the coming step, then advance the travelled distance.

    A body that would overshoot its travel within the step gets the velocity that ends
    exactly at it, so the final position is exact.
    """
    for b in range(velocity.shape[0]):
        speed = np.sqrt(velocity[b, 0] ** 2 + velocity[b, 1] ** 2)
        left = travel[b] - moved[b]
        if speed == 0.0 or left <= 0.0:
            out[b, 0] = 0.0
            out[b, 1] = 0.0
            continue
        scale = 1.0
        if speed * dt > left:
            scale = left / (speed * dt)
        out[b, 0] = velocity[b, 0] * scale
        out[b, 1] = velocity[b, 1] * scale
        moved[b] += speed * dt * scale
