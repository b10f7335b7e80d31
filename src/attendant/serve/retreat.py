"""The robot screen's "go away": back off from the seated person to a respectful distance.

The command moves the robot straight away from the target at ``speed_mps``, or up to 90 deg
either side of that when the map or another tracked person is in the way, and stops once it
is ``distance_m`` from the target (or when every direction is blocked, saying so). It sees only
what the attendant sees: its pose estimate, the tracks and the map. A direction is free when
the points 0.2 to ``lookahead_m`` along it keep ``footprint_m + margin_m`` from the map's
obstacles and ``person_clearance_m`` from every other track.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from attendant.types import Pose2D, Track, Twist2D
from attendant.world.grid import OccupancyGrid

TURNS_DEG = (0.0, 30.0, -30.0, 60.0, -60.0, 90.0, -90.0)
"""The directions tried, relative to straight away from the target (deg), in order."""


@dataclass(frozen=True)
class RetreatConfig:
    """Parameters of :func:`retreat_command` (m, m/s)."""

    distance_m: float = 2.0
    speed_mps: float = 0.3
    lookahead_m: float = 0.6
    footprint_m: float = 0.3
    margin_m: float = 0.1
    person_clearance_m: float = 0.8


def _free(grid: OccupancyGrid, start: Pose2D, heading_rad: float, others: Sequence[Track], cfg: RetreatConfig) -> bool:
    steps = np.linspace(0.2, cfg.lookahead_m, 5)
    pts = np.stack(
        [start.x_m + steps * math.cos(heading_rad), start.y_m + steps * math.sin(heading_rad)], axis=1
    ).astype(np.float64)
    if not bool(np.all(grid.clearance_m(pts) >= cfg.footprint_m + cfg.margin_m)):
        return False
    return all(
        math.hypot(float(px) - o.x_m, float(py) - o.y_m) >= cfg.person_clearance_m for o in others for px, py in pts
    )


def retreat_command(
    grid: OccupancyGrid, robot: Pose2D | None, target: Track | None, others: Sequence[Track], cfg: RetreatConfig
) -> tuple[Twist2D, str]:
    """The command (base frame, m/s) and a one-line reason for one cycle of backing off.

    ``robot``: the pose estimate (map frame); ``target``: the target's track; ``others``: the
    other tracks. Zero with the reason when the distance is reached, when the pose or the
    target is unknown, or when no direction is free.
    """
    if robot is None or target is None:
        return Twist2D(), "go away: the robot's pose or the target is unknown"
    dx, dy = robot.x_m - target.x_m, robot.y_m - target.y_m
    distance = math.hypot(dx, dy)
    if distance >= cfg.distance_m:
        return Twist2D(), f"go away: at {distance:.1f} m from the person"
    away = math.atan2(dy, dx) if distance > 1e-6 else robot.yaw_rad + math.pi
    for turn in TURNS_DEG:
        heading = away + math.radians(turn)
        if _free(grid, robot, heading, others, cfg):
            local = heading - robot.yaw_rad
            return (
                Twist2D(cfg.speed_mps * math.cos(local), cfg.speed_mps * math.sin(local), 0.0),
                f"go away: backing off, {distance:.1f} of {cfg.distance_m:.1f} m",
            )
    return Twist2D(), f"go away: blocked at {distance:.1f} m"
