"""The omnidirectional base: velocity/acceleration limits, motion, odometry with drift.

Commands are ``Twist2D`` in the base frame. Each step the achieved velocity moves toward
the command by at most the acceleration limits, is clipped to the speed limits, and the
pose advances by the exact motion of a constant body-frame twist over ``dt``. Odometry
integrates the true increments corrupted as :class:`~attendant.sim.config.OdometryNoiseConfig`
describes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from attendant.sim.config import OdometryNoiseConfig, RobotConfig
from attendant.types import FloatArray, Pose2D, Twist2D


@dataclass(frozen=True)
class RobotState:
    """True pose (map frame) and achieved body-frame velocity of the base."""

    pose: Pose2D
    twist: Twist2D


def limit_twist(current: Twist2D, command: Twist2D, cfg: RobotConfig, dt_s: float) -> Twist2D:
    """The velocity reached after ``dt_s`` when commanded ``command`` from ``current``.

    The linear change splits into braking (its component against the current velocity),
    bounded in norm by ``max_decel_mps2 * dt``, and the rest, bounded by ``max_accel_mps2 *
    dt``; the yaw-rate change is bounded by ``max_yaw_accel_radps2 * dt``; the result is
    within the speed limits. Non-finite commands count as zero.
    """
    vx, vy, wz = (v if math.isfinite(v) else 0.0 for v in (command.vx_mps, command.vy_mps, command.wz_radps))
    speed = math.hypot(vx, vy)
    if speed > cfg.max_speed_mps:
        vx, vy = vx * cfg.max_speed_mps / speed, vy * cfg.max_speed_mps / speed
    wz = min(max(wz, -cfg.max_yaw_rate_radps), cfg.max_yaw_rate_radps)
    dvx, dvy = vx - current.vx_mps, vy - current.vy_mps
    v_now = math.hypot(current.vx_mps, current.vy_mps)
    bx = by = 0.0
    if v_now > 1e-9:
        ux, uy = current.vx_mps / v_now, current.vy_mps / v_now
        along = min(0.0, dvx * ux + dvy * uy)  # the braking part of the change (<= 0)
        dvx, dvy = dvx - along * ux, dvy - along * uy
        along = max(along, -cfg.max_decel_mps2 * dt_s)
        bx, by = along * ux, along * uy
    dv = math.hypot(dvx, dvy)
    max_dv = cfg.max_accel_mps2 * dt_s
    if dv > max_dv:
        dvx, dvy = dvx * max_dv / dv, dvy * max_dv / dv
    dvx, dvy = dvx + bx, dvy + by
    max_dw = cfg.max_yaw_accel_radps2 * dt_s
    dw = min(max(wz - current.wz_radps, -max_dw), max_dw)
    return Twist2D(current.vx_mps + dvx, current.vy_mps + dvy, current.wz_radps + dw)


def twist_increment(twist: Twist2D, dt_s: float) -> Pose2D:
    """The pose change (base frame) of moving at a constant body twist for ``dt_s`` (exact)."""
    dth = twist.wz_radps * dt_s
    vx, vy = twist.vx_mps * dt_s, twist.vy_mps * dt_s
    if abs(dth) < 1e-9:
        return Pose2D(vx, vy, dth)
    s, c = math.sin(dth), math.cos(dth)
    a, b = s / dth, (1.0 - c) / dth
    return Pose2D(a * vx - b * vy, b * vx + a * vy, dth)


def step_robot(state: RobotState, command: Twist2D, cfg: RobotConfig, dt_s: float) -> RobotState:
    """Advance the base by ``dt_s`` under ``command`` (no collision handling)."""
    twist = limit_twist(state.twist, command, cfg, dt_s)
    return RobotState(state.pose.compose(twist_increment(twist, dt_s)), twist)


def draw_odometry_bias(cfg: OdometryNoiseConfig, rng: np.random.Generator) -> FloatArray:
    """The episode's scale errors ``(3,)`` on ``(dx, dy, dyaw)``."""
    return np.asarray(rng.normal(0.0, 1.0, 3) * cfg.scale_bias_sigma, dtype=np.float64)


def noisy_increments(
    increments: FloatArray, bias: FloatArray, cfg: OdometryNoiseConfig, normal: FloatArray
) -> FloatArray:
    """Odometry's view ``(N, 3)`` of true base-frame increments ``(N, 3)`` ``[dx, dy, dyaw]``.

    ``bias`` ``(3,)`` from :func:`draw_odometry_bias`; ``normal`` ``(N, 3)`` standard normal draws.
    """
    inc = np.asarray(increments, dtype=np.float64).reshape(-1, 3)
    d = np.hypot(inc[:, 0], inc[:, 1])
    sd_t = np.sqrt(cfg.translation_noise_m2_per_m * d)
    sd_r = np.sqrt(cfg.rotation_noise_rad2_per_rad * np.abs(inc[:, 2]) + cfg.rotation_noise_rad2_per_m * d)
    sd = np.stack([sd_t, sd_t, sd_r], axis=1)
    return np.asarray(inc * (1.0 + bias) + sd * normal.reshape(-1, 3), dtype=np.float64)
