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
and the safety layer every frame. The stages are given to the constructor as the interfaces
of :mod:`attendant.system.interfaces`; :mod:`attendant.system.build` wires the defaults. No
stage sees ground truth. Safety: a stale, missing or implausible sensor
(:mod:`attendant.safety.watchdog`), a lost target or a localisation fault command zero
velocity; a failed replan keeps the robot on its last clear plan (or stops it if there is
none); the controller stops for anything in the path the plan did not expect; and every
command passes the safety filter (:mod:`attendant.safety.layer`). ``cycle`` never raises on
sensor faults: a bad frame is a stop, reported in the output.

Each cycle's report carries the wall time of every stage that ran (``stage_s``, s, and
``stage_calls``), under these names: ``"health"``, ``"localisation"``, ``"scan_points"``,
``"perception"`` (detection and dropping the seats' legs), ``"tracking"`` (tracker and
lock), ``"recognition"``, ``"behaviour"``, ``"rising"``, ``"planning"``, ``"control"`` and
``"safety"``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from attendant.behaviour.actions import ActionKind, AttendMemory, Scene
from attendant.navigation.errors import NavigationError
from attendant.safety.layer import SafetyScene
from attendant.safety.scan_points import ScanPoints, scan_points_map
from attendant.safety.watchdog import Reaction, SensorHealth
from attendant.system.config import AttendantConfig
from attendant.system.goals import Arrival, coming_back, lead_goal, staging_goal, within
from attendant.system.interfaces import (
    Behaviour,
    Controller,
    Detector,
    Localiser,
    Planner,
    Recogniser,
    RiseWatcher,
    SafetyFilter,
    Tracked,
    Tracker,
)
from attendant.system.motion import STOP, Motion, MotionFrame, planning_people
from attendant.system.odometry import VelocityFilter
from attendant.system.output import StackOutput
from attendant.system.report import CycleReport, capped
from attendant.system.seats import drop_seat_legs
from attendant.system.timing import StageClock
from attendant.system.unseen import UnseenWatch, look_rate
from attendant.types import HumanState, LaserScan, LockState, Odometry, Pose2D, Track, Twist2D
from attendant.world.furniture import Seat
from attendant.world.grid import OccupancyGrid

__all__ = ["Attendant", "CycleReport"]

FIRST_FRAME_DT_S = 0.025
"""The time step assumed for the first frame (s; the rig's 40 Hz)."""


@dataclass(frozen=True, eq=False)
class _Decided:
    """The outcome of the last perception-to-behaviour pass."""

    stamp_s: float
    tracked: Tracked
    action: ActionKind
    goal: Pose2D | None
    reason: str


