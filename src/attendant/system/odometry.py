"""The base velocity plans and commands start from: odometry's velocity low-passed, or the last command.

Odometry's velocity is a pose difference over one 25 ms step: its noise (about 0.2 m/s in
the simulator's default odometry) would otherwise switch the reference between the last
command and noise, and the controller's acceleration limit would follow the noise. Each
frame the measured velocity ``v_m`` (rotated into the odom frame) moves the estimate ``v``
by

    v <- v + alpha (v_m - v),    alpha = 1 - exp(-dt / tau)

(``tau``: ``time_constant_s``; ``alpha = 1`` for ``tau <= 0``). The reference is the last
command, which the base tracks within its acceleration limit and which is steadier than any
measurement, unless it and ``v`` (in the base frame) differ by more than ``mismatch_mps``
(after a stop the base is still braking, or it was pushed): then it is ``v``.
"""

from __future__ import annotations

import math

import numpy as np

from attendant.types import FloatArray, Odometry, Twist2D


class VelocityFilter:
    """The low-passed odometry velocity and the reference velocity (see the module docstring).

    Args:
        time_constant_s: the low pass's time constant ``tau`` (s).
        mismatch_mps: the largest gap (m/s) between the last command and the filtered velocity
            at which the command is still the reference.
    """

    def __init__(self, time_constant_s: float, mismatch_mps: float) -> None:
        self.time_constant_s = time_constant_s
        self.mismatch_mps = mismatch_mps
        self._v: FloatArray = np.zeros(2)  # low-passed velocity, odom frame (m/s)

    def update(self, odometry: Odometry, dt_s: float) -> None:
        """Take one odometry reading, ``dt_s`` (s) after the last frame; non-finite readings are skipped."""
        tw = odometry.twist
        if not (math.isfinite(tw.vx_mps) and math.isfinite(tw.vy_mps) and math.isfinite(odometry.pose.yaw_rad)):
            return
        c, s = math.cos(odometry.pose.yaw_rad), math.sin(odometry.pose.yaw_rad)
        measured = np.array([c * tw.vx_mps - s * tw.vy_mps, s * tw.vx_mps + c * tw.vy_mps])
        tau = self.time_constant_s
        alpha = 1.0 if tau <= 0.0 else 1.0 - math.exp(-max(dt_s, 0.0) / tau)
        self._v = self._v + alpha * (measured - self._v)

    def reference(self, odometry: Odometry, last_cmd: Twist2D) -> Twist2D:
        """The velocity (base frame) to plan and command from, given the last command sent (base frame).

        The filtered velocity is rotated into the base frame by odometry's yaw; its turn rate
        is odometry's own.
        """
        cy, sy = math.cos(odometry.pose.yaw_rad), math.sin(odometry.pose.yaw_rad)
        vx, vy = float(self._v[0]), float(self._v[1])
        measured = Twist2D(cy * vx + sy * vy, -sy * vx + cy * vy, odometry.twist.wz_radps)
        c = last_cmd
        gap = math.hypot(c.vx_mps - measured.vx_mps, c.vy_mps - measured.vy_mps)
        return c if gap <= self.mismatch_mps else measured
