"""The motion part of a cycle: from the goal to a command, by pursuit or by the planner and the controller.

Two ways to the goal:

- Pursuit (:meth:`Motion.pursue`, :mod:`attendant.navigation.pursuit`): a measured target's
  follow goal within ``pursuit.range_m`` and in straight, clear sight (``pursuit.clearance_m``
  from the map) is chased directly; the goal, decided at ``t_d``, is carried forward at the
  target's velocity to now, ``g + v (t - t_d)``.
- Planning (:meth:`Motion.navigate`): the kinodynamic planner plans from the robot's state
  to rest at the goal, at most every ``replan_period_s`` and at once when the goal moved by
  more than ``goal_change_m``; the controller follows the plan every frame.

In both, the controller's stop check looks at the frame's scan points away from the people
seen in it (:func:`stop_points`) and at every track as a disc moving at constant velocity
(:func:`planning_people`). The commands returned here have not passed the safety layer yet.
Positions in metres (map frame), velocities in m/s, times in s.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from attendant.navigation.collision import PredictedPerson
from attendant.navigation.errors import PlanningError
from attendant.navigation.pursuit import pursuit_trajectory, segment_clear
from attendant.navigation.trajectory import Trajectory
from attendant.safety.scan_points import ScanPoints
from attendant.system.config import AttendantConfig
from attendant.system.goals import reachable_goal
from attendant.system.interfaces import Controller, Planner
from attendant.system.timing import StageClock
from attendant.types import FloatArray, Pose2D, Track, Twist2D, wrap_angle
from attendant.world.grid import OccupancyGrid

STOP = Twist2D(0.0, 0.0, 0.0)

MIN_CONTROL_PERIOD_S = 1e-3
"""The controller's period is never taken shorter than this (s; the first frame has no period)."""


@dataclass(frozen=True, eq=False)
class MotionFrame:
    """What the motion stages of one cycle work from (map frame).

    Attributes:
        stamp_s: the frame's time (s).
        dt_s: time since the last frame (s).
        pose: the robot's pose.
        velocity: the reference velocity (base frame; :mod:`attendant.system.odometry`).
        target: the target's track.
        target_id: the lock's target id.
        people: every track as a disc for the planner and the stop check.
        tracks: the confirmed tracks.
        points: this frame's scan end points.
    """

    stamp_s: float
    dt_s: float
    pose: Pose2D
    velocity: Twist2D
    target: Track
    target_id: int | None
    people: list[PredictedPerson]
    tracks: tuple[Track, ...]
    points: ScanPoints


def planning_people(
    pose: Pose2D, tracks: Sequence[Track], target_id: int | None, config: AttendantConfig
) -> list[PredictedPerson]:
    """Every track as a disc moving at constant velocity, for the planner and the stop check.

    The target's disc has ``target_radius_m``, anyone else's ``person_radius_m``; a person
    already closer than the planner's gap (``robot_radius_m + person_margin_m``, plus 2 cm)
    shrinks to "no closer than now", so that the robot can plan its way out instead of
    freezing. A non-finite velocity counts as standing still.
    """
    pc = config.planner
    people = []
    for t in tracks:
        radius = config.target_radius_m if t.track_id == target_id else config.person_radius_m
        now = math.hypot(t.x_m - pose.x_m, t.y_m - pose.y_m) - pc.robot_radius_m - pc.person_margin_m - 0.02
        vx = t.vx_mps if math.isfinite(t.vx_mps) else 0.0
        vy = t.vy_mps if math.isfinite(t.vy_mps) else 0.0
        people.append(PredictedPerson(t.x_m, t.y_m, vx, vy, max(0.0, min(radius, now))))
    return people


def stop_points(points: ScanPoints, tracks: Sequence[Track]) -> FloatArray:
    """Scan end points ``(M, 2)`` (map frame) for the controller's stop check.

    Points near a person tracked in this scan are left out (``ScanPoints.person_radius_m``):
    people are checked as moving discs with their predicted motion (a walking target's
    trailing leg is not an obstacle standing on the path). Everything else the scanners see
    stays in, also where a coasting (unseen) track is only guessed to be.
    """
    seen = [t for t in tracks if not t.coasting]
    return points.away_from(np.array([[t.x_m, t.y_m] for t in seen]).reshape(-1, 2))


