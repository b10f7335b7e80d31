"""A ground-truth follower: the robot's policy in ``attendant simulate`` until the real stack runs.

It knows the target's true pose and keeps ``follow_distance_m`` behind the target on
the line from the target to the robot, holding still while the target is within
``stop_distance_m`` (paper Sec. III-C-1). A proportional controller gives the velocity;
a safety check scales it down (to a stop) whenever the footprint, swept along the
commanded velocity for the lookahead plus the braking time, would come closer than
``safety_margin_m`` to a wall, a seat or a person.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from attendant.sim.clearance import point_circles_distance, point_polygons_distance, point_segments_distance
from attendant.sim.config import RobotConfig
from attendant.sim.env import GroundTruth
from attendant.sim.lidar import grid_boundary_segments
from attendant.sim.shapes import polygon_segments
from attendant.types import Twist2D, wrap_angle
from attendant.validation import require_non_negative, require_positive
from attendant.world.scenario import Scenario

SPEED_FACTORS = (1.0, 0.6, 0.3, 0.1, 0.0)
"""Fractions of the proportional command tried, fastest first, until one is safe."""

SWEEP_SAMPLES = 5
"""Points checked along the swept path."""


@dataclass(frozen=True)
class FollowerConfig:
    """Gains (1/s), distances (m) and times (s) of :class:`GroundTruthFollower`."""

    follow_distance_m: float = 1.0
    stop_distance_m: float = 1.0
    gain_per_s: float = 1.5
    yaw_gain_per_s: float = 2.5
    lookahead_s: float = 0.3
    safety_margin_m: float = 0.05
    person_radius_m: float = 0.25
    robot: RobotConfig = field(default_factory=RobotConfig)

    def __post_init__(self) -> None:
        require_positive(
            self, "follow_distance_m", "stop_distance_m", "gain_per_s", "yaw_gain_per_s", "person_radius_m"
        )
        require_non_negative(self, "lookahead_s", "safety_margin_m")


class GroundTruthFollower:
    """Follows the target of a scenario using ground truth (no perception)."""

    def __init__(self, scenario: Scenario, cfg: FollowerConfig | None = None) -> None:
        self.cfg = cfg if cfg is not None else FollowerConfig()
        grid = scenario.grid
        self._walls = grid_boundary_segments(grid.blocked, grid.resolution_m, (grid.origin.x_m, grid.origin.y_m))
        self._seats = np.array([polygon_segments(s.corners_xy()[::-1]) for s in scenario.seats]).reshape(-1, 4, 4)
        self._seat_inner = np.array([min(s.width_m, s.depth_m) / 2.0 for s in scenario.seats])

    def clearance_m(self, x_m: float, y_m: float, truth: GroundTruth) -> float:
        """Clearance (m) of the footprint centred at ``(x_m, y_m)`` to walls, seats and people."""
        d = math.inf
        if self._walls.shape[0]:
            d = float(point_segments_distance(x_m, y_m, self._walls).min())
        if self._seats.shape[0]:
            d = min(d, float(point_polygons_distance(x_m, y_m, self._seats, self._seat_inner).min()))
        if truth.people:
            centres = np.array([[p.pose.x_m, p.pose.y_m] for p in truth.people])
            d = min(
                d,
                float(point_circles_distance(x_m, y_m, centres, np.full(len(centres), self.cfg.person_radius_m)).min()),
            )
        return d - self.cfg.robot.footprint_radius_m

    def command(self, truth: GroundTruth) -> Twist2D:
        """The base-frame velocity command for the state ``truth``."""
        cfg = self.cfg
        robot, target = truth.robot, truth.target.pose
        dx, dy = target.x_m - robot.x_m, target.y_m - robot.y_m
        dist = math.hypot(dx, dy)
        wz = cfg.yaw_gain_per_s * wrap_angle(math.atan2(dy, dx) - robot.yaw_rad) if dist > 1e-6 else 0.0
        vx = vy = 0.0
        if dist > cfg.stop_distance_m:
            gx = target.x_m - dx / dist * cfg.follow_distance_m
            gy = target.y_m - dy / dist * cfg.follow_distance_m
            vx, vy = cfg.gain_per_s * (gx - robot.x_m), cfg.gain_per_s * (gy - robot.y_m)
            speed = math.hypot(vx, vy)
            if speed > cfg.robot.max_speed_mps:
                vx, vy = vx * cfg.robot.max_speed_mps / speed, vy * cfg.robot.max_speed_mps / speed
            vx, vy = self._safe(vx, vy, truth)
        c, s = math.cos(robot.yaw_rad), math.sin(robot.yaw_rad)
        return Twist2D(c * vx + s * vy, -s * vx + c * vy, wz)

    def _safe(self, vx: float, vy: float, truth: GroundTruth) -> tuple[float, float]:
        """The fastest scaled version of the map-frame velocity whose swept path stays clear."""
        cfg = self.cfg
        robot = truth.robot
        now = self.clearance_m(robot.x_m, robot.y_m, truth)
        for f in SPEED_FACTORS:
            ux, uy = vx * f, vy * f
            speed = math.hypot(ux, uy)
            horizon = cfg.lookahead_s + speed / (2.0 * cfg.robot.max_accel_mps2)
            ok = True
            for k in range(1, SWEEP_SAMPLES + 1):
                t = horizon * k / SWEEP_SAMPLES
                c = self.clearance_m(robot.x_m + ux * t, robot.y_m + uy * t, truth)
                if c < cfg.safety_margin_m and c < now:
                    ok = False
                    break
            if ok:
                return ux, uy
        return 0.0, 0.0
