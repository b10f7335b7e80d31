"""The person motion model of the tracker's UKF: state ``[x, y, vx, vy, yaw]``.

Position and velocity follow a (optionally damped) constant-velocity model driven by
white acceleration noise; body yaw is a random walk that relaxes towards the walking
direction once the person walks (people mostly face where they go):

    v'   = v e^(-dt / tau_v)                       (tau_v = inf while measured)
    p'   = p + v tau_v (1 - e^(-dt / tau_v))       (= p + v dt for tau_v = inf)
    yaw' = yaw + g(|v|) (1 - e^(-dt / tau_yaw)) wrap(atan2(vy, vx) - yaw)

with ``g`` rising linearly from 0 at ``yaw_follow_min_speed_mps`` to 1 at
``yaw_follow_full_speed_mps``. The yaw coupling makes the model nonlinear (hence the
UKF); with ``yaw_follow_time_s = inf`` and ``tau_v = inf`` it is linear.
Velocity damping is applied to tracks that missed their last measurement, so a person
who stops behind an occluder is not extrapolated metres away.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from attendant.types import FloatArray, wrap_angles
from attendant.validation import require_positive

STATE_DIM = 5
"""Number of states: ``x_m, y_m, vx_mps, vy_mps, yaw_rad``."""

STATE_ANGLES: NDArray[np.bool_] = np.array([False, False, False, False, True])
"""Which state components are angles (only the body yaw)."""


@dataclass(frozen=True)
class MotionConfig:
    """Process model and process noise, tuned for walking, turning, stopping and sitting.

    Attributes:
        accel_std_mps2: white acceleration noise density (m/s^2 per sqrt(Hz)); 1.5 lets a
            1.3 m/s walker stop or start within about a second.
        yaw_rate_std_radps: random-walk density of body yaw (rad/s per sqrt(Hz)); turns
            on the spot and sitting down rotate the body quickly.
        yaw_follow_time_s: time constant with which body yaw aligns with the walking
            direction (``inf`` switches the coupling off).
        yaw_follow_min_speed_mps: below this speed walking direction says nothing of yaw.
        yaw_follow_full_speed_mps: from this speed on the coupling is at full strength.
        coast_velocity_time_s: velocity time constant of a track that missed its
            measurement (``inf``: no damping).
    """

    accel_std_mps2: float = 0.6
    yaw_rate_std_radps: float = 1.2
    yaw_follow_time_s: float = 0.5
    yaw_follow_min_speed_mps: float = 0.25
    yaw_follow_full_speed_mps: float = 0.6
    coast_velocity_time_s: float = 1.5

    def __post_init__(self) -> None:
        require_positive(self, "accel_std_mps2", "yaw_rate_std_radps")
        for name in ("yaw_follow_time_s", "coast_velocity_time_s"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name} must be positive (inf allowed), got {getattr(self, name)}")
        if not (0.0 <= self.yaw_follow_min_speed_mps < self.yaw_follow_full_speed_mps):
            raise ValueError("need 0 <= yaw_follow_min_speed_mps < yaw_follow_full_speed_mps")


def propagate(points: FloatArray, dt_s: float, velocity_time_s: FloatArray, config: MotionConfig) -> FloatArray:
    """Apply the process model to sigma points.

    Args:
        points: ``(T, K, 5)`` states (any ``K``, e.g. the sigma points of ``T`` tracks).
        dt_s: time step (s), >= 0.
        velocity_time_s: ``(T,)`` velocity damping time constant per track (``inf``: none).
        config: the model's parameters.

    Returns:
        ``(T, K, 5)`` propagated states (yaw not wrapped, to keep sigma points continuous).
    """
    out = points.copy()
    damped = np.isfinite(velocity_time_s)
    tau = np.where(damped, velocity_time_s, 1.0)
    decay = np.where(damped, np.exp(-dt_s / tau), 1.0)  # (T,)
    travel = np.where(damped, tau * (1.0 - decay), dt_s)
    v = points[:, :, 2:4]
    out[:, :, 0:2] = points[:, :, 0:2] + v * travel[:, None, None]
    out[:, :, 2:4] = v * decay[:, None, None]
    if math.isfinite(config.yaw_follow_time_s) and dt_s > 0.0:
        speed = np.hypot(v[:, :, 0], v[:, :, 1])
        span = config.yaw_follow_full_speed_mps - config.yaw_follow_min_speed_mps
        g = np.clip((speed - config.yaw_follow_min_speed_mps) / span, 0.0, 1.0)
        heading = np.arctan2(v[:, :, 1], v[:, :, 0])
        pull = 1.0 - math.exp(-dt_s / config.yaw_follow_time_s)
        out[:, :, 4] = points[:, :, 4] + g * pull * wrap_angles(heading - points[:, :, 4])
    return out


def process_noise(dt_s: float, config: MotionConfig) -> FloatArray:
    """Process noise ``(5, 5)`` over ``dt_s``: continuous white acceleration, yaw random walk.

    Per axis ``q_a^2 [[dt^3/3, dt^2/2], [dt^2/2, dt]]`` on (position, velocity); ``q_yaw^2 dt``.
    """
    q = np.zeros((STATE_DIM, STATE_DIM))
    qa = config.accel_std_mps2**2
    for i in (0, 1):
        q[i, i] = qa * dt_s**3 / 3.0
        q[i, i + 2] = q[i + 2, i] = qa * dt_s**2 / 2.0
        q[i + 2, i + 2] = qa * dt_s
    q[4, 4] = config.yaw_rate_std_radps**2 * dt_s
    return q
