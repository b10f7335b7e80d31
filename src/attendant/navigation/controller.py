"""Trajectory following for the omnidirectional base, with a safety stop.

The command in the map frame is the trajectory's velocity at the current time plus a
proportional correction of the position error, limited in speed and in change from
the measured velocity (acceleration limit)::

    v = sat_vmax( v_ref(t) + k_p * (p_ref(t) - p) ),   |v - v_measured| <= a_max * dt

and it is rotated into the base frame. The yaw rate turns the robot towards the
requested heading (e.g. the target person) or, with none, towards the direction of
travel: ``wz = sat(k_yaw * wrap(heading - yaw))``.

Safety stop: the positions the trajectory visits in the next ``check_horizon_s`` are
tested against the latest scan end points (map frame) and the tracked people
(predicted at constant velocity). When any of them would come within the robot's
footprint, the command is zero at once. A zero command is the fastest stop the
base can make: it decelerates at its own hardware limit; the controller does not
ramp the velocity down on a safety stop (only normal tracking is acceleration-limited).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numba
import numpy as np

from attendant.navigation.collision import PredictedPerson, people_arrays
from attendant.navigation.trajectory import Trajectory
from attendant.types import FloatArray, Pose2D, Twist2D, wrap_angle
from attendant.validation import require_non_negative, require_positive


@dataclass(frozen=True)
class ControllerConfig:
    """Parameters of :class:`TrajectoryController` (SI units).

    Attributes:
        max_speed_mps: speed limit of the command (m/s).
        max_accel_mps2: limit on the command's change from the measured velocity (m/s^2).
        max_yaw_rate_radps: yaw-rate limit (rad/s).
        position_gain_per_s: ``k_p`` (1/s).
        yaw_gain_per_s: ``k_yaw`` (1/s).
        heading_min_speed_mps: below this speed, with no heading requested, yaw is held.
        check_horizon_s: how far along the trajectory the safety check looks (s).
        check_step_s: spacing of the checked trajectory samples (s).
        robot_radius_m: footprint radius (m); a scan point or person closer than this
            (plus the person's radius) to a checked position blocks the path.
        stop_margin_m: extra distance added to the footprint in the check (m).
    """

    max_speed_mps: float = 1.0
    max_accel_mps2: float = 1.0
    max_yaw_rate_radps: float = 1.5
    position_gain_per_s: float = 1.5
    yaw_gain_per_s: float = 2.0
    heading_min_speed_mps: float = 0.2
    check_horizon_s: float = 1.0
    check_step_s: float = 0.05
    robot_radius_m: float = 0.30
    stop_margin_m: float = 0.0

    def __post_init__(self) -> None:
        require_positive(
            self, "max_speed_mps", "max_accel_mps2", "max_yaw_rate_radps", "check_horizon_s", "check_step_s"
        )
        require_non_negative(
            self, "position_gain_per_s", "yaw_gain_per_s", "heading_min_speed_mps", "robot_radius_m", "stop_margin_m"
        )


@dataclass(frozen=True)
class ControlOutput:
    """A command and why it is what it is.

    Attributes:
        twist: the command in the base frame.
        blocked: the safety stop fired.
        reason: ``"tracking"``, ``"blocked by obstacle"``, ``"blocked by person"`` or ``"no trajectory"``.
    """

    twist: Twist2D
    blocked: bool
    reason: str


HOLD = ControlOutput(Twist2D(0.0, 0.0, 0.0), False, "no trajectory")


def path_blocked(
    trajectory: Trajectory,
    t_now_s: float,
    obstacles_xy_m: FloatArray,
    people: Sequence[PredictedPerson],
    cfg: ControllerConfig,
) -> str | None:
    """Why the next ``check_horizon_s`` of ``trajectory`` is blocked, or None when clear.

    ``t_now_s`` is the current time on the trajectory's clock; ``obstacles_xy_m`` are scan
    end points ``(M, 2)`` in the map frame; people are predicted from now (time 0).
    """
    ts = t_now_s + np.arange(0.0, cfg.check_horizon_s + 1e-9, cfg.check_step_s)
    ts = np.clip(ts, trajectory.t_s[0], trajectory.t_s[-1])
    px = np.interp(ts, trajectory.t_s, trajectory.x_m)
    py = np.interp(ts, trajectory.t_s, trajectory.y_m)
    radius = cfg.robot_radius_m + cfg.stop_margin_m
    pts = np.ascontiguousarray(obstacles_xy_m, dtype=np.float64).reshape(-1, 2)
    if pts.shape[0] and _any_point_within(px, py, pts, radius):
        return "blocked by obstacle"
    pos, vel, rad = people_arrays(people)
    if pos.shape[0]:
        dt = ts - t_now_s
        qx = pos[None, :, 0] + vel[None, :, 0] * dt[:, None]
        qy = pos[None, :, 1] + vel[None, :, 1] * dt[:, None]
        d = np.hypot(qx - px[:, None], qy - py[:, None])
        if bool((d < radius + rad[None, :]).any()):
            return "blocked by person"
    return None


@numba.njit(cache=True)
def _any_point_within(px: FloatArray, py: FloatArray, pts: FloatArray, radius_m: float) -> bool:
    """Whether any point ``(M, 2)`` lies closer than ``radius_m`` to any position ``(px[k], py[k])``."""
    lo_x, hi_x = px.min() - radius_m, px.max() + radius_m
    lo_y, hi_y = py.min() - radius_m, py.max() + radius_m
    r2 = radius_m * radius_m
    for i in range(pts.shape[0]):
        x, y = pts[i, 0], pts[i, 1]
        if x < lo_x or x > hi_x or y < lo_y or y > hi_y:  # outside the swept box: cannot be near
            continue
        for k in range(px.shape[0]):
            dx, dy = x - px[k], y - py[k]
            if dx * dx + dy * dy < r2:
                return True
    return False


class TrajectoryController:
    """Follows a :class:`Trajectory`; stateless between calls (the measured velocity is an input)."""

    def __init__(self, cfg: ControllerConfig) -> None:
        self.cfg = cfg

    def command(
        self,
        trajectory: Trajectory | None,
        t_now_s: float,
        pose: Pose2D,
        velocity: Twist2D,
        dt_s: float,
        obstacles_xy_m: FloatArray,
        people: Sequence[PredictedPerson],
        heading_rad: float | None = None,
    ) -> ControlOutput:
        """The command for this cycle.

        Args:
            trajectory: the plan (map frame), or None to hold still.
            t_now_s: current time on the trajectory's clock (s).
            pose: robot pose, map frame.
            velocity: measured base velocity (base frame).
            dt_s: control period (s), for the acceleration limit.
            obstacles_xy_m: latest scan end points ``(M, 2)``, map frame.
            people: tracked people, map frame, predicted from now.
            heading_rad: yaw to turn to (map frame), or None to face the direction of travel.
        """
        if trajectory is None:
            return HOLD
        cfg = self.cfg
        reason = path_blocked(trajectory, t_now_s, obstacles_xy_m, people, cfg)
        if reason is not None:
            return ControlOutput(Twist2D(0.0, 0.0, 0.0), True, reason)
        p_ref, v_ref = trajectory.sample(t_now_s)
        p = np.array([pose.x_m, pose.y_m])
        v = v_ref + cfg.position_gain_per_s * (p_ref - p)
        speed = float(np.hypot(*v))
        if speed > cfg.max_speed_mps:
            v = v * (cfg.max_speed_mps / speed)
        c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
        v_meas = np.array([c * velocity.vx_mps - s * velocity.vy_mps, s * velocity.vx_mps + c * velocity.vy_mps])
        dv = v - v_meas
        dv_norm = float(np.hypot(*dv))
        dv_max = cfg.max_accel_mps2 * dt_s
        if dv_norm > dv_max:
            v = v_meas + dv * (dv_max / dv_norm)
        heading = heading_rad
        if heading is None and float(np.hypot(*v_ref)) >= cfg.heading_min_speed_mps:
            heading = math.atan2(v_ref[1], v_ref[0])
        wz = 0.0
        if heading is not None:
            wz = float(
                np.clip(
                    cfg.yaw_gain_per_s * wrap_angle(heading - pose.yaw_rad),
                    -cfg.max_yaw_rate_radps,
                    cfg.max_yaw_rate_radps,
                )
            )
        vx_b = c * v[0] + s * v[1]
        vy_b = -s * v[0] + c * v[1]
        return ControlOutput(Twist2D(float(vx_b), float(vy_b), wz), False, "tracking")
