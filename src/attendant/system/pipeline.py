"""The attendant: the paper's Fig. 7 system as one object, one call per sensor frame.

::

    scans, odometry --> sensor health --> localisation (MCL) --> robot pose (map)
                                 --> perception (legs, torso) --> tracking (UKF) + target lock
                                 --> recognition (features -> HCRF -> state machine)
                                 --> behaviour (action table: wait / follow / waiting position)
                                 --> navigation (arrival-time field + kinodynamic tree, controller)
                                 --> safety layer (separation from people, scan points, seats)
                                 --> command (vx, vy, wz)

Perception to behaviour run every ``decide_period_s`` (10 Hz); localisation, the controller
and the safety layer every frame. The components are given to the constructor;
:mod:`attendant.system.build` wires the defaults. No component sees ground truth. Safety: a
stale, missing or implausible sensor (:mod:`attendant.system.watchdog`), a lost target or a localisation fault command zero
velocity; a failed replan keeps the robot on its last clear plan (or stops it if there is
none); the controller stops for anything in the path the plan did not expect; and every
command passes :mod:`attendant.system.safety`. ``cycle`` never raises on sensor faults: a
bad frame is a stop, reported in the output.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.spatial import cKDTree

from attendant.behaviour.actions import ActionKind, ActionSelector, AttendMemory, Scene
from attendant.behaviour.waiting_position import WaitingPosition
from attendant.io.ros2.stack import StackOutput
from attendant.navigation.collision import PredictedPerson
from attendant.navigation.controller import TrajectoryController
from attendant.navigation.errors import NavigationError, PlanningError
from attendant.navigation.localization import MonteCarloLocalizer
from attendant.navigation.planner import KinodynamicPlanner
from attendant.navigation.pursuit import pursuit_trajectory, segment_clear
from attendant.navigation.trajectory import Trajectory
from attendant.perception.detector import PeopleDetector
from attendant.recognition.state_machine import StateMachine
from attendant.system.config import AttendantConfig
from attendant.system.rising import RiseMonitor, waist_points
from attendant.system.safety import SeatedTimer, limit_closing_speed, limit_speed_to_points, retreat_velocity
from attendant.system.scan_points import far_from, scan_points_map
from attendant.system.watchdog import Reaction, SensorHealth
from attendant.system.yielding import Yield, stand_aside, yield_velocity
from attendant.tracking.lock import TargetLock
from attendant.tracking.tracker import PeopleTracker
from attendant.types import (
    Detection,
    FloatArray,
    HumanState,
    LaserScan,
    LockState,
    Odometry,
    Pose2D,
    Track,
    Twist2D,
    wrap_angle,
)
from attendant.world.furniture import Seat
from attendant.world.grid import OccupancyGrid

STOP = Twist2D(0.0, 0.0, 0.0)


@dataclass(frozen=True, eq=False)
class CycleReport:
    """Everything one cycle decided, for the robot and for the record.

    Attributes:
        stamp_s: the frame's time (s).
        cmd: the command sent to the base (base frame).
        robot_pose: the localiser's estimate (map frame), None before the first estimate.
        tracks: confirmed tracks (map frame).
        target: the target's track (or the lock's extrapolation), None when unknown.
        lock: the lock state.
        state: the target's recognised state.
        action: what the behaviour chose.
        goal: where the robot is heading (map frame), None when holding.
        trajectory: the plan being followed (its own clock), None when holding.
        waiting: the last waiting-position result while the target sits.
        stopped_by: why the robot was stopped this cycle ("" when it was not).
        note: the behaviour's reason.
    """

    stamp_s: float
    cmd: Twist2D
    robot_pose: Pose2D | None
    tracks: tuple[Track, ...]
    target: Track | None
    lock: LockState
    state: HumanState
    action: ActionKind
    goal: Pose2D | None
    trajectory: Trajectory | None
    waiting: WaitingPosition | None
    stopped_by: str
    note: str

    def to_stack_output(self) -> StackOutput:
        """The part a ROS 2 node publishes."""
        return StackOutput(
            cmd=self.cmd,
            tracks=self.tracks,
            target_state=self.state,
            goal=self.goal,
            frame_id="map",
            robot_pose=self.robot_pose,
        )


@dataclass(frozen=True, eq=False)
class _Decided:
    """The outcome of the last perception-to-behaviour pass."""

    stamp_s: float
    tracks: tuple[Track, ...]
    target: Track | None
    lock: LockState
    action: ActionKind
    goal: Pose2D | None
    reason: str


@dataclass(frozen=True)
class _Frame:
    """What the motion stages of one cycle work from: time, pose, odometry, the decided people, the scans."""

    stamp_s: float
    dt_s: float
    pose: Pose2D
    odometry: Odometry
    target: Track
    people: list[PredictedPerson]
    tracks: tuple[Track, ...]
    scans: Sequence[LaserScan]


def seat_obstacle_mask(grid: OccupancyGrid, seats: Sequence[Seat]) -> np.ndarray:
    """Cells ``(H, W)`` covered by the seats' footprints."""
    mask = np.zeros(grid.data.shape, dtype=bool)
    if not seats:
        return mask
    iy, ix = np.nonzero(np.ones_like(mask))
    centres = grid.cell_to_world(np.stack([ix, iy], axis=1))
    for seat in seats:
        mask.reshape(-1)[seat.contains(centres)] = True
    return mask


