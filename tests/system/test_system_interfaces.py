"""The attendant composed from stand-ins for every stage: it calls each at its rate and obeys the safety filter."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import pytest

from attendant.behaviour.actions import ActionKind, AttendMemory, Decision, Scene
from attendant.navigation.collision import PredictedPerson
from attendant.navigation.controller import ControlOutput
from attendant.navigation.errors import NoPathFound
from attendant.navigation.trajectory import Trajectory
from attendant.recognition.state_machine import StateMachineConfig
from attendant.safety.layer import Guarded, SafetyScene
from attendant.system.build import build_attendant
from attendant.system.config import AttendantConfig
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
from attendant.system.pipeline import Attendant
from attendant.system.report import CycleReport
from attendant.system.seats import navigation_grid
from attendant.system.stages import StateMachineRecogniser
from attendant.system.unseen import UnseenConfig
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
)
from attendant.world.furniture import Seat, SeatKind
from attendant.world.grid import OccupancyGrid

DT_S = 0.025  # the rig's 40 Hz
ROBOT = Pose2D(2.0, 3.0, 0.0)
GOAL = Pose2D(6.0, 3.5, 0.0)


def _room() -> OccupancyGrid:
    data = np.zeros((120, 200), dtype=np.int8)  # 10 m x 6 m at 5 cm
    data[0, :] = data[-1, :] = data[:, 0] = data[:, -1] = 100
    return OccupancyGrid(data, 0.05)


def _scan(stamp_s: float) -> LaserScan:
    return LaserScan(
        stamp_s=stamp_s,
        frame_id="front",
        angle_min_rad=-math.pi / 2,
        angle_increment_rad=math.pi / 180,
        range_min_m=0.1,
        range_max_m=30.0,
        ranges_m=np.full(181, 3.0),
        mount=Pose2D(0.0, 0.0, 0.0),
        height_m=0.3,
        angle_max_rad=math.pi / 2,
    )


def _target(stamp_s: float) -> Track:
    return Track(7, stamp_s, "map", 4.0 + 0.8 * stamp_s, 3.0, 0.8, 0.0, 0.0, np.eye(5))


@dataclass
class StandIns:
    """One stand-in per stage, each recording how it was called."""

    lost_after_s: float = math.inf
    coast_after_s: float = math.inf
    fail_plans_after_s: float = math.inf
    rise_at_s: float = math.inf
    detected: list[float] = field(default_factory=list)
    planned: list[tuple[float, Pose2D]] = field(default_factory=list)
    plans: list[Trajectory] = field(default_factory=list)
    controlled: list[tuple[Trajectory | None, float, Twist2D, ControlOutput]] = field(default_factory=list)
    filtered: list[tuple[Twist2D, str, SafetyScene, Guarded]] = field(default_factory=list)
    watched: list[tuple[float, bool]] = field(default_factory=list)
    scenes: list[Scene] = field(default_factory=list)

    def detect(self, scans: Sequence[LaserScan]) -> list[Detection]:
        self.detected.append(scans[0].stamp_s)
        return [Detection(scans[0].stamp_s, "base_link", 2.0, 0.0, 0.9)]

    def track(self, detections: Sequence[Detection], stamp_s: float, pose: Pose2D) -> Tracked:
        assert len(detections) == 1 and pose == ROBOT
        target = _target(stamp_s)
        lock = LockState.LOST if stamp_s >= self.lost_after_s else LockState.LOCKED
        if stamp_s >= self.coast_after_s:
            lock, target = LockState.COASTING, replace(target, coasting=True)
        return Tracked((target,), target, lock, target.track_id)

    def recognise(self, stamp_s: float, target: Track | None, lock: LockState) -> HumanState:
        return HumanState.WALKING

    def watch(
        self, stamp_s: float, pose: Pose2D, scans: Sequence[LaserScan], target: Track | None, seated: bool
    ) -> HumanState | None:
        self.watched.append((stamp_s, seated))
        return HumanState.STANDING if abs(stamp_s - self.rise_at_s) < 1e-9 else None

    def torso_seated(self, pose: Pose2D, scans: Sequence[LaserScan], target: Track | None) -> bool | None:
        return None

    def decide(self, scene: Scene, memory: AttendMemory) -> Decision:
        self.scenes.append(scene)
        return Decision(ActionKind.GO_TO_WAITING_POSITION, GOAL, memory, "to the waiting position")

    def localise(self, odometry: Odometry, scans: Sequence[LaserScan]) -> Pose2D:
        return odometry.pose

    def plan(
        self,
        start: Pose2D,
        start_velocity: Twist2D,
        goal: Pose2D,
        grid: OccupancyGrid,
        people_predicted: Sequence[PredictedPerson],
        rng: np.random.Generator,
    ) -> Trajectory:
        stamp = self.detected[-1]  # the frame of the last decision
        self.planned.append((stamp, goal))
        if stamp >= self.fail_plans_after_s:
            raise NoPathFound("a stand-in that cannot")
        t = np.linspace(0.0, 4.0, 9)
        plan = Trajectory(t, start.x_m + t, np.full(9, start.y_m), np.ones(9), np.zeros(9))
        self.plans.append(plan)
        return plan

    def reset(self) -> None:
        pass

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
        out = ControlOutput(Twist2D(0.2 + 0.01 * len(self.controlled), 0.05, 0.1), False, "tracking")
        self.controlled.append((trajectory, t_now_s, velocity, out))
        return out

    def filter(self, cmd: Twist2D, reason: str, scene: SafetyScene) -> Guarded:
        out = Guarded(Twist2D(0.5 * cmd.vx_mps, 0.5 * cmd.vy_mps, cmd.wz_radps), "halved", True)
        self.filtered.append((cmd, reason, scene, out))
        return out


def _attendant(s: StandIns, config: AttendantConfig | None = None) -> Attendant:
    grid = _room()
    detector: Detector = s
    tracker: Tracker = s
    recogniser: Recogniser = s
    behaviour: Behaviour = s
    localiser: Localiser = s
    planner: Planner = s
    controller: Controller = s
    safety: SafetyFilter = s
    rise: RiseWatcher = s
    return Attendant(
        grid,
        navigation_grid(grid, ()),
        (),
        config or AttendantConfig(),
        detector=detector,
        tracker=tracker,
        recogniser=recogniser,
        behaviour=behaviour,
        localiser=localiser,
        planner=planner,
        controller=controller,
        safety=safety,
        rng=np.random.default_rng(0),
        rise=rise,
    )


def _run(att: Attendant, frames: int) -> list[CycleReport]:
    reports = []
    for k in range(frames):
        stamp = k * DT_S
        reports.append(att.cycle([_scan(stamp)], Odometry(stamp, ROBOT), stamp))
    return reports


def test_every_stage_is_called_at_its_rate_and_the_safety_filter_has_the_last_word() -> None:
    s = StandIns(rise_at_s=10 * DT_S)
    reports = _run(_attendant(s), 20)
    # perception to behaviour at 10 Hz, everything else every frame
    assert s.detected == [4 * k * DT_S for k in range(5)]
    assert [scene.stamp_s for scene in s.scenes] == s.detected
    assert all(scene.robot == ROBOT and scene.state is HumanState.WALKING for scene in s.scenes)
    assert len(s.controlled) == len(s.filtered) == len(s.watched) == 20
    # the planner runs at once, then every replan_period_s (0.2 s); the controller follows its plan
    assert [round(t / DT_S) for t, _ in s.planned] == [0, 8, 16]
    assert all(goal == GOAL for _, goal in s.planned)
    for k, (plan, t_now, _, _) in enumerate(s.controlled):
        assert plan is s.plans[k // 8]
        assert math.isclose(t_now, (k % 8) * DT_S)
    for k, report in enumerate(reports):
        control = s.controlled[k][3]
        cmd, reason, scene, guarded = s.filtered[k]
        assert cmd == control.twist and reason == ""  # the filter gets the controller's command
        assert report.cmd == guarded.cmd and report.stopped_by == "halved"  # and the robot gets the filter's
        assert scene.target.track_id == scene.target_id == 7 and scene.pose == ROBOT
        assert report.goal == GOAL and report.trajectory is s.plans[k // 8]
        assert report.action is ActionKind.GO_TO_WAITING_POSITION and report.note == "to the waiting position"
    # plans start from the last command the filter let through (odometry agrees within 0.3 m/s)
    for k in range(1, 20):
        assert s.controlled[k][2] == s.filtered[k - 1][3].cmd
    # the rise watcher sees the filter's seated verdict; a rise makes the state STANDING at once
    assert [seated for _, seated in s.watched] == [False] + [True] * 19
    assert [r.state for r in reports[9:12]] == [HumanState.WALKING, HumanState.STANDING, HumanState.STANDING]
    assert s.filtered[10][2].state is HumanState.STANDING and s.filtered[10][2].rose_at_s == 10 * DT_S
    assert s.filtered[9][2].rose_at_s == -math.inf
    # the pipeline times its own stages
    first, later = reports[0], reports[1]
    assert set(first.stage_s) == {
        "health",
        "localisation",
        "scan_points",
        "perception",
        "tracking",
        "recognition",
        "behaviour",
        "rising",
        "planning",
        "control",
        "safety",
    }
    assert set(later.stage_s) == {"health", "localisation", "scan_points", "rising", "control", "safety"}
    assert all(v >= 0.0 for v in first.stage_s.values()) and set(first.stage_calls.values()) == {1}


def test_a_lost_target_stops_the_robot_without_control_and_a_failed_replan_keeps_the_plan() -> None:
    s = StandIns(lost_after_s=12 * DT_S, fail_plans_after_s=8 * DT_S)
    reports = _run(_attendant(s), 16)
    assert [round(t / DT_S) for t, _ in s.planned] == [0, 8]  # the second one failed
    for k in range(8, 12):  # the robot stays on its last plan, on its clock
        assert s.controlled[k][0] is s.plans[0] and math.isclose(s.controlled[k][1], k * DT_S)
        assert reports[k].cmd == s.filtered[k][3].cmd
    assert len(s.controlled) == 12  # lost from 12 on: the controller does not run
    # ... but the safety layer still does (it may step the robot out of someone's way), given a
    # stop, told that the target's estimate is a guess
    for k, report in enumerate(reports[12:], start=12):
        cmd, reason, scene, _ = s.filtered[k]
        assert cmd == Twist2D(0.0, 0.0, 0.0) and reason == "target lost" and not scene.target_seen
        assert report.cmd == Twist2D(0.0, 0.0, 0.0) and report.stopped_by == "halved"
        assert report.lock is LockState.LOST and report.trajectory is None


def test_a_walking_target_gone_unseen_stops_the_robot_at_the_second_coasting_update() -> None:
    s = StandIns(coast_after_s=12 * DT_S)
    reports = _run(_attendant(s), 24)
    assert _target(0.0).speed_mps >= AttendantConfig().unseen.walking_mps
    # coasting from the decision at 12; the next decision (at 16, 0.1 s later) stops the robot
    assert len(s.controlled) == 16
    for k in range(16, 24):
        cmd, reason, scene, _ = s.filtered[k]
        assert (cmd.vx_mps, cmd.vy_mps) == (0.0, 0.0) and reason.startswith("target unseen") and not scene.target_seen
        assert reports[k].action is ActionKind.HOLD and reports[k].lock is LockState.COASTING


def test_after_the_pause_the_robot_moves_slowly_to_look_for_the_unseen_target() -> None:
    s = StandIns(coast_after_s=4 * DT_S)
    config = AttendantConfig(unseen=UnseenConfig(stop_after_s=0.0, look_speed_mps=0.1))
    cfg = config.unseen
    pause = round(cfg.pause_s / DT_S)
    reports = _run(_attendant(s, config), 4 + pause + 8)
    assert len(s.controlled) == 4 + 8  # stopped for the pause, then the controller again
    for k in range(4 + pause, 4 + pause + 8):
        cmd, reason, _, _ = s.filtered[k]
        assert math.hypot(cmd.vx_mps, cmd.vy_mps) == pytest.approx(cfg.look_speed_mps)  # capped
        assert reason.startswith("target unseen") and "moving slowly to look" in reason
        assert reports[k].lock is LockState.COASTING


def test_a_frame_without_scans_is_a_stop_before_any_stage() -> None:
    s = StandIns()
    att = _attendant(s)
    report = att.cycle([], Odometry(0.0, ROBOT), 0.0)
    assert report.cmd == Twist2D(0.0, 0.0, 0.0) and report.stopped_by == "no scan"
    assert not (s.detected or s.planned or s.controlled or s.filtered or s.watched)
    assert set(report.stage_s) == {"health"}


class SpyWindowModel:
    """A window model stand-in: a fixed ``P(sit)`` for every window, and every window it was asked about kept."""

    classes_ = np.array(["pass_by", "sit"])
    feature_names_ = ("speed_mps", "seat_distance_m", "seat_angle_rad", "stopped_s")

    def __init__(self, p_sit: float) -> None:
        self.p_sit = p_sit
        self.windows: list[FloatArray] = []

    def predict_proba(self, x: FloatArray) -> FloatArray:
        self.windows.append(np.array(x))
        return np.tile([1.0 - self.p_sit, self.p_sit], (x.shape[0], 1))


SEAT = Seat("chair1", SeatKind.CHAIR, Pose2D(5.0, 3.9, -math.pi / 2))


def _walk_past(att: Attendant) -> list[HumanState]:
    """The target walks along y = 3 at 0.8 m/s past the chair (0.675 m from its front-centre), at 10 Hz."""
    states = []
    for i in range(80):
        t = 0.1 * i
        track = Track(7, t, "map", 2.0 + 0.8 * t, 3.0, 0.8, 0.0, 0.0, np.eye(5))
        states.append(att.recogniser.recognise(t, track, LockState.LOCKED))
    return states


def test_the_built_attendant_recognises_with_the_window_model_it_is_given() -> None:
    outcomes = {}
    for p_sit in (1.0, 0.0):
        spy = SpyWindowModel(p_sit)
        # the state machine's own defaults (no pass-by guard): the spy's verdict decides
        plain = AttendantConfig(state_machine=StateMachineConfig())
        att = build_attendant(_room(), [SEAT], plain, initial_pose=ROBOT, model=spy)
        assert isinstance(att.recogniser, StateMachineRecogniser)
        assert att.recogniser.state_machine.recognizer.model is spy
        outcomes[p_sit] = _walk_past(att)
        assert len(spy.windows) >= 30 and all(w.shape == (1, 5, 4) for w in spy.windows)
        assert np.all(spy.windows[-1][0, :, 3] >= 0.0)  # its own columns: stopped_s last
    assert HumanState.SITTING in outcomes[1.0]  # the model said sit, near the seat
    assert HumanState.SITTING not in outcomes[0.0] and outcomes[0.0][-1] is HumanState.WALKING


def test_the_model_may_be_given_under_its_old_name_but_not_twice_and_must_fit() -> None:
    spy = SpyWindowModel(0.5)
    att = build_attendant(_room(), [SEAT], AttendantConfig(), initial_pose=ROBOT, hcrf=spy)
    assert isinstance(att.recogniser, StateMachineRecogniser) and att.recogniser.state_machine.recognizer.model is spy
    with pytest.raises(ValueError, match="not both"):
        build_attendant(_room(), [SEAT], AttendantConfig(), initial_pose=ROBOT, model=spy, hcrf=spy)
    blind = SpyWindowModel(0.5)
    blind.classes_ = np.array(["pass_by", "stand"])
    with pytest.raises(ValueError, match="must know the class 'sit'"):
        build_attendant(_room(), [SEAT], AttendantConfig(), initial_pose=ROBOT, model=blind)
    follow_only = build_attendant(_room(), [SEAT], AttendantConfig(adaptive=False), initial_pose=ROBOT, model=blind)
    assert not isinstance(follow_only.recogniser, StateMachineRecogniser)  # not adaptive: no model is used