class Motion:
    """Pursuit and planning towards the goal, and the plan being followed.

    Args:
        planner: plans to rest at a goal (stage ``"planning"``).
        controller: follows a plan, with its stop check (stage ``"control"``).
        nav_grid: the map with the seats' footprints blocked.
        config: the attendant's parameters (``replan_period_s``, ``goal_change_m``, the goal
            search, ``pursuit``; ``planner`` must be the planner's own).
        rng: the planner's randomness.
        clock: times the planner's and the controller's calls.
    """

    def __init__(
        self,
        planner: Planner,
        controller: Controller,
        nav_grid: OccupancyGrid,
        config: AttendantConfig,
        rng: np.random.Generator,
        clock: StageClock,
    ) -> None:
        self.planner = planner
        self.controller = controller
        self.nav_grid = nav_grid
        self.config = config
        self.rng = rng
        self.clock = clock
        self.trajectory: Trajectory | None = None  # the plan being followed
        self._plan_stamp_s = -math.inf  # when it started (its clock's zero)
        self._plan_goal: Pose2D | None = None  # the goal it was planned to (None: plan at once)
        self._plan_retry_s = -math.inf  # when planning last failed while a plan was kept
        self._plan_error = ""

    def drop(self) -> None:
        """Forget the plan (the robot stops)."""
        self.trajectory = None

    def hold(self) -> None:
        """Forget the plan and its goal (the robot stands; the next goal is planned at once)."""
        self.trajectory = None
        self._plan_goal = None

    def pursue(self, frame: MotionFrame, decided_s: float, goal: Pose2D | None) -> tuple[Twist2D, str] | None:
        """The follow command by pursuit of the moving follow goal, or None when the planner is needed.

        Used when the target is measured (not coasting), the follow goal (decided at
        ``decided_s``, carried forward to now) is within ``pursuit.range_m``, the straight way
        to it keeps ``pursuit.clearance_m`` from the map, and the controller's stop check finds
        the next second of the pursuit clear; otherwise (a wall or a person between, or far
        away) the planner finds the way. Returns the command (base frame) and why it stops ("").
        """
        pcfg = self.config.pursuit
        stamp_s, pose, target = frame.stamp_s, frame.pose, frame.target
        if goal is None or pcfg.range_m <= 0.0 or target.coasting:
            return None
        robot_xy = np.array([pose.x_m, pose.y_m])
        velocity_xy = np.array([target.vx_mps, target.vy_mps])
        goal_xy = np.array([goal.x_m, goal.y_m]) + velocity_xy * max(0.0, stamp_s - decided_s)
        if not np.all(np.isfinite(velocity_xy)) or float(np.hypot(*(goal_xy - robot_xy))) > pcfg.range_m:
            return None
        if not segment_clear(self.nav_grid, robot_xy, goal_xy, pcfg.clearance_m):
            return None
        reference = pursuit_trajectory(robot_xy, goal_xy, velocity_xy, pcfg)
        points = stop_points(frame.points, frame.tracks)
        heading = math.atan2(target.y_m - pose.y_m, target.x_m - pose.x_m)
        dt_s = max(frame.dt_s, MIN_CONTROL_PERIOD_S)
        with self.clock.stage("control"):
            out = self.controller.command(reference, 0.0, pose, frame.velocity, dt_s, points, frame.people, heading)
        if out.blocked:  # the controller's stop check found the next second of the pursuit blocked
            return None
        self.trajectory = reference
        self._plan_stamp_s = stamp_s
        self._plan_goal = None  # back to the planner: plan at once
        self.planner.reset()
        return out.twist, ""

    def navigate(self, frame: MotionFrame, goal: Pose2D | None) -> tuple[Twist2D, str]:
        """The planner's way to ``goal`` (None: stand): replan when due, follow the plan.

        Returns the command (base frame) and why the robot is stopped ("" when it is not).
        A failed replan keeps the last plan, if any: it was collision-free and ends at rest,
        a controlled stop along a known-clear path (zero velocity at once could coast the
        robot into a wall); planning is tried again after ``replan_period_s`` or once the
        goal moves.
        """
        cfg = self.config
        stamp_s, pose, people, target = frame.stamp_s, frame.pose, frame.people, frame.target
        if goal is None:
            self.hold()
            self.planner.reset()
            return STOP, ""
        goal = reachable_goal(
            goal, people, self.nav_grid, cfg.planner, cfg.goal_search_step_m, cfg.goal_search_radius_m
        )
        moved = self._plan_goal is None or self._plan_goal.distance_to(goal) > cfg.goal_change_m
        due = stamp_s - max(self._plan_stamp_s, self._plan_retry_s) >= cfg.replan_period_s
        if moved or due:
            try:
                with self.clock.stage("planning"):
                    self.trajectory = self.planner.plan(pose, frame.velocity, goal, self.nav_grid, people, self.rng)
            except PlanningError as exc:
                self._plan_goal = goal
                self._plan_error = f"planning failed: {exc}"
                if self.trajectory is None:
                    self._plan_stamp_s = stamp_s
                    return STOP, self._plan_error
                self._plan_retry_s = stamp_s
            else:
                self._plan_stamp_s = stamp_s
                self._plan_goal = goal
                self._plan_error = ""
        if self.trajectory is None:
            return STOP, self._plan_error
        points = stop_points(frame.points, frame.tracks)
        heading = wrap_angle(math.atan2(target.y_m - pose.y_m, target.x_m - pose.x_m))
        t_now = stamp_s - self._plan_stamp_s
        dt_s = max(frame.dt_s, MIN_CONTROL_PERIOD_S)
        with self.clock.stage("control"):
            out = self.controller.command(self.trajectory, t_now, pose, frame.velocity, dt_s, points, people, heading)
        return out.twist, out.reason if out.blocked else ""