class Attendant:
    """The closed loop minus the robot (a :class:`~attendant.io.ros2.stack.Stack`).

    Args:
        grid: the map (map frame), seats not drawn in.
        seats: the registered chairs and benches.
        config: parameters.
        detector, tracker, lock, state_machine, selector, localizer, planner, controller:
            the components. ``state_machine`` may be None when ``config.adaptive`` is False.
        rng: randomness of the planner.
    """

    def __init__(
        self,
        grid: OccupancyGrid,
        seats: Sequence[Seat],
        config: AttendantConfig,
        detector: PeopleDetector,
        tracker: PeopleTracker,
        lock: TargetLock,
        state_machine: StateMachine | None,
        selector: ActionSelector,
        localizer: MonteCarloLocalizer | None,
        planner: KinodynamicPlanner,
        controller: TrajectoryController,
        rng: np.random.Generator,
        initial_pose: Pose2D | None = None,
    ) -> None:
        if config.adaptive and state_machine is None:
            raise ValueError("the adaptive attendant needs a state machine")
        if localizer is None and initial_pose is None:
            raise ValueError("without a localiser the initial pose must be given")
        self.grid = grid
        self.seats = tuple(seats)
        self.config = config
        self.detector = detector
        self.tracker = tracker
        self.lock = lock
        self.state_machine = state_machine
        self.selector = selector
        self.localizer = localizer
        self.planner = planner
        self.controller = controller
        self.rng = rng
        self.nav_grid = grid.with_occupied(seat_obstacle_mask(grid, self.seats))
        iy, ix = np.nonzero(self.nav_grid.blocked)
        self._blocked_xy = self.nav_grid.cell_to_world(np.stack([ix, iy], axis=1)).reshape(-1, 2)
        self._blocked_tree = cKDTree(self._blocked_xy) if self._blocked_xy.shape[0] else None
        self._memory = AttendMemory()
        self._pose: Pose2D | None = initial_pose
        self._odom0: Pose2D | None = None
        self._pose0 = initial_pose
        self._trajectory: Trajectory | None = None
        self._plan_stamp_s = -math.inf
        self._plan_goal: Pose2D | None = None
        self._last_stamp_s = -math.inf
        self._state = HumanState.INITIAL
        self._last_cmd = STOP
        self._odom_velocity = np.zeros(2)  # low-passed odometry velocity, odom frame (m/s)
        self._decided: _Decided | None = None
        self._plan_error = ""
        self._plan_retry_s = -math.inf
        self._frame_points: FloatArray = np.zeros((0, 2))
        self._away_memo: dict[bytes, FloatArray] = {}
        self._seated = SeatedTimer(config.separation)
        self._arrived_at: Pose2D | None = None
        self.health = SensorHealth(config.watchdog)
        self._rise = RiseMonitor(config.rising)
        self._rose_at_s = -math.inf
        self._settled = False  # the target counts as seated for the separation rule
        self._walked_dir: FloatArray | None = None
        self._stopped_since_s: float | None = (
            None  # when the target last stopped  # the target's last walking direction (unit, map frame)
        )
        self._yield_sides: dict[
            int, tuple[float, float, float]
        ] = {}  # track -> (direction stepped off their path, when)

    @property
    def state(self) -> HumanState:
        """The target's recognised state."""
        return self._state

    def step(self, scans: Sequence[LaserScan], odometry: Odometry, stamp_s: float) -> StackOutput:
        """The :class:`~attendant.io.ros2.stack.Stack` call: one frame in, the command out."""
        return self.cycle(scans, odometry, stamp_s).to_stack_output()

    def cycle(self, scans: Sequence[LaserScan], odometry: Odometry | None, stamp_s: float) -> CycleReport:
        """Run one frame (see the module docstring).

        Perception, tracking, recognition and behaviour run every ``decide_period_s``;
        localisation, the safety checks and the controller run every frame.
        """
        verdict = self.health.check(scans, odometry, stamp_s)
        if not verdict.ok or odometry is None:
            return self._stopped(stamp_s, verdict.reason or "no odometry")
        report = self._cycle(scans, odometry, stamp_s)
        if verdict.reaction is Reaction.SLOW:
            report = _slowed(report, self.config.watchdog.slow_speed_mps, verdict.reason)
            self._last_cmd = report.cmd
        return report

    def _cycle(self, scans: Sequence[LaserScan], odometry: Odometry, stamp_s: float) -> CycleReport:
        """One frame whose inputs passed the sensor-health monitor."""
        dt_s = stamp_s - self._last_stamp_s if math.isfinite(self._last_stamp_s) else 0.025
        self._last_stamp_s = stamp_s
        self._filter_velocity(odometry, dt_s)
        pose = self._localize(odometry, scans)
        if pose is None:
            return self._stopped(stamp_s, "localisation failed")
        self._frame_points = self._points_in_map(pose, scans)
        self._away_memo.clear()
        if self._decided is None or stamp_s - self._decided.stamp_s >= self.config.decide_period_s - 1e-9:
            self._decided = self._decide(stamp_s, pose, scans)
        d = self._decided
        self._watch_rise(stamp_s, pose, scans, d.target)
        if d.lock is LockState.LOST or d.target is None:
            self._trajectory = None
            self._last_cmd = STOP
            return self._report(stamp_s, STOP, pose, d.tracks, d.target, d.lock, d.action, None, "target lost")
        frame = _Frame(stamp_s, dt_s, pose, odometry, d.target, self._planning_people(pose, d.tracks), d.tracks, scans)
        if d.action is ActionKind.FOLLOW and self._coming_back(pose, d.target):
            # the target turned back towards the robot: "behind them" is now past them; let
            # them pass (the safety layer steps aside), then follow again
            self._trajectory = None
            self._plan_goal = None
            cmd, stopped_by = self._guard(STOP, "letting the target pass", frame)
            return self._report(stamp_s, cmd, pose, d.tracks, d.target, d.lock, ActionKind.HOLD, None, stopped_by)
        pursued = self._pursue(frame, d.stamp_s, d.goal) if d.action is ActionKind.FOLLOW else None
        if pursued is not None:
            cmd, stopped_by = pursued
        elif d.action is not ActionKind.FOLLOW and self._arrived(pose, odometry.twist, d.goal):
            self._trajectory = None
            self._plan_goal = None
            cmd, stopped_by = self._guard(STOP, "", frame)
        else:
            goal = self._lead(d.goal, d.target) if d.action is ActionKind.FOLLOW else d.goal
            cmd, stopped_by = self._navigate(frame, goal)
        return CycleReport(
            stamp_s,
            cmd,
            pose,
            d.tracks,
            d.target,
            d.lock,
            self._state,
            d.action,
            d.goal,
            self._trajectory,
            self._memory.waiting,
            stopped_by,
            d.reason,
        )

    def _decide(self, stamp_s: float, pose: Pose2D, scans: Sequence[LaserScan]) -> _Decided:
        """Perception, tracking, target lock, recognition and the behaviour's decision."""
        detections = self._people(scans)
        tracks = tuple(self.tracker.update(detections, stamp_s, pose))
        lock_state = self.lock.update(tracks, stamp_s, pose)
        target = self.lock.target()
        self._state = self._recognise(stamp_s, target, lock_state)
        others = tuple(
            Pose2D(t.x_m, t.y_m, t.yaw_rad) for t in tracks if t.track_id != self.lock.target_id and not t.coasting
        )
        scene = Scene(stamp_s, self._state, target, pose, self.grid, self.seats, others)
        decision = self.selector.decide(scene, self._memory)
        self._memory = decision.memory
        return _Decided(stamp_s, tracks, target, lock_state, decision.action, decision.goal, decision.reason)

    def _stopped(self, stamp_s: float, reason: str) -> CycleReport:
        self._trajectory = None
        self._last_cmd = STOP
        return self._report(
            stamp_s, STOP, self._pose, (), self.lock.target(), self.lock.state, ActionKind.HOLD, None, reason
        )

    def _report(
        self,
        stamp_s: float,
        cmd: Twist2D,
        pose: Pose2D | None,
        tracks: tuple[Track, ...],
        target: Track | None,
        lock: LockState,
        action: ActionKind,
        goal: Pose2D | None,
        stopped_by: str,
    ) -> CycleReport:
        return CycleReport(
            stamp_s,
            cmd,
            pose,
            tracks,
            target,
            lock,
            self._state,
            action,
            goal,
            None,
            self._memory.waiting,
            stopped_by,
            stopped_by,
        )

    def _localize(self, odometry: Odometry, scans: Sequence[LaserScan]) -> Pose2D | None:
        if self.localizer is None:
            assert self._pose0 is not None
            if self._odom0 is None:
                self._odom0 = odometry.pose
            self._pose = self._pose0.compose(self._odom0.inverse().compose(odometry.pose))
            return self._pose
        try:
            estimate = self.localizer.update(odometry, scans)
        except NavigationError:
            return None
        self._pose = estimate.pose
        return self._pose

    def _people(self, scans: Sequence[LaserScan]) -> list[Detection]:
        detections = self.detector.detect(scans)
        if not self.seats or self._pose is None:
            return detections
        pose = self._pose
        kept: list[Detection] = []
        margin = self.config.seat_margin_m
        for d in detections:
            xy = pose.transform_points(np.array([[d.x_m, d.y_m]]))
            if any(_inside_grown(seat, xy, margin) for seat in self.seats):
                continue
            kept.append(d)
        return kept

    def _recognise(self, stamp_s: float, target: Track | None, lock: LockState) -> HumanState:
        if not self.config.adaptive:
            if self._state is HumanState.INITIAL and lock is LockState.LOCKED:
                return HumanState.WALKING
            return self._state
        assert self.state_machine is not None
        seen = target if lock is LockState.LOCKED else None
        return self.state_machine.update(stamp_s, seen, self.seats)

    def _navigate(self, frame: _Frame, goal: Pose2D | None) -> tuple[Twist2D, str]:
        """The planner's way to ``goal``: replan when due, follow the plan, pass the safety layer."""
        cfg = self.config
        stamp_s, pose, people, target = frame.stamp_s, frame.pose, frame.people, frame.target
        if goal is None:
            self._trajectory = None
            self._plan_goal = None
            self.planner.reset()
            return self._guard(STOP, "", frame)
        goal = self._reachable_goal(goal, people)
        velocity = self._reference_velocity(frame.odometry)
        moved = self._plan_goal is None or self._plan_goal.distance_to(goal) > cfg.goal_change_m
        due = stamp_s - max(self._plan_stamp_s, self._plan_retry_s) >= cfg.replan_period_s
        if moved or due:
            try:
                self._trajectory = self.planner.plan(pose, velocity, goal, self.nav_grid, people, self.rng)
            except PlanningError as exc:
                # Keep to the last plan, if any: it was collision-free and ends at rest, so it is
                # a controlled stop along a known-clear path (zero velocity at once could coast
                # the robot into a wall). Try again after replan_period_s or once the goal moves.
                self._plan_goal = goal
                self._plan_error = f"planning failed: {exc}"
                if self._trajectory is None:
                    self._plan_stamp_s = stamp_s
                    return self._guard(STOP, self._plan_error, frame)
                self._plan_retry_s = stamp_s
            else:
                self._plan_stamp_s = stamp_s
                self._plan_goal = goal
                self._plan_error = ""
        if self._trajectory is None:
            return self._guard(STOP, self._plan_error, frame)
        points = self._scan_points_map(frame.tracks)
        heading = math.atan2(target.y_m - pose.y_m, target.x_m - pose.x_m)
        t_now = stamp_s - self._plan_stamp_s
        out = self.controller.command(
            self._trajectory, t_now, pose, velocity, max(frame.dt_s, 1e-3), points, people, wrap_angle(heading)
        )
        return self._guard(out.twist, out.reason if out.blocked else "", frame)

    def _arrived(self, pose: Pose2D, measured: Twist2D, goal: Pose2D | None) -> bool:
        """Whether the robot has reached ``goal`` and should stand still (a stateful goal check).

        Reached: within ``arrive_radius_m`` and slower than ``arrive_speed_mps``. It then stays
        reached, without replanning (which would make it hunt around the goal by centimetres,
        chasing pose noise), until it is pushed farther than ``arrive_release_m`` from the
        goal or the goal moves by more than ``goal_change_m``.
        """
        cfg = self.config
        if goal is None:
            self._arrived_at = None
            return False
        distance = math.hypot(goal.x_m - pose.x_m, goal.y_m - pose.y_m)
        if self._arrived_at is not None:
            if self._arrived_at.distance_to(goal) <= cfg.goal_change_m and distance <= cfg.arrive_release_m:
                return True
            self._arrived_at = None
        slow = math.hypot(measured.vx_mps, measured.vy_mps) < cfg.arrive_speed_mps
        if distance <= cfg.arrive_radius_m and slow:
            self._arrived_at = goal
            return True
        return False

    def _planning_people(self, pose: Pose2D, tracks: tuple[Track, ...]) -> list[PredictedPerson]:
        """Every track as a disc moving at constant velocity, for the planner and the stop check."""
        cfg, pc = self.config, self.planner.cfg
        people = []
        for t in tracks:
            radius = cfg.target_radius_m if t.track_id == self.lock.target_id else cfg.person_radius_m
            # a person already closer than the planner's gap shrinks to "no closer than now",
            # so that the robot can plan its way out instead of freezing
            now = math.hypot(t.x_m - pose.x_m, t.y_m - pose.y_m) - pc.robot_radius_m - pc.person_margin_m - 0.02
            people.append(_predicted(t, max(0.0, min(radius, now))))
        return people

    def _pursue(self, frame: _Frame, decided_s: float, goal: Pose2D | None) -> tuple[Twist2D, str] | None:
        """The follow command by pursuit of the moving follow goal, or None when the planner is needed.

        Used when the target is measured (not coasting), the follow goal is within
        ``pursuit.range_m``, the straight way to it keeps ``pursuit.clearance_m`` from the map,
        and the controller's stop check finds the next second of the pursuit clear; otherwise (a wall or a person between, or far away) the
        planner finds the way. The goal, decided at ``decided_s``, is carried forward at the
        target's velocity to now. See :mod:`attendant.navigation.pursuit`.
        """
        pcfg = self.config.pursuit
        stamp_s, pose, people, target = frame.stamp_s, frame.pose, frame.people, frame.target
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
        points = self._scan_points_map(frame.tracks)
        heading = math.atan2(target.y_m - pose.y_m, target.x_m - pose.x_m)
        velocity = self._reference_velocity(frame.odometry)
        out = self.controller.command(reference, 0.0, pose, velocity, max(frame.dt_s, 1e-3), points, people, heading)
        if out.blocked:  # the controller's stop check found the next second of the pursuit blocked
            return None
        self._trajectory = reference
        self._plan_stamp_s = stamp_s
        self._plan_goal = None  # back to the planner: plan at once
        self.planner.reset()
        return self._guard(out.twist, "", frame)

    def _guard(self, cmd: Twist2D, reason: str, frame: _Frame) -> tuple[Twist2D, str]:
        """The safety layer every command passes through (see :mod:`attendant.system.safety`).

        In order: back off from people who come too close, limit the speed towards each
        person so the robot can stop short of them, and limit it towards every scan point so
        it can stop short of walls and furniture.
        """
        sep = self.config.separation
        pose, target = frame.pose, frame.target
        nearby = [t for t in frame.tracks if t.track_id != target.track_id] + [target]
        settled = self._seated.update(self._last_stamp_s, target.speed_mps, self._state is HumanState.SITTING)
        self._settled = settled
        seated = frozenset({target.track_id}) if settled else frozenset()
        c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
        escape = self._yield(pose, nearby, seated)
        if not escape.active and not seated:
            escape = self._aside(pose, target)
        if escape.active:
            # someone walks into the robot's place: step aside (or stop if there is no way out)
            cmd = Twist2D(c * escape.vx_mps + s * escape.vy_mps, -s * escape.vx_mps + c * escape.vy_mps, cmd.wz_radps)
            reason = escape.reason
        else:
            rx, ry = retreat_velocity(pose, nearby, sep, seated)
            if self._last_stamp_s - self._rose_at_s <= self.config.rising.make_room_s:
                # the target is rising: make room at once, back to the hold distance
                qx, qy = retreat_velocity(pose, [target], dataclasses.replace(sep, min_separation_m=sep.hold_m))
                rx, ry = (qx, qy) if math.hypot(qx, qy) > math.hypot(rx, ry) else (rx, ry)
            if rx or ry:
                cmd = Twist2D(c * rx + s * ry, -s * rx + c * ry, cmd.wz_radps)
                reason = "backing off from a person"
        hold = frozenset() if self._state is HumanState.SITTING else frozenset({target.track_id})
        twist, slowed = limit_closing_speed(cmd, pose, nearby, sep, seated, hold)
        if frame.scans:
            # whatever the plan, the tracking error or the retreat: never into a wall or a chair
            # (registered seats count too: a seat board between the two scan heights is invisible);
            # the legs of people seen walking are left to the separation rule above, which knows
            # that a walker moves on; a standing or seated person's legs, knees and body, and
            # whatever is where an unseen (coasting) track is only guessed to be, stay obstacles
            walking = [t for t in nearby if t.speed_mps >= sep.still_speed_mps and not t.coasting]
            people_xy = np.array([[t.x_m, t.y_m] for t in walking]).reshape(-1, 2)
            near = np.vstack([self._points_away_from(people_xy), self._blocked_cells_near(pose)])
            twist, walled = limit_speed_to_points(
                twist, pose, near, self.planner.cfg.robot_radius_m + sep.obstacle_gap_m, sep.robot_brake_mps2
            )
            if walled and not reason:
                reason = "slowed for an obstacle"
        self._last_cmd = twist
        if not reason and slowed:
            reason = "slowed for a person"
        return twist, reason

    def _watch_rise(self, stamp_s: float, pose: Pose2D, scans: Sequence[LaserScan], target: Track | None) -> None:
        """While the target counts as seated, watch their torso for rising (:mod:`attendant.system.rising`).

        A rise moves the state machine to STANDING at once (logged with the torso's shift),
        and for ``rising.make_room_s`` the robot keeps the hold distance from them.
        """
        sm, cfg = self.state_machine, self.config.rising
        seat = next((x for x in self.seats if sm is not None and x.seat_id == sm.seat_id), None)
        if sm is None or target is None or seat is None or not self._settled or sm.state is not HumanState.SITTING:
            self._rise.reset()
            return
        points = waist_points(scans, pose, cfg.waist_min_height_m)
        legs, robot = np.array([target.x_m, target.y_m]), np.array([pose.x_m, pose.y_m])
        shift = self._rise.update(stamp_s, legs, seat.pose.yaw_rad, points, robot)
        if shift is not None and shift >= cfg.shift_m:
            self._state = sm.rise(stamp_s, shift)
            self._rose_at_s = stamp_s
            self._settled = False
            self._rise.reset()

    def _coming_back(self, pose: Pose2D, target: Track) -> bool:
        """Whether the target walks towards the robot (at ``yielding.walking_mps`` or faster) from
        within ``yielding.near_m + follow distance``: following would lead the robot through them."""
        dx, dy = pose.x_m - target.x_m, pose.y_m - target.y_m
        d = math.hypot(dx, dy)
        reach = self.config.yielding.near_m + self.config.follow.distance_m
        if not math.isfinite(d) or d < 1e-6 or d > reach:
            return False
        towards = (target.vx_mps * dx + target.vy_mps * dy) / d
        return math.isfinite(towards) and towards >= self.config.yielding.walking_mps

    def _yield(self, pose: Pose2D, people: Sequence[Track], seated: frozenset[int]) -> Yield:
        """The escape from a person walking into the robot's place (:mod:`attendant.system.yielding`).

        Every track counts (one coasting through a stride's occlusion too), a target recognised
        as sitting does not (one lowering onto a seat is not walking at the robot; a rise is
        seen by :mod:`attendant.system.rising`).
        """
        sitting = self._state is HumanState.SITTING and self.lock.target_id is not None
        seen = [t for t in people if t.track_id not in seated and not (sitting and t.track_id == self.lock.target_id)]
        xy = np.array([[t.x_m, t.y_m] for t in seen]).reshape(-1, 2)
        v = np.array([[t.vx_mps, t.vy_mps] for t in seen]).reshape(-1, 2)
        now = self._last_stamp_s
        memory = self.config.yielding.side_memory_s
        self._yield_sides = {k: m for k, m in self._yield_sides.items() if now - m[2] <= memory}
        none = (0.0, 0.0, now)
        preferred = np.array([self._yield_sides.get(t.track_id, none)[:2] for t in seen]).reshape(-1, 2)
        robot = np.array([pose.x_m, pose.y_m])
        escape = yield_velocity(robot, xy, v, self.nav_grid.clearance_m, self.config.yielding, preferred)
        if escape.active and (escape.away_x or escape.away_y):
            self._yield_sides[seen[escape.person].track_id] = (escape.away_x, escape.away_y, now)
        return escape

    def _aside(self, pose: Pose2D, target: Track) -> Yield:
        """Stand off a stopped target's line of walking (:func:`~attendant.system.yielding.stand_aside`)."""
        speed, cfg = target.speed_mps, self.config.yielding
        if not math.isfinite(speed):
            return Yield()
        if speed >= cfg.walking_mps:
            self._walked_dir = np.array([target.vx_mps, target.vy_mps]) / speed
        if speed >= cfg.stopped_mps:
            self._stopped_since_s = None
            return Yield()
        if self._stopped_since_s is None:
            self._stopped_since_s = self._last_stamp_s
        stopped_for = self._last_stamp_s - self._stopped_since_s
        if not cfg.aside_after_s <= stopped_for <= cfg.aside_window_s:
            return Yield()
        if self._walked_dir is None or self._state is HumanState.SITTING or self._near_seat(target, cfg.aside_seat_m):
            return Yield()  # a person stopping at a seat is about to sit, not to turn back
        robot, at = np.array([pose.x_m, pose.y_m]), np.array([target.x_m, target.y_m])
        aside = stand_aside(robot, at, self._walked_dir, self.nav_grid.clearance_m, self.config.yielding)
        rel = robot - at
        lateral = float(self._walked_dir[0] * rel[1] - self._walked_dir[1] * rel[0])
        if aside.active or abs(lateral) > 0.05:
            # the side of the target's line the robot stands on: the side to step to if they walk back
            side = np.array([-self._walked_dir[1], self._walked_dir[0]]) * (1.0 if lateral >= 0.0 else -1.0)
            self._yield_sides[target.track_id] = (float(side[0]), float(side[1]), self._last_stamp_s)
        return aside

    def _near_seat(self, person: Track, distance_m: float) -> bool:
        """Whether ``person`` is within ``distance_m`` of a registered seat's front-centre."""
        return any(seat.distance_to(person.x_m, person.y_m) <= distance_m for seat in self.seats)

    def _lead(self, goal: Pose2D | None, target: Track | None) -> Pose2D | None:
        """The follow goal moved ahead along the target's velocity by its braking distance.

        The planner plans to rest at its goal; a walking target's follow goal moves on at the
        target's speed ``v``, so a plan to rest exactly there would always be braking and fall
        behind. Planning to a point ``v^2 / (2 a)`` further on (``a``: the planner's braking
        deceleration, capped at ``follow_lead_max_m``) keeps the robot at the target's pace
        1.0 m behind; when the target stops, ``v`` is 0 and the goal is the follow goal itself.
        """
        if goal is None or target is None:
            return goal
        speed = target.speed_mps
        if not math.isfinite(speed) or speed < 0.2:
            return goal
        lead = min(speed**2 / (2.0 * self.planner.cfg.brake_mps2), self.config.follow_lead_max_m)
        ux, uy = target.vx_mps / speed, target.vy_mps / speed
        moved = Pose2D(goal.x_m + lead * ux, goal.y_m + lead * uy, goal.yaw_rad)
        free = self.nav_grid.clearance_m(np.array([[moved.x_m, moved.y_m]]))[0]
        return moved if free >= self.planner.cfg.robot_radius_m + self.planner.cfg.map_margin_m else goal

    def _blocked_cells_near(self, pose: Pose2D) -> FloatArray:
        """Centres ``(K, 2)`` of the map's and the seats' blocked cells within ``obstacle_window_m`` of the robot (in x and y)."""
        if self._blocked_tree is None:
            return np.zeros((0, 2))
        r = self.config.separation.obstacle_window_m
        idx = self._blocked_tree.query_ball_point([pose.x_m, pose.y_m], r, p=np.inf)
        return self._blocked_xy[np.asarray(idx, dtype=np.int64)] if idx else np.zeros((0, 2))

    def _points_in_map(self, pose: Pose2D, scans: Sequence[LaserScan]) -> FloatArray:
        """This frame's scan end points ``(M, 2)`` in the map frame: ``safety_beams_per_scan`` per scan, up to ``safety_range_m``."""
        return scan_points_map(scans, pose, self.config.safety_beams_per_scan, self.config.safety_range_m)

    def _reachable_goal(self, goal: Pose2D, people: Sequence[PredictedPerson]) -> Pose2D:
        """``goal``, or the nearest point to it that the planner can stop at now.

        A follow goal can fall where the robot may not stand: beside a bystander, or too close
        to a wall. Rings of candidates (``goal_search_step_m`` apart, up to
        ``goal_search_radius_m``) are searched for the nearest point with the planner's map
        clearance and clear of every person's disc; the goal itself when none is found (the
        planner then reports the failure and the robot holds).
        """
        pc = self.planner.cfg
        clearance = pc.robot_radius_m + pc.map_margin_m
        pos = np.array([[p.x_m, p.y_m] for p in people]).reshape(-1, 2)
        rad = np.array([p.radius_m for p in people]) + pc.robot_radius_m + pc.person_margin_m
        step, limit = self.config.goal_search_step_m, self.config.goal_search_radius_m
        radii = np.arange(0.0, limit + 1e-9, step)
        angles = np.linspace(0.0, 2.0 * math.pi, 24, endpoint=False)
        dx = np.concatenate([[0.0], (radii[1:, None] * np.cos(angles)[None, :]).ravel()])
        dy = np.concatenate([[0.0], (radii[1:, None] * np.sin(angles)[None, :]).ravel()])
        pts = np.stack([goal.x_m + dx, goal.y_m + dy], axis=1)
        ok = self.nav_grid.clearance_m(pts) >= clearance
        if pos.shape[0]:
            d = np.hypot(pts[:, None, 0] - pos[None, :, 0], pts[:, None, 1] - pos[None, :, 1])
            ok &= np.all(d >= rad[None, :], axis=1)
        if not ok.any():
            return goal
        i = int(np.argmax(ok))  # candidates are ordered by distance from the goal
        return goal if i == 0 else Pose2D(float(pts[i, 0]), float(pts[i, 1]), goal.yaw_rad)

    def _filter_velocity(self, odometry: Odometry, dt_s: float) -> None:
        """Low-pass odometry's velocity (in the odom frame, time constant ``velocity_filter_s``).

        Odometry's velocity is a pose difference over one 25 ms step: its noise (about
        0.2 m/s in the simulator's default odometry) would otherwise switch the reference
        between the last command and noise, and the acceleration limit would follow the noise.
        """
        tw = odometry.twist
        if not (math.isfinite(tw.vx_mps) and math.isfinite(tw.vy_mps) and math.isfinite(odometry.pose.yaw_rad)):
            return
        c, s = math.cos(odometry.pose.yaw_rad), math.sin(odometry.pose.yaw_rad)
        measured = np.array([c * tw.vx_mps - s * tw.vy_mps, s * tw.vx_mps + c * tw.vy_mps])
        tau = self.config.velocity_filter_s
        alpha = 1.0 if tau <= 0.0 else 1.0 - math.exp(-max(dt_s, 0.0) / tau)
        self._odom_velocity = self._odom_velocity + alpha * (measured - self._odom_velocity)

    def _reference_velocity(self, odometry: Odometry) -> Twist2D:
        """The base velocity plans and commands start from (base frame).

        The last command, which the base tracks within its acceleration limit, is steadier
        than odometry's noisy velocity; when it and odometry's low-passed velocity disagree
        by more than ``velocity_mismatch_mps`` (after a stop the base is still braking, or
        it was pushed) the low-passed measured velocity is used.
        """
        cy, sy = math.cos(odometry.pose.yaw_rad), math.sin(odometry.pose.yaw_rad)
        vx, vy = float(self._odom_velocity[0]), float(self._odom_velocity[1])
        measured = Twist2D(cy * vx + sy * vy, -sy * vx + cy * vy, odometry.twist.wz_radps)
        c = self._last_cmd
        gap = math.hypot(c.vx_mps - measured.vx_mps, c.vy_mps - measured.vy_mps)
        return c if gap <= self.config.velocity_mismatch_mps else measured

    def _scan_points_map(self, tracks: Sequence[Track]) -> FloatArray:
        """Scan end points ``(M, 2)`` in the map frame for the controller's stop check.

        Points within ``person_points_radius_m`` of a person tracked in this scan are left
        out: people are checked as moving discs with their predicted motion (a walking
        target's trailing leg is not an obstacle standing on the path). Everything else the
        scanners see stays in, also where a coasting (unseen) track is only guessed to be.
        """
        seen = [t for t in tracks if not t.coasting]
        return self._points_away_from(np.array([[t.x_m, t.y_m] for t in seen]).reshape(-1, 2))

    def _points_away_from(self, people_xy_m: FloatArray) -> FloatArray:
        """This frame's scan points ``(M, 2)`` farther than ``person_points_radius_m`` from every position ``(P, 2)``.

        Memoised within the frame (the stop check and the safety layer often ask for the same people).
        """
        pts = self._frame_points
        if not (people_xy_m.shape[0] and pts.size):
            return pts
        key = people_xy_m.tobytes()
        kept = self._away_memo.get(key)
        if kept is None:
            kept = pts[far_from(pts, np.ascontiguousarray(people_xy_m), self.config.person_points_radius_m)]
            self._away_memo[key] = kept
        return kept


def _slowed(report: CycleReport, max_speed_mps: float, reason: str) -> CycleReport:
    """``report`` with its command's speed capped at ``max_speed_mps`` (a degraded sensor)."""
    cmd = report.cmd
    speed = math.hypot(cmd.vx_mps, cmd.vy_mps)
    if speed <= max_speed_mps:
        return report
    k = max_speed_mps / speed
    slowed = Twist2D(cmd.vx_mps * k, cmd.vy_mps * k, cmd.wz_radps)
    return dataclasses.replace(report, cmd=slowed, stopped_by=report.stopped_by or reason)


def _inside_grown(seat: Seat, xy: FloatArray, margin_m: float) -> bool:
    local = seat.pose.inverse().transform_points(xy)
    return bool(abs(local[0, 0]) <= seat.depth_m / 2 + margin_m and abs(local[0, 1]) <= seat.width_m / 2 + margin_m)


def _predicted(track: Track, radius_m: float) -> PredictedPerson:
    vx = track.vx_mps if math.isfinite(track.vx_mps) else 0.0
    vy = track.vy_mps if math.isfinite(track.vy_mps) else 0.0
    return PredictedPerson(track.x_m, track.y_m, vx, vy, radius_m)
