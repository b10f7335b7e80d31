"""The odometry motion model of the Monte Carlo localiser for the omnidirectional base.

Particles are ``(N, 3)`` arrays of ``[x_m, y_m, yaw_rad]`` in the map frame.
"""

from __future__ import annotations

import math

import numpy as np

from attendant.navigation.mcl_config import MclConfig
from attendant.types import FloatArray, Pose2D, wrap_angles


def sample_motion(particles: FloatArray, delta: Pose2D, cfg: MclConfig, rng: np.random.Generator) -> FloatArray:
    """Every particle moved by the odometry increment ``delta`` (base frame), with noise; ``(N, 3)``.

    With ``d = |(dx, dy)|`` the translation (m) and ``r = |dyaw|`` the rotation (rad) of
    ``delta``, the noise has standard deviations::

        s_along  = alpha_trans_trans * d + alpha_trans_rot * r         (along the motion)
        s_across = s_along + alpha_strafe * d                          (sideways)
        s_yaw    = alpha_rot_rot * r + alpha_rot_trans * d

    The noisy increment is applied in each particle's own frame. Draws: ``N`` along, ``N``
    across, ``N`` yaw, in that order.
    """
    n = particles.shape[0]
    trans = math.hypot(delta.x_m, delta.y_m)
    rot = abs(delta.yaw_rad)
    s_xy = cfg.alpha_trans_trans * trans + cfg.alpha_trans_rot * rot
    s_strafe = cfg.alpha_strafe * trans
    s_yaw = cfg.alpha_rot_rot * rot + cfg.alpha_rot_trans * trans
    heading = math.atan2(delta.y_m, delta.x_m) if trans > 1e-9 else 0.0
    along = rng.normal(0.0, 1.0, n) * s_xy
    across = rng.normal(0.0, 1.0, n) * (s_xy + s_strafe)
    dx = delta.x_m + along * math.cos(heading) - across * math.sin(heading)
    dy = delta.y_m + along * math.sin(heading) + across * math.cos(heading)
    dyaw = delta.yaw_rad + rng.normal(0.0, 1.0, n) * s_yaw
    yaw = particles[:, 2]
    cy, sy = np.cos(yaw), np.sin(yaw)
    out = np.empty_like(particles)
    out[:, 0] = particles[:, 0] + cy * dx - sy * dy
    out[:, 1] = particles[:, 1] + sy * dx + cy * dy
    out[:, 2] = wrap_angles(yaw + dyaw)
    return out