class Attendant:
    """The closed loop minus the robot (a :class:`~attendant.io.ros2.stack.Stack`).

    Args:
        grid: the map (map frame), seats not drawn in: what the behaviour looks at.
        nav_grid: the same map with the seats' footprints blocked
            (:func:`~attendant.system.seats.navigation_grid`): what the robot moves in.
        seats: the registered chairs and benches.
        config: parameters (``config.planner`` must be the planner's own: the goal search,
            the lead and the stop check use its footprint and margins).
        detector, tracker, recogniser, behaviour, localiser, planner, controller, safety:
            the stages (:mod:`attendant.system.interfaces`).
        rng: randomness of the planner.
        rise: watches a seated target for rising (None: never; without it the target
            rises only when the recogniser sees them stand).
        initial_pose: the robot's pose (map frame) reported before the first estimate.
    """

    def __init__(
        self,
        grid: OccupancyGrid,
        nav_grid: OccupancyGrid,
        seats: Sequence[Seat],
        config: AttendantConfig,
        *,
        detector: Detector,
        tracker: Tracker,
        recogniser: Recogniser,
        behaviour: Behaviour,
        localiser: Localiser,
        planner: Planner,
        controller: Controller,
        safety: SafetyFilter,
        rng: np.random.Generator,
        rise: RiseWatcher | None = None,
        initial_pose: Pose2D | None = None,
    ) -> None:
        self.grid = grid
        self.nav_grid = nav_grid
        self.seats = tuple(seats)
        self.config = config
        self.detector = detector
        self.tracker = tracker
        self.recogniser = recogniser
        self.behaviour = behaviour
        self.localiser = localiser
        self.planner = planner
        self.controller = controller
        self.safety = safety
        self.rise = rise
        self.health = SensorHealth(config.watchdog)
        self.clock = StageClock()
        self._motion = Motion(planner, controller, nav_grid, config, rng, self.clock)
        self._arrival = Arrival(
            config.arrive_radius_m, config.arrive_speed_mps, config.arrive_release_m, config.goal_change_m
        )
        self._velocity = VelocityFilter(config.velocity_filter_s, config.velocity_mismatch_mps)
        self._unseen = UnseenWatch(config.unseen)
        self._memory = AttendMemory()
        self._pose: Pose2D | None = initial_pose
        self._last_stamp_s = -math.inf
        self._state = HumanState.INITIAL
        self._last_cmd = STOP
        self._decided: _Decided | None = None
        self._rose_at_s = -math.inf
        self._settled = False  # the target counts as seated for the separation rule
        self._torso_seated: bool | None = None  # the torso's verdict before that (None: none)
        self._was_seated = (
            False  # the target counted as seated since they were last recognised sitting (``_settled`` implies it)
        )
        self._cap_mps = math.inf  # this frame's speed cap on the motion's command (m/s)
        self._cap_reason = ""  # and why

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
        localisation, the safety checks and the controller run every frame. A degraded scan
        (the monitor's SLOW) caps the command's speed at ``watchdog.slow_speed_mps``.
        """
        self.clock.start()
        with self.clock.stage("health"):
            verdict = self.health.check(scans, odometry, stamp_s)
        if not verdict.ok or odometry is None:
            return self._stopped(stamp_s, verdict.reason or "no odometry")
        report = self._cycle(scans, odometry, stamp_s)
        if verdict.reaction is Reaction.SLOW:
            report = report.slowed(self.config.watchdog.slow_speed_mps, verdict.reason)
            self._last_cmd = report.cmd
        return report

    def _cycle(self, scans: Sequence[LaserScan], odometry: Odometry, stamp_s: float) -> CycleReport:
        """One frame whose inputs passed the sensor-health monitor (so it has at least one scan)."""
        cfg = self.config
        dt_s = stamp_s - self._last_stamp_s if math.isfinite(self._last_stamp_s) else FIRST_FRAME_DT_S
        self._last_stamp_s = stamp_s
        self._velocity.update(odometry, dt_s)
        pose = self._localise(odometry, scans)
        if pose is None:
            return self._stopped(stamp_s, "localisation failed")
        with self.clock.stage("scan_points"):
            xy = scan_points_map(scans, pose, cfg.safety_beams_per_scan, cfg.safety_range_m)
            points = ScanPoints(xy, cfg.person_points_radius_m)
        if self._decided is None or stamp_s - self._decided.stamp_s >= cfg.decide_period_s - 1e-9:
            self._decided = self._decide(stamp_s, pose, scans)
        d = self._decided
        tracked = d.tracked
        self._watch_rise(stamp_s, pose, scans, tracked.target)
        target = tracked.target
        if target is None:
            self._motion.drop()
            self._last_cmd = STOP
            return self._report(stamp_s, STOP, pose, tracked, d.action, None, "target lost")
        velocity = self._velocity.reference(odometry, self._last_cmd)
        people = planning_people(pose, tracked.tracks, tracked.target_id, cfg)
        frame = MotionFrame(stamp_s, dt_s, pose, velocity, target, tracked.target_id, people, tracked.tracks, points)
        unseen = self._unseen.update(stamp_s, tracked.lock, target)
        # looking for a walking target gone unseen: slowly (the safety layer's escapes are not capped)
        self._cap_mps = cfg.unseen.look_speed_mps if unseen is not None else math.inf
        self._cap_reason = unseen.reason if unseen is not None else ""
        if tracked.lock is LockState.LOST or (unseen is not None and not unseen.looking):
            # no target to follow: stop at once (the safety layer may still step the robot out
            # of someone's way); a walking target gone unseen is looked for where they headed
            self._motion.hold()
            look = (
                STOP
                if unseen is None
                else Twist2D(0.0, 0.0, look_rate(pose, unseen.look_x_m, unseen.look_y_m, cfg.unseen))
            )
            cmd, stopped_by = self._guard(look, "target lost" if unseen is None else unseen.reason, frame, seen=False)
            return self._report(stamp_s, cmd, pose, tracked, ActionKind.HOLD, None, stopped_by)
        follow = d.action is ActionKind.FOLLOW
        if self._state is not HumanState.SITTING:
            self._was_seated = False
        if (
            d.action is ActionKind.GO_TO_WAITING_POSITION
            and self._state is HumanState.SITTING
            and not self._was_seated
            and d.goal is not None
        ):
            # recognised as sitting, but not seated yet (standing by the seat, stepping back to it,
            # lowering): they may still walk on, through the waiting position beside them. The
            # robot waits on the way there, unseated_hold_m from them, until they are seated
            staging = staging_goal(target, d.goal, cfg.unseated_hold_m)
            if within(pose, staging, cfg.staging_radius_m):
                self._motion.hold()
                cmd, stopped_by = self._guard(STOP, "waiting for the target to be seated", frame)
                return self._report(stamp_s, cmd, pose, tracked, ActionKind.HOLD, staging, stopped_by)
            cmd, stopped_by = self._guard(*self._motion.navigate(frame, staging), frame)
            stopped_by = stopped_by or "waiting for the target to be seated"
            return self._report(stamp_s, cmd, pose, tracked, ActionKind.GO_TO_WAITING_POSITION, staging, stopped_by)
        if follow and coming_back(pose, target, cfg.yielding.near_m + cfg.follow.distance_m, cfg.yielding.walking_mps):
            # the target turned back towards the robot: "behind them" is now past them; let
            # them pass (the safety layer steps aside), then follow again
            self._motion.hold()
            cmd, stopped_by = self._guard(STOP, "letting the target pass", frame)
            return self._report(stamp_s, cmd, pose, tracked, ActionKind.HOLD, None, stopped_by)
        pursued = self._motion.pursue(frame, d.stamp_s, d.goal) if follow else None
        if pursued is not None:
            cmd, stopped_by = self._guard(*pursued, frame)
        elif not follow and self._arrival.reached(pose, odometry.twist, d.goal):
            self._motion.hold()
            cmd, stopped_by = self._guard(STOP, "", frame)
        else:
            goal = lead_goal(d.goal, target, self.nav_grid, cfg.planner, cfg.follow_lead_max_m) if follow else d.goal
            cmd, stopped_by = self._guard(*self._motion.navigate(frame, goal), frame)
        return CycleReport(
            stamp_s,
            cmd,
            pose,
            tracked.tracks,
            target,
            tracked.lock,
            self._state,
            d.action,
            d.goal,
            self._motion.trajectory,
            self._memory.waiting,
            stopped_by,
            d.reason,
            self.clock.seconds(),
            self.clock.calls(),
        )

    def _decide(self, stamp_s: float, pose: Pose2D, scans: Sequence[LaserScan]) -> _Decided:
        """Perception, tracking, target lock, recognition and the behaviour's decision."""
        clock = self.clock
        with clock.stage("perception"):
            detections = drop_seat_legs(self.detector.detect(scans), pose, self.seats, self.config.seat_margin_m)
        with clock.stage("tracking"):
            tracked = self.tracker.track(detections, stamp_s, pose)
        with clock.stage("recognition"):
            self._state = self.recogniser.recognise(stamp_s, tracked.target, tracked.lock)
        others = tuple(
            Pose2D(t.x_m, t.y_m, t.yaw_rad)
            for t in tracked.tracks
            if t.track_id != tracked.target_id and not t.coasting
        )
        scene = Scene(stamp_s, self._state, tracked.target, pose, self.grid, self.seats, others)
        with clock.stage("behaviour"):
            decision = self.behaviour.decide(scene, self._memory)
        self._memory = decision.memory
        return _Decided(stamp_s, tracked, decision.action, decision.goal, decision.reason)

    def _localise(self, odometry: Odometry, scans: Sequence[LaserScan]) -> Pose2D | None:
        """The localiser's pose, or None when it failed (the last good pose is kept for the report)."""
        try:
            with self.clock.stage("localisation"):
                pose = self.localiser.localise(odometry, scans)
        except NavigationError:
            return None
        self._pose = pose
        return pose

    def _watch_rise(self, stamp_s: float, pose: Pose2D, scans: Sequence[LaserScan], target: Track | None) -> None:
        """While the target counts as seated, watch them for rising (:mod:`attendant.system.rising`).

        A rise sets the state (STANDING) at once, and for ``rising.make_room_s`` the safety
        layer keeps the robot at the hold distance from them. Before they count as seated, the
        torso says whether they are (the safety layer's ``torso_seated``).
        """
        self._torso_seated = None
        if self.rise is None:
            return
        with self.clock.stage("rising"):
            if self._state is HumanState.SITTING and not self._settled:
                self._torso_seated = self.rise.torso_seated(pose, scans, target)
            rose = self.rise.watch(stamp_s, pose, scans, target, self._settled)
        if rose is not None:
            self._state = rose
            self._rose_at_s = stamp_s
            self._settled = False

    def _guard(self, cmd: Twist2D, reason: str, frame: MotionFrame, *, seen: bool = True) -> tuple[Twist2D, str]:
        """``cmd`` (base frame, given for ``reason``) through the safety filter; the command sent and why.

        ``seen`` False: the target's estimate is a guess (lost or unseen; see :class:`SafetyScene`).
        The translation is first capped at this frame's speed cap (``unseen.look_speed_mps`` while
        looking for a target gone unseen).
        """
        cmd = capped(cmd, self._cap_mps)
        reason = reason or self._cap_reason
        scene = SafetyScene(
            frame.stamp_s,
            frame.pose,
            frame.target,
            frame.tracks,
            frame.target_id,
            self._state,
            self._rose_at_s,
            frame.points,
            seen,
            self._torso_seated,
        )
        with self.clock.stage("safety"):
            guarded = self.safety.filter(cmd, reason, scene)
        self._settled = guarded.seated
        # seated once in this sitting: a blip of the seated legs' track that stops them counting
        # as seated for a moment does not send the robot back to the staging point
        self._was_seated = self._was_seated or guarded.seated
        self._last_cmd = guarded.cmd
        return guarded.cmd, guarded.reason

    def _stopped(self, stamp_s: float, reason: str) -> CycleReport:
        """A zero command for ``reason``, with what is known from the last decision."""
        self._motion.drop()
        self._last_cmd = STOP
        tracked = self._decided.tracked if self._decided is not None else Tracked()
        tracked = Tracked((), tracked.target, tracked.lock, tracked.target_id)
        return self._report(stamp_s, STOP, self._pose, tracked, ActionKind.HOLD, None, reason)

    def _report(
        self,
        stamp_s: float,
        cmd: Twist2D,
        pose: Pose2D | None,
        tracked: Tracked,
        action: ActionKind,
        goal: Pose2D | None,
        stopped_by: str,
    ) -> CycleReport:
        """A report without a plan, whose note is why the robot stopped."""
        return CycleReport(
            stamp_s,
            cmd,
            pose,
            tracked.tracks,
            tracked.target,
            tracked.lock,
            self._state,
            action,
            goal,
            None,
            self._memory.waiting,
            stopped_by,
            stopped_by,
            self.clock.seconds(),
            self.clock.calls(),
        )
