"""Where the robot heads: the behaviour's goal made something the planner can reach and stop at.

- :func:`lead_goal`: a walking target's follow goal moved ahead by the braking distance.
- :func:`reachable_goal`: a goal where the robot cannot stand moved to the nearest point it can.
- :class:`Arrival`: whether a goal is reached, with hysteresis.
- :func:`coming_back`: whether the target walks back at the robot (following would lead through them).

Positions in metres (map frame), speeds in m/s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from attendant.navigation.collision import PredictedPerson
from attendant.navigation.planner import PlannerConfig
from attendant.types import Pose2D, Track, Twist2D
from attendant.world.grid import OccupancyGrid

SEARCH_DIRECTIONS = 24
"""Candidates per ring of :func:`reachable_goal` (every 15 deg)."""

LEAD_MIN_SPEED_MPS = 0.2
"""A target slower than this (m/s) gets no lead: :func:`lead_goal` keeps the follow goal."""


def lead_goal(
    goal: Pose2D | None, target: Track | None, nav_grid: OccupancyGrid, planner: PlannerConfig, lead_max_m: float
) -> Pose2D | None:
    """The follow goal moved ahead along the target's velocity by its braking distance.

    The planner plans to rest at its goal; a walking target's follow goal moves on at the
    target's speed ``v``, so a plan to rest exactly there would always be braking and fall
    behind. Planning to a point ``min(v^2 / (2 a), lead_max_m)`` further on (``a``: the
    planner's braking deceleration, m/s^2) keeps the robot at the target's pace behind them;
    when the target stops (``v`` under :data:`LEAD_MIN_SPEED_MPS`) the goal is the follow goal
    itself, and so it is when the moved goal lacks the planner's map clearance
    (``robot_radius_m + map_margin_m``).
    """
    if goal is None or target is None:
        return goal
    speed = target.speed_mps
    if not math.isfinite(speed) or speed < LEAD_MIN_SPEED_MPS:
        return goal
    lead = min(speed**2 / (2.0 * planner.brake_mps2), lead_max_m)
    ux, uy = target.vx_mps / speed, target.vy_mps / speed
    moved = Pose2D(goal.x_m + lead * ux, goal.y_m + lead * uy, goal.yaw_rad)
    free = nav_grid.clearance_m(np.array([[moved.x_m, moved.y_m]]))[0]
    return moved if free >= planner.robot_radius_m + planner.map_margin_m else goal


def reachable_goal(
    goal: Pose2D,
    people: Sequence[PredictedPerson],
    nav_grid: OccupancyGrid,
    planner: PlannerConfig,
    step_m: float,
    radius_m: float,
) -> Pose2D:
    """``goal``, or the nearest point to it that the planner can stop at now.

    A follow goal can fall where the robot may not stand: beside a bystander, or too close
    to a wall. Rings of :data:`SEARCH_DIRECTIONS` candidates ``step_m`` apart, out to
    ``radius_m``, are searched, nearest ring first, for a point with the planner's map
    clearance (``robot_radius_m + map_margin_m``) outside every person's disc grown by
    ``robot_radius_m + person_margin_m``; the goal itself when none is found (the planner
    then reports the failure and the robot holds). The yaw is the goal's.
    """
    clearance = planner.robot_radius_m + planner.map_margin_m
    pos = np.array([[p.x_m, p.y_m] for p in people]).reshape(-1, 2)
    rad = np.array([p.radius_m for p in people]) + planner.robot_radius_m + planner.person_margin_m
    radii = np.arange(0.0, radius_m + 1e-9, step_m)
    angles = np.linspace(0.0, 2.0 * math.pi, SEARCH_DIRECTIONS, endpoint=False)
    dx = np.concatenate([[0.0], (radii[1:, None] * np.cos(angles)[None, :]).ravel()])
    dy = np.concatenate([[0.0], (radii[1:, None] * np.sin(angles)[None, :]).ravel()])
    pts = np.stack([goal.x_m + dx, goal.y_m + dy], axis=1)
    ok = nav_grid.clearance_m(pts) >= clearance
    if pos.shape[0]:
        d = np.hypot(pts[:, None, 0] - pos[None, :, 0], pts[:, None, 1] - pos[None, :, 1])
        ok &= np.all(d >= rad[None, :], axis=1)
    if not ok.any():
        return goal
    i = int(np.argmax(ok))  # candidates are ordered by distance from the goal
    return goal if i == 0 else Pose2D(float(pts[i, 0]), float(pts[i, 1]), goal.yaw_rad)


class Arrival:
    """Whether the robot has reached its goal and should stand still (a stateful goal check).

    Reached: within ``radius_m`` and slower than ``speed_mps``. It then stays reached,
    without replanning (which would make the robot hunt around the goal by centimetres,
    chasing pose noise), until it is pushed farther than ``release_m`` from the goal or the
    goal moves by more than ``goal_change_m``.
    """

    def __init__(self, radius_m: float, speed_mps: float, release_m: float, goal_change_m: float) -> None:
        self.radius_m = radius_m
        self.speed_mps = speed_mps
        self.release_m = release_m
        self.goal_change_m = goal_change_m
        self._at: Pose2D | None = None  # the goal last reached

    def reached(self, pose: Pose2D, measured: Twist2D, goal: Pose2D | None) -> bool:
        """Whether the robot at ``pose`` moving at ``measured`` (odometry) has reached ``goal`` (None: no goal)."""
        if goal is None:
            self._at = None
            return False
        distance = math.hypot(goal.x_m - pose.x_m, goal.y_m - pose.y_m)
        if self._at is not None:
            if self._at.distance_to(goal) <= self.goal_change_m and distance <= self.release_m:
                return True
            self._at = None
        slow = math.hypot(measured.vx_mps, measured.vy_mps) < self.speed_mps
        if distance <= self.radius_m and slow:
            self._at = goal
            return True
        return False


def coming_back(pose: Pose2D, target: Track, reach_m: float, walking_mps: float) -> bool:
    """Whether the target walks towards the robot at ``walking_mps`` or faster from within ``reach_m``.

    With ``d`` the robot's offset from the target, their speed towards it is
    ``v . d / |d|``; following would then lead the robot through them.
    """
    dx, dy = pose.x_m - target.x_m, pose.y_m - target.y_m
    d = math.hypot(dx, dy)
    if not math.isfinite(d) or d < 1e-6 or d > reach_m:
        return False
    towards = (target.vx_mps * dx + target.vy_mps * dy) / d
    return math.isfinite(towards) and towards >= walking_mps


def within(pose: Pose2D, other: Track | Pose2D, distance_m: float) -> bool:
    """Whether the robot at ``pose`` is within ``distance_m`` (m, centre to centre) of ``other`` (a person or a point)."""
    return math.hypot(other.x_m - pose.x_m, other.y_m - pose.y_m) <= distance_m


def staging_goal(person: Track, goal: Pose2D, distance_m: float) -> Pose2D:
    """Where the robot waits for ``person`` to be seated: on the line from them to ``goal``, ``distance_m`` from them.

    The waiting position ``goal`` lies beside the person (0.5 m, front-left or front-right); the
    point ``distance_m`` (m) out along that bearing is as near to it as the hold distance allows.
    Facing as the goal does; a goal already that far out (or on the person: no bearing) is itself.
    """
    dx, dy = goal.x_m - person.x_m, goal.y_m - person.y_m
    d = math.hypot(dx, dy)
    if not math.isfinite(d) or d < 1e-6 or d >= distance_m:
        return goal
    return Pose2D(person.x_m + dx * distance_m / d, person.y_m + dy * distance_m / d, goal.yaw_rad)
