"""Following a walking person 1.0 m behind (the paper's Sec. III-C-1 and Fig. 5).

The destination is ``distance_m`` behind the target along its direction of motion, facing
the target. When the person steps within ``hold_radius_m`` of the robot, the robot stops
following (holds) until the person leaves that area. "Steps into" is read literally: a
person nearer than the radius who is walking away from the robot (at ``walking_away_mps``
or faster) does not start a hold; with the paper's equal follow distance and hold radius,
the robot otherwise holds whenever it is a centimetre early, e.g. while cutting a corner. :func:`follow_goal` is the memoryless
rule; :class:`Follower` adds what a real loop needs: the hold hysteresis, a smoothed
motion direction (so a turning person swings the goal round gradually), and the last
motion direction for a person who has slowed down or stopped.

If a map is given, a goal inside an inflated obstacle is moved to the nearest feasible
spot on the ring around the person (first at the follow distance, turning away from the
ideal bearing, then closer in), so the goal is always reachable ground.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from attendant.types import Pose2D, Track, wrap_angle
from attendant.validation import require_non_negative, require_positive
from attendant.world.grid import OccupancyGrid


@dataclass(frozen=True)
class FollowConfig:
    """Parameters of the following behaviour.

    Attributes:
        distance_m: how far behind the target the destination lies (paper: 1.0 m).
        hold_radius_m: the robot holds while the target is within this distance of it (paper: 1.0 m).
        walking_away_mps: a target nearer than ``hold_radius_m`` whose velocity away from the
            robot is at least this does not start a hold (it did not step in; the robot caught up).
        release_margin_m: :class:`Follower` resumes only once the target is farther than
            ``hold_radius_m + release_margin_m`` (hysteresis against chattering at the boundary).
        stopped_release_m: while the target stands (slower than ``min_speed_mps``) the hold
            lasts until they are farther than this (m): a robot that stood aside from a stopped
            person's line (the safety layer's standing aside) is not drawn back onto it, behind
            them, where they would walk into it if they turned back.
        min_speed_mps: below this speed the velocity direction is unreliable: the last motion
            direction (or, without one, the body yaw) is used instead.
        direction_time_constant_s: time constant of the first-order smoothing of the motion
            direction in :class:`Follower` (0: no smoothing).
        clearance_m: the goal's minimum distance to the nearest obstacle when a map is given
            (the robot's footprint radius).
        search_step_deg: angular step when searching the ring around the person for a free goal.
        search_max_deg: the largest deviation from the ideal bearing searched (deg).
        min_distance_m: the closest ring to the person searched for a free goal (m).
        search_ring_step_m: spacing of the searched rings (m).
    """

    distance_m: float = 1.0
    hold_radius_m: float = 1.0
    walking_away_mps: float = 0.2
    release_margin_m: float = 0.1
    stopped_release_m: float = 1.6
    min_speed_mps: float = 0.2
    direction_time_constant_s: float = 0.4
    clearance_m: float = 0.25
    search_step_deg: float = 10.0
    search_max_deg: float = 120.0
    min_distance_m: float = 0.6
    search_ring_step_m: float = 0.1

    def __post_init__(self) -> None:
        require_positive(
            self,
            "distance_m",
            "hold_radius_m",
            "walking_away_mps",
            "min_speed_mps",
            "search_step_deg",
            "min_distance_m",
            "search_ring_step_m",
        )
        require_non_negative(self, "release_margin_m", "stopped_release_m", "direction_time_constant_s", "clearance_m")
        if not 0.0 <= self.search_max_deg <= 180.0:
            raise ValueError(f"search_max_deg must be in [0, 180], got {self.search_max_deg}")
        if self.min_distance_m > self.distance_m:
            raise ValueError(f"min_distance_m ({self.min_distance_m}) must not exceed distance_m ({self.distance_m})")


def motion_direction_rad(target: Track, cfg: FollowConfig, last_direction_rad: float | None = None) -> float:
    """The direction (rad) the target is taken to walk in.

    The velocity's direction at or above ``cfg.min_speed_mps``; below it the last motion
    direction if known, else the body yaw.
    """
    if target.speed_mps >= cfg.min_speed_mps and math.isfinite(target.speed_mps):
        return math.atan2(target.vy_mps, target.vx_mps)
    if last_direction_rad is not None:
        return last_direction_rad
    return target.yaw_rad


def _feasible(grid: OccupancyGrid, pts_xy_m: np.ndarray, clearance_m: float) -> np.ndarray:
    """Whether each point ``(N, 2)`` is on a free cell at least ``clearance_m`` from obstacles' edges."""
    return np.asarray(grid.is_free(pts_xy_m) & (grid.clearance_m(pts_xy_m) - 0.5 * grid.resolution_m >= clearance_m))


def goal_behind(
    target: Track,
    direction_rad: float,
    cfg: FollowConfig,
    grid: OccupancyGrid | None = None,
) -> Pose2D:
    """The destination ``cfg.distance_m`` behind the target along ``direction_rad``, facing it.

    With a ``grid``, the first feasible point (clearance at least ``cfg.clearance_m``) on rings
    around the target is taken instead, trying bearings in order of deviation from straight
    behind and then shorter rings; if none is free, the ideal point is returned unchanged
    (the planner then reports it as blocked).
    """
    behind = direction_rad + math.pi
    ideal = Pose2D(
        target.x_m + cfg.distance_m * math.cos(behind),
        target.y_m + cfg.distance_m * math.sin(behind),
        wrap_angle(direction_rad),
    )
    if grid is None or _feasible(grid, np.array([[ideal.x_m, ideal.y_m]]), cfg.clearance_m)[0]:
        return ideal
    steps = int(cfg.search_max_deg // cfg.search_step_deg)
    deviations = np.radians(cfg.search_step_deg) * np.array(
        [0] + [k * sign for k in range(1, steps + 1) for sign in (1, -1)], dtype=np.float64
    )
    n_rings = max(1, math.ceil((cfg.distance_m - cfg.min_distance_m) / cfg.search_ring_step_m) + 1)
    radii = np.linspace(cfg.distance_m, cfg.min_distance_m, n_rings)
    r, dev = np.meshgrid(radii, deviations, indexing="ij")  # (rings, bearings), ring-major
    bearing = behind + dev.ravel()
    pts = np.stack(
        [target.x_m + r.ravel() * np.cos(bearing), target.y_m + r.ravel() * np.sin(bearing)],
        axis=1,
    )
    ok = _feasible(grid, pts, cfg.clearance_m)
    if not ok.any():
        return ideal
    k = int(np.argmax(ok))
    x, y = float(pts[k, 0]), float(pts[k, 1])
    return Pose2D(x, y, math.atan2(target.y_m - y, target.x_m - x))


def _finite(target: Track, robot: Pose2D) -> bool:
    values = (target.x_m, target.y_m, target.vx_mps, target.vy_mps, target.yaw_rad, robot.x_m, robot.y_m)
    return all(math.isfinite(v) for v in values)


def steps_in(target: Track, robot: Pose2D, cfg: FollowConfig) -> bool:
    """Whether the target is within ``hold_radius_m`` of the robot and not walking away from it."""
    dx, dy = target.x_m - robot.x_m, target.y_m - robot.y_m
    distance = math.hypot(dx, dy)
    if distance >= cfg.hold_radius_m:
        return False
    if distance == 0.0:
        return True
    away_mps = (target.vx_mps * dx + target.vy_mps * dy) / distance
    return not away_mps >= cfg.walking_away_mps


def follow_goal(
    target: Track,
    robot: Pose2D,
    cfg: FollowConfig,
    grid: OccupancyGrid | None = None,
) -> Pose2D | None:
    """The follow destination for this instant, or None to hold (see :func:`steps_in`).

    Memoryless: no hysteresis and no smoothing (see :class:`Follower` for those). A track or
    robot pose with a non-finite value (a sensor fault) holds.
    """
    if not _finite(target, robot) or steps_in(target, robot, cfg):
        return None
    return goal_behind(target, motion_direction_rad(target, cfg), cfg, grid)


@dataclass(frozen=True)
class FollowerState:
    """What :class:`Follower` remembers between steps.

    Attributes:
        holding: whether the robot is holding because the target came within the hold radius.
        direction_rad: the smoothed motion direction of the target (None before it first moved).
        stamp_s: time of the last step (None before the first).
    """

    holding: bool = False
    direction_rad: float | None = None
    stamp_s: float | None = None


@dataclass(frozen=True)
class FollowStep:
    """One step's result: the new state and the goal (None = hold)."""

    state: FollowerState
    goal: Pose2D | None


class Follower:
    """Following with hold hysteresis and a smoothed motion direction; each step is pure."""

    def __init__(self, config: FollowConfig | None = None) -> None:
        self.config = config if config is not None else FollowConfig()

    def step(
        self,
        state: FollowerState,
        target: Track,
        robot: Pose2D,
        stamp_s: float,
        grid: OccupancyGrid | None = None,
    ) -> FollowStep:
        """Advance to ``stamp_s`` (s) with the latest target track and robot pose.

        Holding starts when the target steps within ``hold_radius_m`` (:func:`steps_in`) and
        ends once it is farther than ``hold_radius_m + release_margin_m`` (``stopped_release_m``
        while they stand, slower than ``min_speed_mps``). The motion direction is updated only
        while the target moves at ``min_speed_mps`` or faster, by first-order smoothing with
        time constant ``direction_time_constant_s`` (the first measurement is taken as is).
        A non-finite track or robot pose (a sensor fault) holds and keeps the direction.
        """
        cfg = self.config
        if not _finite(target, robot):
            return FollowStep(replace(state, holding=True, stamp_s=stamp_s), None)
        distance = math.hypot(target.x_m - robot.x_m, target.y_m - robot.y_m)
        if state.holding:
            standing = target.speed_mps < cfg.min_speed_mps
            release = max(cfg.hold_radius_m + cfg.release_margin_m, cfg.stopped_release_m if standing else 0.0)
            holding = distance <= release
        else:
            holding = steps_in(target, robot, cfg)

        direction = state.direction_rad
        if target.speed_mps >= cfg.min_speed_mps and math.isfinite(target.speed_mps):
            measured = math.atan2(target.vy_mps, target.vx_mps)
            if direction is None or state.stamp_s is None or cfg.direction_time_constant_s == 0.0:
                direction = measured
            else:
                dt = max(0.0, stamp_s - state.stamp_s)
                alpha = 1.0 - math.exp(-dt / cfg.direction_time_constant_s)
                direction = wrap_angle(direction + alpha * wrap_angle(measured - direction))
        new_state = FollowerState(holding, direction, stamp_s)
        if holding:
            return FollowStep(new_state, None)
        used = direction if direction is not None else target.yaw_rad
        return FollowStep(new_state, goal_behind(target, used, cfg, grid))
